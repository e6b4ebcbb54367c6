#include "sim/base/json_strict.h"

#include <set>
#include <stdexcept>
#include <vector>

#include "sim/base/file_io.h"
#include "sim/base/printable.h"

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
        if (parsed.get<std::string>().find('\0') != std::string::npos) {
          problem = "a key holds a NUL character (\\u0000)";
          return false;
        }
        if (!keys.empty() && !keys.back().insert(parsed.get<std::string>()).second) {
          problem = "key \"" + printable(parsed.get<std::string>()) + "\" appears twice in one object";
          return false;
        }
        return true;
      case json::parse_event_t::value:
        if (parsed.is_string() && parsed.get<std::string>().find('\0') != std::string::npos) {
          problem = "a string holds a NUL character (\\u0000)";
          return false;
        }
        return true;
      default:
        return true;
    }
  };
  if (const size_t nul = text.find('\0'); nul != std::string::npos)
    throw std::invalid_argument("not valid JSON (a NUL byte at offset " + std::to_string(nul) + ")");
  json j;
  try {
    j = json::parse(text, check);
  } catch (const json::exception& e) {
    if (problem.empty()) throw std::invalid_argument(std::string("not valid JSON (") + e.what() + ")");
  }
  if (!problem.empty()) throw std::invalid_argument("not accepted JSON: " + problem);
  return j;
}

nlohmann::json read_json_file_strict(const std::filesystem::path& path) {
  std::string text;
  try {
    text = read_file_capped(path, kMaxJsonFileBytes);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  try {
    return parse_json_strict(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path.string() + ": " + e.what());
  }
}

}  // namespace relnav
