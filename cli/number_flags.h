// Numeric flags through the strict parser config keys use (sim/task/
// config_values.h): the whole text, in the variable's type and range, so
// `--seed -1` or `--count ''` is an error naming the flag, never a wrapped or
// defaulted number.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <type_traits>

#include "sim/task/config_values.h"

namespace relnav::cli {

template <typename T>
CLI::Option* add_number_option(CLI::App* app, const std::string& name, T* var, const std::string& description) {
  CLI::Option* o = app->add_option_function<std::string>(
      name, [var, name](const std::string& text) { *var = parse_number<T>(name, text); }, description);
  o->type_name(std::is_integral_v<T> ? "INT" : "FLOAT");
  return o;
}

}  // namespace relnav::cli
