// How a value a user gave appears in an error message: on one line and short,
// whatever was typed.
#pragma once

#include <cstddef>
#include <string>

namespace relnav {

inline constexpr size_t kPrintableBytes = 120;

// `text` with control characters escaped (\n, \t, \xNN) and, past
// `max_bytes` of it, cut at a UTF-8 character boundary and ended with
// "... (N bytes)".
std::string printable(const std::string& text, size_t max_bytes = kPrintableBytes);

// Whether `text` holds a byte below 0x20 or 0x7f: a line break, a tab, a NUL.
bool has_control_character(const std::string& text);

}  // namespace relnav
