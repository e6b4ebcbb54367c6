// The sweep file's parser (experiments/sweep_file.h), in process.
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/sweep_file.h"
#include "policy/train_config.h"
#include "sim/base/file_io.h"
#include "tests/temp_dir_test.h"

namespace relnav::experiments {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class SweepFile : public TempDirTest {
 protected:
  fs::path write(const std::string& text, const std::string& name = "grid.json") {
    const fs::path f = dir_ / name;
    write_file_atomic(f, text);
    return f;
  }
  // load_sweep's error for `text`; "" (and a failure) when it loads.
  std::string error_of(const std::string& text) {
    const fs::path f = write(text, "bad.json");
    try {
      load_sweep(f, "");
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    ADD_FAILURE() << "loaded: " << text;
    return "";
  }
  static std::vector<std::string> ids(const SweepSpec& spec) {
    std::vector<std::string> out;
    for (const SweepRun& r : spec.runs) out.push_back(r.id);
    return out;
  }
};

// A benchmark's page describes the recipe its sweep file gives, so the file
// must give every key the task's training defaults would otherwise fill in:
// a change of the defaults must not change what a benchmark reruns.
TEST_F(SweepFile, TheBenchmarksSweepsDoNotDependOnTheTasksTrainingDefaults) {
  for (const char* name : {"benchmark_2d_sweep.json", "benchmark_3d_sweep.json", "benchmark_3d_long_sweep.json",
                           "benchmark_3d_budget_sweep.json", "nav3d_sweep.json", "seed_report_sweep.json",
                           "slurm_ddppo_sweep.json"}) {
    const fs::path file = fs::path(RELNAV_SOURCE_DIR) / "bench" / name;
    ASSERT_TRUE(fs::exists(file)) << file;
    const SweepSpec spec = load_sweep(file, dir_ / "out");
    ASSERT_FALSE(spec.runs.empty()) << name;
    const json j = json::parse(read_file(file));
    for (const SweepRun& r : spec.runs) {
      // The run's keys as the file gives them, layered as load_sweep layers them.
      json keys = j.value("common", json::object());
      for (const auto& [k, v] : j.at("settings").at(r.setting).items()) keys[k] = v;
      keys["model"] = r.model;
      const json per_model = j.value("per_model", json::object());
      const json variant = per_model.value(r.model, json::object());
      for (const auto& [k, v] : variant.items()) keys[k] = v;
      keys["seed"] = r.seed;
      keys["threads"] = spec.threads_per_run;
      TrainConfig plain;
      apply_json(&plain, keys);
      EXPECT_EQ(r.config.dump(), config_to_json(plain).dump()) << name << " " << r.id;
    }
  }
}

TEST_F(SweepFile, AValidFileGivesEveryRunSeedBySeed) {
  const fs::path f = write(R"({"name": "tiny", "out": "runs", "jobs": 3, "threads_per_run": 2,
      "eval": {"episodes": 20, "seed": 5, "policy": "sample"},
      "common": {"steps": 64, "num_envs": 8},
      "settings": {"b": {}, "a": {"lr": 0.01}},
      "models": ["sg", "rgb"], "seeds": [2, 1]})");
  const SweepSpec spec = load_sweep(f, "");
  EXPECT_EQ(spec.name, "tiny");
  EXPECT_EQ(spec.out, dir_ / "runs");  // relative to the file's folder
  EXPECT_EQ(spec.jobs, 3);
  EXPECT_EQ(spec.threads_per_run, 2);
  EXPECT_EQ(spec.workers_per_run, 1);
  EXPECT_EQ(spec.eval_episodes, 20);
  EXPECT_EQ(spec.eval_seed, 5);
  EXPECT_TRUE(spec.eval_sample);
  // The settings in the JSON object's (sorted) order, the seeds in the file's,
  // seed by seed.
  const std::vector<std::string> want = {"a/sg/seed2", "a/rgb/seed2", "b/sg/seed2", "b/rgb/seed2",
                                         "a/sg/seed1", "a/rgb/seed1", "b/sg/seed1", "b/rgb/seed1"};
  EXPECT_EQ(ids(spec), want);
  const SweepRun& r = spec.runs[1];
  EXPECT_EQ(r.setting, "a");
  EXPECT_EQ(r.model, "rgb");
  EXPECT_EQ(r.seed, 2u);
  EXPECT_EQ(r.dir, dir_ / "runs" / "a" / "rgb" / "seed2");
  EXPECT_EQ(r.steps, 64);
  EXPECT_EQ(r.config.at("model"), "rgb");
  EXPECT_EQ(r.config.at("seed"), 2);
  EXPECT_EQ(r.config.at("threads"), 2);
  EXPECT_EQ(r.config.at("steps"), 64);
  EXPECT_EQ(r.config.at("num_envs"), 8);
  EXPECT_DOUBLE_EQ(r.config.at("lr").get<double>(), 0.01);
  EXPECT_DOUBLE_EQ(spec.runs[2].config.at("lr").get<double>(), 1e-3);  // b: the default
}

TEST_F(SweepFile, DefaultsNameFromTheFileAndOutOverrideReplacesOut) {
  const fs::path f = write(R"({"models": ["sg"], "seeds": [4]})", "my_grid.json");
  const SweepSpec spec = load_sweep(f, dir_ / "elsewhere");
  EXPECT_EQ(spec.name, "my_grid");
  EXPECT_EQ(spec.out, dir_ / "elsewhere");
  EXPECT_EQ(spec.jobs, 0);
  EXPECT_EQ(spec.threads_per_run, 1);
  EXPECT_EQ(spec.eval_episodes, 1000);
  EXPECT_EQ(spec.eval_seed, 0);
  EXPECT_FALSE(spec.eval_sample);  // greedy
  EXPECT_EQ(ids(spec), std::vector<std::string>{"default/sg/seed4"});
  EXPECT_EQ(spec.runs[0].dir, dir_ / "elsewhere" / "default" / "sg" / "seed4");
  const SlurmSpec& sl = spec.slurm;
  EXPECT_EQ(sl.nodes, 1);
  EXPECT_EQ(sl.cpus_per_task, 0);
  EXPECT_EQ(sl.time, "04:00:00");
  EXPECT_EQ(sl.stop_before_limit_s, 120);
  EXPECT_TRUE(sl.partition.empty() && sl.account.empty() && sl.mem.empty());
  // An override wins over the file's own "out" too.
  const fs::path g = write(R"({"out": "runs", "models": ["sg"], "seeds": [1]})");
  EXPECT_EQ(load_sweep(g, "").out, dir_ / "runs");
  EXPECT_EQ(load_sweep(g, dir_ / "o").out, dir_ / "o");
}

// common, then the setting's keys, then the model's per_model keys; the
// run's own seed and the sweep's threads last.
TEST_F(SweepFile, SettingsLayerOverCommonAndPerModelOverBoth) {
  const fs::path f = write(R"({"out": "runs", "threads_per_run": 3,
      "common": {"steps": 32, "num_envs": 4, "lr": 0.1, "seed": 99, "threads": 7},
      "settings": {"fast": {"lr": 0.2, "num_envs": 6}, "plain": {}},
      "models": ["sg", "v"], "seeds": [1],
      "per_model": {"v": {"model": "sg", "memory": "gru", "lr": 0.3}}})");
  const SweepSpec spec = load_sweep(f, "");
  ASSERT_EQ(ids(spec), (std::vector<std::string>{"fast/sg/seed1", "fast/v/seed1", "plain/sg/seed1", "plain/v/seed1"}));
  const json& fast_sg = spec.runs[0].config;
  const json& fast_v = spec.runs[1].config;
  const json& plain_sg = spec.runs[2].config;
  const json& plain_v = spec.runs[3].config;
  EXPECT_DOUBLE_EQ(plain_sg.at("lr").get<double>(), 0.1);  // common
  EXPECT_DOUBLE_EQ(fast_sg.at("lr").get<double>(), 0.2);   // the setting over common
  EXPECT_DOUBLE_EQ(fast_v.at("lr").get<double>(), 0.3);    // per_model over the setting
  EXPECT_DOUBLE_EQ(plain_v.at("lr").get<double>(), 0.3);
  EXPECT_EQ(fast_sg.at("num_envs"), 6);
  EXPECT_EQ(fast_v.at("num_envs"), 6);
  EXPECT_EQ(plain_v.at("num_envs"), 4);
  // A variant: its folder and id keep its name, its config the model it names.
  EXPECT_EQ(spec.runs[1].model, "v");
  EXPECT_EQ(spec.runs[1].dir, dir_ / "runs" / "fast" / "v" / "seed1");
  EXPECT_EQ(fast_v.at("model"), "sg");
  EXPECT_EQ(fast_v.at("memory"), "gru");
  EXPECT_EQ(fast_sg.at("memory"), "none");
  for (const SweepRun& r : spec.runs) {
    EXPECT_EQ(r.config.at("seed"), 1) << r.id;     // the run's seed, not common's
    EXPECT_EQ(r.config.at("threads"), 3) << r.id;  // threads_per_run, not common's
  }
}

TEST_F(SweepFile, ReadsSlurmSettings) {
  const fs::path f = write(R"({"out": "runs", "models": ["sg"], "seeds": [1], "workers_per_run": 4,
      "slurm": {"nodes": 2, "cpus_per_task": 3, "time": "1-12:00:00", "stop_before_limit_s": 0,
                "partition": "gpu,cpu", "account": "proj-1", "mem": "8G"}})");
  const SweepSpec spec = load_sweep(f, "");
  EXPECT_EQ(spec.workers_per_run, 4);
  EXPECT_EQ(spec.slurm.nodes, 2);
  EXPECT_EQ(spec.slurm.cpus_per_task, 3);
  EXPECT_EQ(spec.slurm.time, "1-12:00:00");
  EXPECT_EQ(spec.slurm.stop_before_limit_s, 0);
  EXPECT_EQ(spec.slurm.partition, "gpu,cpu");
  EXPECT_EQ(spec.slurm.account, "proj-1");
  EXPECT_EQ(spec.slurm.mem, "8G");
}

TEST_F(SweepFile, BadFieldsAreInvalidArgumentsNamingTheFileAndTheField) {
  const std::string ok = R"("out": "runs", "models": ["sg"], "seeds": [1])";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{not json", "not valid JSON"},
      {"[1]", "must be a JSON object"},
      {"{" + ok + R"(, "colour": 1})", "unknown field 'colour'"},
      {R"({"models": ["sg"], "seeds": [1]})", "no \"out\" folder"},
      {R"({"out": "runs", "seeds": [1]})", "models must be a non-empty list"},
      {R"({"out": "runs", "models": [], "seeds": [1]})", "models must be a non-empty list"},
      {R"({"out": "runs", "models": ["sg"]})", "seeds must be a non-empty list"},
      {R"({"out": "runs", "models": ["sg"], "seeds": [-1]})", "seeds must be non-negative integers"},
      {R"({"out": "runs", "models": [3], "seeds": [1]})", "models must be strings"},
      {R"({"out": "runs", "models": ["cnn"], "seeds": [1]})", "run default/cnn/seed1: "},
      {R"({"out": "runs", "models": ["sg"], "seeds": [1, 2, 1]})", "seeds: 1 is listed twice"},
      {R"({"out": "runs", "models": ["sg", "sg"], "seeds": [1]})", "models: \"sg\" is listed twice"},
      {"{" + ok + R"(, "settings": {"a/b": {}}})", "setting name 'a/b'"},
      {"{" + ok + R"(, "settings": {}})", "settings must be an object"},
      {"{" + ok + R"(, "settings": {"a": 3}})", "settings.a must be an object of config keys"},
      {"{" + ok + R"(, "common": 4})", "common must be an object of config keys"},
      {"{" + ok + R"(, "common": {"lr": "fast"}})", "lr"},
      {"{" + ok + R"(, "jobs": -1})", "jobs (0: one per core) must be an integer in 0..256, not -1"},
      {"{" + ok + R"(, "jobs": 1.5})", "jobs (0: one per core) must be an integer"},
      {"{" + ok + R"(, "threads_per_run": 1e30})", "threads_per_run (0: all cores) must be an integer in 0..256"},
      {"{" + ok + R"(, "workers_per_run": 0})", "workers_per_run must be an integer in 1..256"},
      {"{" + ok + R"(, "eval": {"episodes": 0}})", "eval.episodes must be an integer in 1..10000000"},
      {"{" + ok + R"(, "eval": {"seed": 1e12}})", "eval.seed must be an integer"},
      {"{" + ok + R"(, "eval": 5})", "eval must be an object"},
      {"{" + ok + R"(, "eval": {"policy": "argmax"}})", "eval.policy must be \"greedy\" or \"sample\", got \"argmax\""},
      {"{" + ok + R"(, "eval": {"policy": true}})", "eval.policy must be \"greedy\" or \"sample\", got true"},
      {R"({"out": "runs", "models": ["x/y"], "seeds": [1], "per_model": {"x/y": {"model": "sg"}}})", "model name 'x/y'"},
      {R"({"out": "runs", "models": ["v"], "seeds": [1], "per_model": {"v": {"model": 3}}})",
       "per_model.v.model must be a model name"},
      {R"({"out": "runs", "models": ["v"], "seeds": [1], "per_model": 2})", "per_model must be an object"},
      {R"({"out": 3, "models": ["sg"], "seeds": [1]})", "wrong type of field"},
      {"{" + ok + R"(, "slurm": 1})", "slurm must be an object"},
      {"{" + ok + R"(, "slurm": {"qos": "x"}})", "unknown field 'slurm.qos'"},
      {"{" + ok + R"(, "workers_per_run": 3, "slurm": {"nodes": 2}})", "slurm.nodes (2) must divide workers_per_run (3)"},
      {"{" + ok + R"(, "slurm": {"nodes": 0}})", "slurm.nodes must be an integer in 1..4096"},
      {"{" + ok + R"(, "slurm": {"time": "1 h"}})", "slurm.time '1 h' is not a Slurm time"},
      {"{" + ok + R"(, "slurm": {"time": 5}})", "slurm.time must be a string"},
      {"{" + ok + R"(, "slurm": {"partition": ""}})", "slurm.partition '' is not a partition name"},
      {"{" + ok + R"(, "slurm": {"mem": "8 G"}})", "slurm.mem '8 G' is not a memory size"},
      {"{" + ok + R"(, "slurm": {"stop_before_limit_s": -5}})", "slurm.stop_before_limit_s must be an integer in 0..65535"},
  };
  for (const auto& [text, needle] : cases) {
    const std::string e = error_of(text);
    EXPECT_EQ(e.rfind("sweep " + (dir_ / "bad.json").string() + ": ", 0), 0u) << text << "\n" << e;
    EXPECT_NE(e.find(needle), std::string::npos) << text << "\n" << e;
  }
  try {
    load_sweep(dir_ / "none.json", "");
    ADD_FAILURE() << "a missing file loaded";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("none.json"), std::string::npos) << e.what();
  }
}

TEST_F(SweepFile, OnlyRunKeepsOneRunAndOneJob) {
  const SweepSpec spec = load_sweep(write(R"({"out": "runs", "jobs": 4, "models": ["sg", "rgb"], "seeds": [1, 2]})"), "");
  const SweepSpec one = only_run(spec, "default/rgb/seed2");
  ASSERT_EQ(one.runs.size(), 1u);
  EXPECT_EQ(one.runs[0].id, "default/rgb/seed2");
  EXPECT_EQ(one.jobs, 1);
  EXPECT_EQ(one.out, spec.out);
  try {
    only_run(spec, "default/rgb/seed3");
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), ("--only: sweep grid has no run 'default/rgb/seed3'"));
  }
}

TEST_F(SweepFile, ARunIsFinishedWithItsEvalAndTheSameConfig) {
  const SweepSpec spec = load_sweep(write(R"({"out": "runs", "models": ["sg"], "seeds": [1]})"), "");
  const SweepRun& r = spec.runs[0];
  EXPECT_FALSE(run_finished(r));
  EXPECT_EQ(recorded_config(r), "");
  fs::create_directories(r.dir);
  write_file_atomic(r.dir / "run.json", r.config.dump(2) + "\n");
  EXPECT_FALSE(run_finished(r));  // no eval.json yet
  write_file_atomic(r.dir / "eval.json", "{}");
  EXPECT_TRUE(run_finished(r));
  EXPECT_TRUE(finished_with(r, recorded_config(r)));
  json changed = r.config;
  changed["lr"] = 0.5;
  write_file_atomic(r.dir / "run.json", changed.dump(2) + "\n");
  EXPECT_FALSE(run_finished(r));  // another config: not this run's result

  // A run.json from before relnav had a key (here premap, rooms) is this run's
  // while the key is at its default, and not once it is not.
  json older = r.config;
  older.erase("premap");
  older.erase("rooms");
  EXPECT_TRUE(records_run(r, older.dump(2) + "\n"));
  write_file_atomic(r.dir / "run.json", older.dump() + "\n");
  EXPECT_TRUE(run_finished(r));
  SweepRun premapped = r;
  premapped.config["premap"] = true;
  EXPECT_FALSE(records_run(premapped, older.dump(2) + "\n"));
  json unknown = r.config;
  unknown["frobnicate"] = 1;  // a key relnav no longer knows
  EXPECT_FALSE(records_run(r, unknown.dump()));
  EXPECT_FALSE(records_run(r, "not json"));
  EXPECT_FALSE(records_run(r, ""));
}

}  // namespace
}  // namespace relnav::experiments
