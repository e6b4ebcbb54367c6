// Text to typed values for config keys (config files, key=value overrides,
// Python keywords), each error naming the key.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

namespace relnav {

int64_t parse_int_value(const std::string& key, const std::string& v);
double parse_double_value(const std::string& key, const std::string& v);
bool parse_bool_value(const std::string& key, const std::string& v);
std::vector<int> parse_int_list_value(const std::string& key, const std::string& v);
std::string int_list_text(const std::vector<int>& v);

template <typename T>
T parse_value(const std::string& key, const std::string& v) {
  if constexpr (std::is_same_v<T, bool>) {
    return parse_bool_value(key, v);
  } else if constexpr (std::is_integral_v<T>) {
    return static_cast<T>(parse_int_value(key, v));
  } else {
    return static_cast<T>(parse_double_value(key, v));
  }
}

// One key of a config struct C: how to set it from text and read it as JSON.
template <typename C>
struct ConfigKey {
  const char* key;
  std::function<void(C&, const std::string& key, const std::string& value)> set;
  std::function<nlohmann::json(const C&)> get;
};

// A scalar member, through `ref`: a generic lambda returning the member of a
// const or mutable C.
template <typename C, typename Ref>
ConfigKey<C> scalar_key(const char* key, Ref ref) {
  return {key,
          [ref](C& c, const std::string& k, const std::string& v) {
            auto& m = ref(c);
            m = parse_value<std::decay_t<decltype(m)>>(k, v);
          },
          [ref](const C& c) { return nlohmann::json(ref(c)); }};
}

#define RELNAV_MEMBER(expr) [](auto& c) -> auto& { return c.expr; }

}  // namespace relnav
