// Shared by the trainer tests: quiet run options and metrics.csv rows
// without their timing columns.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "policy/trainer.h"

namespace relnav::testing_util {

// metrics.csv rows without the six timing columns (env_s .. wall_s).
inline std::vector<std::string> untimed_rows(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  std::vector<std::string> rows;
  std::string line;
  while (std::getline(in, line)) {
    size_t cut = line.size();
    for (int k = 0; k < 6; ++k) cut = line.rfind(',', cut - 1);
    rows.push_back(line.substr(0, cut));
  }
  return rows;
}

inline TrainOptions quiet_run_in(const std::filesystem::path& dir) {
  TrainOptions o;
  o.out_dir = dir;
  o.progress = false;
  return o;
}

}  // namespace relnav::testing_util
