#include "sim/task/config_values.h"

#include <cstdio>
#include <stdexcept>

namespace relnav {

namespace {

[[noreturn]] void bad_value(const std::string& key, const std::string& v, const char* want) {
  throw std::invalid_argument(config_key_text(key) + ": '" + printable(v) + "' is not " + want);
}

}  // namespace

bool parse_bool_value(const std::string& key, const std::string& v) {
  if (v == "true" || v == "1") return true;
  if (v == "false" || v == "0") return false;
  bad_value(key, v, "true or false");
}

std::vector<int> parse_int_list_value(const std::string& key, const std::string& v) {
  std::vector<int> out;
  size_t start = 0;
  while (start <= v.size()) {
    const size_t comma = v.find(',', start);
    out.push_back(parse_number<int>(config_key_text(key), v.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::string int_list_text(const std::vector<int>& v) {
  std::string s;
  for (int x : v) s += (s.empty() ? "" : ",") + std::to_string(x);
  return s;
}

}  // namespace relnav
