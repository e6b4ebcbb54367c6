// Text to typed values for config keys (config files, key=value overrides,
// Python keywords), each error naming the key.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/base/printable.h"

namespace relnav {


// "config key 'K'", K printable: how errors name a config key.
inline std::string config_key_text(const std::string& key) { return "config key '" + printable(key) + "'"; }

// All of `text` as a T: an integer in T's range, or a finite number. Never
// wrapped, clamped, truncated or defaulted (an empty text is an error).
// Throws std::invalid_argument "<what>: '<text>' is not an integer in LO..HI"
// or "... is not a finite number".
template <typename T>
T parse_number(const std::string& what, const std::string& text) {
  static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
  T value{};
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec == std::errc() && ptr == end && (std::is_integral_v<T> || std::isfinite(static_cast<double>(value))))
    return value;
  if constexpr (std::is_integral_v<T>) {
    throw std::invalid_argument(what + ": '" + printable(text) + "' is not an integer in " +
                                std::to_string(std::numeric_limits<T>::min()) + ".." +
                                std::to_string(std::numeric_limits<T>::max()));
  } else {
    throw std::invalid_argument(what + ": '" + printable(text) + "' is not a finite number");
  }
}

bool parse_bool_value(const std::string& key, const std::string& v);
std::vector<int> parse_int_list_value(const std::string& key, const std::string& v);
std::string int_list_text(const std::vector<int>& v);

template <typename T>
T parse_value(const std::string& key, const std::string& v) {
  if constexpr (std::is_same_v<T, bool>) {
    return parse_bool_value(key, v);
  } else {
    return parse_number<T>(config_key_text(key), v);
  }
}

// A float member as JSON: the double its shortest decimal text names, so that
// config.json shows 0.01 for 0.01f (not 0.009999999776482582); the exact
// value where that text would not read back as the same float.
inline nlohmann::json float_json(float f) {
  char text[32];
  const auto written = std::to_chars(text, text + sizeof text, f);
  double d = 0;
  const auto read = std::from_chars(text, written.ptr, d);
  if (written.ec != std::errc() || read.ec != std::errc() || static_cast<float>(d) != f) return static_cast<double>(f);
  return d;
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
          [ref](const C& c) {
            const auto& m = ref(c);
            if constexpr (std::is_same_v<std::decay_t<decltype(m)>, float>) {
              return float_json(m);
            } else {
              return nlohmann::json(m);
            }
          }};
}

#define RELNAV_MEMBER(expr) [](auto& c) -> auto& { return c.expr; }

}  // namespace relnav
