#include "sim/base/json_strict.h"

#include <set>
#include <stdexcept>
#include <vector>

namespace relnav {

nlohmann::json parse_json_strict(const std::string& text) {
  using json = nlohmann::json;
  std::vector<std::set<std::string>> keys;  // of each object open at this point
  std::string problem;
  json::parser_callback_t check = [&](int depth, json::parse_event_t event, json& parsed) {
    if (!problem.empty()) return false;
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        if (depth >= kMaxJsonDepth) {
          problem = "nested deeper than " + std::to_string(kMaxJsonDepth) + " levels";
          return false;
        }
        if (event == json::parse_event_t::object_start) keys.emplace_back();
        return true;
      case json::parse_event_t::object_end:
        if (!keys.empty()) keys.pop_back();
        return true;
      case json::parse_event_t::key:
        if (!keys.empty() && !keys.back().insert(parsed.get<std::string>()).second) {
          problem = "key \"" + parsed.get<std::string>() + "\" appears twice in one object";
          return false;
        }
        return true;
      default:
        return true;
    }
  };
  json j;
  try {
    j = json::parse(text, check);
  } catch (const json::exception& e) {
    if (problem.empty()) throw std::invalid_argument(std::string("not valid JSON (") + e.what() + ")");
  }
  if (!problem.empty()) throw std::invalid_argument("not accepted JSON: " + problem);
  return j;
}

}  // namespace relnav
