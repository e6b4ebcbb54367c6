// How relnav reads every JSON file a user can hand it (train configs, sweep
// files, asset catalogs, checkpoint headers): nesting is limited, so a
// hostile file cannot exhaust the stack, and a key repeated within one object
// is refused rather than silently resolved to its last value.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace relnav {

inline constexpr int kMaxJsonDepth = 64;

// Throws std::invalid_argument with a one-line reason (the caller names the
// file): not JSON, nested deeper than kMaxJsonDepth, or a duplicate key.
nlohmann::json parse_json_strict(const std::string& text);

}  // namespace relnav
