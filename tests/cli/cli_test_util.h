// Runs the real relnav binary, as a user would, in a fresh folder per test.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <string>

#include "sim/base/file_io.h"
#include "tests/temp_dir_test.h"

namespace relnav {

struct CliResult {
  int code;
  std::string out, err;
};

// Every file in `d` (names and bytes), to show a failed run changed nothing.
inline std::map<std::string, std::string> snapshot(const std::filesystem::path& d) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(d))
    files[std::filesystem::relative(e.path(), d).string()] = e.is_regular_file() ? read_file(e.path()) : "<dir>";
  return files;
}

class CliTest : public TempDirTest {
 protected:
  // `shell_prefix` runs first in the same shell, e.g. "ulimit -f 64; ".
  CliResult run(const std::string& args, const std::string& shell_prefix = "") {
    const std::string cmd = shell_prefix + std::string(RELNAV_BIN) + " " + args + " >" + (dir_ / "stdout").string() + " 2>" +
                            (dir_ / "stderr").string();
    const int status = std::system(cmd.c_str());
    CliResult r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(dir_ / "stdout"),
                read_file(dir_ / "stderr")};
    std::filesystem::remove(dir_ / "stdout");
    std::filesystem::remove(dir_ / "stderr");
    return r;
  }

  // Status 2 and exactly one line "relnav: error: ..." holding `needle`.
  void expect_one_line_error(const CliResult& r, const std::string& needle) {
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(r.err.rfind("relnav: error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  }
};

}  // namespace relnav
