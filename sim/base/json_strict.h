// How relnav reads every JSON file a user can hand it (train configs, sweep
// files, asset catalogs, checkpoint headers): nesting is limited, so a
// hostile file cannot exhaust the stack, and a key repeated within one object
// is refused rather than silently resolved to its last value.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace relnav {

inline constexpr int kMaxJsonDepth = 64;
inline constexpr uintmax_t kMaxJsonFileBytes = uintmax_t{16} << 20;  // 16 MiB

// Throws std::invalid_argument with a one-line reason (the caller names the
// file): not JSON (a raw NUL byte included, at its offset), nested deeper
// than kMaxJsonDepth, a duplicate key, or a string holding a NUL character
// (\u0000, which no setting has and which would cut error messages short).
nlohmann::json parse_json_strict(const std::string& text);

// `path` read (a regular file of at most kMaxJsonFileBytes) and parsed with
// parse_json_strict. Throws std::invalid_argument "<path>: <reason>".
nlohmann::json read_json_file_strict(const std::filesystem::path& path);

}  // namespace relnav
