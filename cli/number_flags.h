// Numeric flags through the strict parser config keys use (sim/task/
// config_values.h): the whole text, in the variable's type and range, so
// `--seed -1` or `--count ''` is an error naming the flag, never a wrapped or
// defaulted number.
#pragma once

#include <CLI/CLI.hpp>

#include <stdexcept>
#include <string>
#include <type_traits>

#include "sim/base/limits.h"
#include "sim/task/config_values.h"

namespace relnav::cli {

template <typename T>
CLI::Option* add_number_option(CLI::App* app, const std::string& name, T* var, const std::string& description) {
  CLI::Option* o = app->add_option_function<std::string>(
      name, [var, name](const std::string& text) { *var = parse_number<T>(name, text); }, description);
  o->type_name(std::is_integral_v<T> ? "INT" : "FLOAT");
  return o;
}

// The same, and within lo..hi: a count that would run for ever or a thread
// count that would exhaust the machine is refused before anything starts.
template <typename T>
CLI::Option* add_number_option(CLI::App* app, const std::string& name, T* var, T lo, T hi,
                               const std::string& description) {
  CLI::Option* o = app->add_option_function<std::string>(
      name,
      [var, name, lo, hi](const std::string& text) {
        const T v = parse_number<T>(name, text);
        if (v < lo || v > hi)
          throw std::invalid_argument(name + ": '" + printable(text) + "' is not " +
                                      (std::is_integral_v<T> ? "an integer" : "a number") + " in " +
                                      std::to_string(lo) + ".." + std::to_string(hi));
        *var = v;
      },
      description);
  o->type_name(std::is_integral_v<T> ? "INT" : "FLOAT");
  return o;
}

// Bounds shared by the subcommands.
inline constexpr long long kMaxEvalEpisodes = 10'000'000;
inline constexpr long long kMaxRecordEpisodes = 10'000;
inline constexpr long long kMaxFileEpisodes = 1'000'000;  // env2d / scene3d --count

}  // namespace relnav::cli
