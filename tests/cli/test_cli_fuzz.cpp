// The error contract, generated per flag of every subcommand (walked from the
// parser itself) and per config key: each bad value gets exactly one line
// "relnav: error: ..." naming the flag or key, exit status 2, nothing on
// stdout and nothing written. In process, through run_cli (the very function
// main() calls), so a few thousand cases fit the sanitizer pass.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "policy/train_config.h"
#include "sim/base/file_io.h"
#include "tests/temp_dir_test.h"

namespace relnav {
namespace {

namespace fs = std::filesystem;

struct Outcome {
  int code;
  std::string out, err;
};

Outcome call(const std::vector<std::string>& args) {
  std::vector<std::string> words{"relnav"};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const int code = cli::run_cli(static_cast<int>(words.size()), argv.data());
  std::fflush(stdout);
  Outcome o{code, testing::internal::GetCapturedStdout(), testing::internal::GetCapturedStderr()};
  return o;
}

// A flag and the config key of the same name: --dummy-types, dummy_types.
std::vector<std::string> flag_and_key(const std::string& flag) {
  std::string key = flag.substr(2);
  std::replace(key.begin(), key.end(), '-', '_');
  return {flag, key};
}
std::vector<std::string> key_and_flag(const std::string& key) {
  std::string flag = "--" + key;
  std::replace(flag.begin(), flag.end(), '_', '-');
  return {key, flag};
}

std::string shown(const std::vector<std::string>& args) {
  std::string s;
  for (const std::string& a : args) s += " [" + a + "]";
  return s;
}

// The numbers every numeric flag and key must refuse: empty, not a number,
// trailing garbage, hex, past any type's range, not finite, control characters.
const std::vector<std::string> kBadNumbers = {
    "", "abc", "12abc", "1 2", " 7", "0x1A", "99999999999999999999999", "-99999999999999999999999", "1e400",
    "nan", "inf", "-inf", "1\x01", "3\n4", "--"};

class CliFuzz : public TempDirTest {
 protected:
  // A complete, valid command line for each subcommand, so that the flag under
  // test is the only thing wrong with it.
  std::map<std::string, std::vector<std::string>> bases() const {
    const std::string out = (dir_ / "out").string();
    return {
        {"env2d", {"--out", out}},
        {"scene3d", {"--out", out}},
        {"env3d", {"--actions", "f", "--out", out}},
        {"train", {"--out", out}},
        {"eval", {"--checkpoint", (dir_ / "run" / "checkpoint.pt").string()}},
        {"sweep", {(dir_ / "grid.json").string(), "--dry-run", "--out", out}},
        {"report", {(dir_ / "sweep").string(), "--no-plots", "--out", out}},
        {"attention", {"--run", (dir_ / "run").string(), "--out", out + ".png"}},
        {"record", {"--policy", "oracle", "--out", out + ".mp4"}},
    };
  }

  // A tiny trained run (with snapshots, for attention) and a sweep folder,
  // made once per test: the inputs the bases name.
  void SetUp() override {
    TempDirTest::SetUp();
    const Outcome t = call({"train", "--out", (dir_ / "run").string(), "model=sg_td", "steps=64", "num_envs=8",
                            "snapshot_every=32"});
    ASSERT_EQ(t.code, 0) << t.err;
    const fs::path r = dir_ / "sweep" / "easy" / "sg" / "seed1";
    fs::create_directories(r);
    write_file_atomic(r / "config.json", std::string(R"({"model": "sg", "seed": 1})"));
    write_file_atomic(r / "metrics.csv", std::string("update,env_steps,episodes,success_rate,wall_s\n1,100,100,0.5,1\n"));
    write_file_atomic(dir_ / "grid.json",
                      std::string(R"({"name": "g", "out": "runs", "common": {"steps": 64}, "models": ["sg"], "seeds": [1]})"));
    write_file_atomic(dir_ / "a_file", std::string("not a folder\n"));
    before_ = snapshot();
  }

  std::map<std::string, uintmax_t> snapshot() const {
    std::map<std::string, uintmax_t> files;
    for (const auto& e : fs::recursive_directory_iterator(dir_))
      files[fs::relative(e.path(), dir_).string()] = e.is_regular_file() ? e.file_size() : 0;
    return files;
  }

  // The contract for one bad command line; one of `names` (the flag, the
  // config key it sets, the path) must appear in the message.
  void expect_refused(const std::vector<std::string>& args, const std::vector<std::string>& names) {
    const Outcome o = call(args);
    SCOPED_TRACE(shown(args));
    EXPECT_EQ(o.code, 2) << o.err;
    EXPECT_EQ(o.err.rfind("relnav: error: ", 0), 0u) << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
    EXPECT_EQ(o.err.back(), '\n');
    EXPECT_TRUE(std::any_of(names.begin(), names.end(), [&](const std::string& n) { return o.err.find(n) != std::string::npos; }))
        << o.err;
    EXPECT_EQ(o.out, "");
    const auto after = snapshot();
    EXPECT_EQ(after, before_) << "the refused command wrote or removed files";
    if (after != before_) {  // keep one break from hiding the next cases
      for (const auto& [p, size] : after)
        if (!before_.count(p)) fs::remove_all(dir_ / p);
      before_ = snapshot();
    }
    ++cases_;
  }

  std::map<std::string, uintmax_t> before_;
  int cases_ = 0;
};

// Every numeric flag of every subcommand, found by walking the parser.
TEST_F(CliFuzz, EveryNumericFlagRefusesEveryMalformedNumber) {
  CLI::App app;
  cli::add_commands(app);
  const auto base = bases();
  int flags = 0;
  for (const CLI::App* sub : app.get_subcommands({})) {
    ASSERT_TRUE(base.count(sub->get_name())) << "no base command line for " << sub->get_name();
    for (const CLI::Option* o : sub->get_options()) {
      const std::string type = o->get_type_name();
      if (type != "INT" && type != "FLOAT") continue;
      ++flags;
      const std::string flag = o->get_name();
      for (const std::string& bad : kBadNumbers) {
        std::vector<std::string> args{sub->get_name()};
        const auto& b = base.at(sub->get_name());
        args.insert(args.end(), b.begin(), b.end());
        args.push_back(flag + "=" + bad);
        expect_refused(args, flag_and_key(flag));
      }
      if (type == "INT") {  // an integer flag takes no fraction, and none is negative
        for (const std::string bad : {"1.5", "1e3", "-1"}) {
          std::vector<std::string> args{sub->get_name()};
          const auto& b = base.at(sub->get_name());
          args.insert(args.end(), b.begin(), b.end());
          args.push_back(flag + "=" + bad);
          expect_refused(args, flag_and_key(flag));
        }
      }
    }
  }
  EXPECT_GE(flags, 30);  // the walk found the flags (39 when written)
  std::printf("%d numeric flags, %d cases\n", flags, cases_);
}

// Text flags: empty values and control characters; path flags also a file
// where a folder goes, a folder where a file goes, and names past NAME_MAX.
TEST_F(CliFuzz, EveryTextFlagRefusesEmptyControlAndImpossiblePaths) {
  CLI::App app;
  cli::add_commands(app);
  const auto base = bases();
  const std::set<std::string> out_dirs = {"env2d --out", "scene3d --out", "env3d --out", "train --out",
                                          "sweep --out", "report --out", "record --frames-dir"};
  const std::set<std::string> in_files = {"eval --checkpoint", "train --config", "report --reference",
                                          "record --checkpoint"};
  const std::string long_name = (dir_ / std::string(300, 'n')).string();
  int flags = 0;
  for (const CLI::App* sub : app.get_subcommands({})) {
    for (const CLI::Option* o : sub->get_options()) {
      if (o->get_type_name() != "TEXT" || o->get_name().rfind("--", 0) != 0) continue;
      const std::string flag = o->get_name(), where = sub->get_name() + " " + flag;
      ++flags;
      auto with = [&](const std::string& value) {
        std::vector<std::string> args{sub->get_name()};
        const auto& b = base.at(sub->get_name());
        for (size_t i = 0; i < b.size(); ++i) {
          if (b[i] == flag) {  // the base's own value for this flag is replaced
            ++i;
            continue;
          }
          args.push_back(b[i]);
        }
        args.push_back(flag + "=" + value);
        return args;
      };
      std::vector<std::string> bad;
      if (out_dirs.count(where)) bad = {"", (dir_ / "a_file").string(), (dir_ / "a_file" / "sub").string(), long_name};
      else if (in_files.count(where)) bad = {"", (dir_ / "none").string(), dir_.string(), long_name, (dir_ / "a_file").string()};
      else if (flag == "--out" || flag == "--run") bad = {"", (dir_ / "a_file" / "sub").string(), long_name};
      else bad = {"", "\x01", "zz\nzz"};
      for (const std::string& v : bad) {
        std::vector<std::string> names = flag_and_key(flag);
        if (v.find('/') != std::string::npos) names.push_back(v.substr(0, std::min<size_t>(v.size(), 40)));
        expect_refused(with(v), names);
      }
    }
  }
  EXPECT_GE(flags, 20);
  std::printf("%d text flags, %d cases\n", flags, cases_);
}

// Every config key, as a key=value override and as a JSON config file.
TEST_F(CliFuzz, EveryConfigKeyRefusesMalformedValuesOnTheCommandLineAndInJson) {
  const std::string out = (dir_ / "out").string();
  const TrainConfig fresh;
  const nlohmann::json defaults = config_to_json(fresh);
  const fs::path file = dir_ / "config.json";
  const std::string list_key = "cnn_widths";
  for (const std::string& key : config_keys()) {
    ASSERT_TRUE(defaults.contains(key)) << key;
    std::vector<std::string> bad = kBadNumbers;
    if (defaults[key].is_string() && key != list_key) bad = {"", "\x01", "zz\nzz", "nan"};
    // A value wrongly accepted would train: one step, so the break shows fast.
    const std::string one_step = key == "steps" ? "seed=1" : "steps=1";
    for (const std::string& v : bad) expect_refused({"train", "--out", out, key + "=" + v, one_step}, key_and_flag(key));
    // JSON: each key takes its own type; nothing is read from another.
    std::vector<nlohmann::json> wrong = {nullptr, nlohmann::json::array(), nlohmann::json::object(), "\x01"};
    if (defaults[key].is_number()) wrong.insert(wrong.end(), {"5", true});
    if (defaults[key].is_boolean()) wrong.insert(wrong.end(), {1, "true"});
    if (defaults[key].is_string()) wrong.insert(wrong.end(), {false, 1.5});
    for (const nlohmann::json& v : wrong) {
      write_file_atomic(file, nlohmann::json{{key, v}}.dump());
      before_ = snapshot();
      expect_refused({"train", "--config", file.string(), "--out", out, one_step}, key_and_flag(key));
    }
  }
  std::printf("%zu keys, %d cases\n", config_keys().size(), cases_);
}

}  // namespace
}  // namespace relnav
