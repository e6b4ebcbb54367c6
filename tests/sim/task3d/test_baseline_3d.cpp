// The 3D task is a benchmark others cite: for the same seed and settings its
// scenes and episodes must stay bitwise what they were when this fixture was
// recorded (tests/sim/task3d/fixtures/baseline_3d.json). New tasks and scene
// machinery are opt-in; a deliberate change of the 3D task re-records the
// fixture (RELNAV_RECORD_BASELINE=1) and is documented as a new baseline.
#include "sim/io/episode_io_3d.h"
#include "sim/task/task_config.h"
#include "sim/task3d/oracle_3d.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace relnav {
namespace {

using json = nlohmann::ordered_json;

const std::filesystem::path kFixture = std::filesystem::path(RELNAV_FIXTURES_DIR) / "baseline_3d.json";

// FNV-1a, 64 bit: a digest that needs no library and never changes.
class Digest {
 public:
  void add(const void* data, size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < bytes; ++i) h_ = (h_ ^ p[i]) * 0x100000001b3ull;
  }
  template <class T>
  void add(const std::vector<T>& v) {
    add(v.data(), v.size() * sizeof(T));
  }
  std::string hex() const {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h_));
    return buf;
  }

 private:
  uint64_t h_ = 0xcbf29ce484222325ull;
};

std::string observation_digest(const Observation& o) {
  Digest d;
  d.add(o.rgb.data);
  d.add(o.depth.data);
  const GraphTensors g = to_tensors(o.graph);
  d.add(g.node_type);
  d.add(g.category);
  d.add(g.features);
  d.add(g.edge_index);
  d.add(g.edge_type);
  return d.hex();
}

// The benchmark's 3D task (bench/benchmark_3d_sweep.json), for training or as evaluation plays it.
TaskConfig benchmark_task(bool training) {
  TaskConfig t;
  for (const auto& [k, v] : std::vector<std::pair<std::string, std::string>>{
           {"task", "3d"}, {"distractors", "4"}, {"width", "64"}, {"height", "64"}, {"max_episode_steps", "60"},
           {"failure_penalty", "1"}, {"timeout_penalty", "1"}, {"curriculum_start_prob", "0.5"},
           {"curriculum_start_distance", "0.5"}})
    set_task_config_value(&t, k, v);
  t.validate();
  return training ? t : t.for_evaluation();
}

// One episode, played by the oracle or by actions drawn from the seed.
json play(Env3D& env, uint64_t seed, bool oracle_plays) {
  json ep = {{"seed", seed}, {"player", oracle_plays ? "oracle" : "random"}};
  const Observation& first = env.reset(seed);
  ep["scene"] = [&] {
    Digest d;
    const std::string state = scene_3d_state_json(env.scene()).dump();
    d.add(state.data(), state.size());
    return d.hex();
  }();
  ep["goal"] = env.scene().goal.text;
  json steps = json::array();
  steps.push_back({{"obs", observation_digest(first)}});
  Oracle3D oracle;
  uint64_t draw = seed * 0x9E3779B97F4A7C15ull + 1;
  StepOutput out;
  do {
    draw = draw * 6364136223846793005ull + 1442695040888963407ull;
    // Random play chooses rarely (1 in 48), so that it walks (into furniture and
    // walls too) and sometimes runs out of steps.
    const int action = oracle_plays ? oracle.act(env) : ((draw >> 33) % 48 == 0 ? 3 : static_cast<int>((draw >> 40) % 3));
    out = env.step(action);
    steps.push_back({{"action", action}, {"reward", out.reward}, {"obs", observation_digest(*out.observation)}});
  } while (!out.done);
  ep["steps"] = steps;
  ep["outcome"] = static_cast<int>(out.info.outcome);
  ep["spl"] = out.info.spl;
  return ep;
}

json record() {
  json eps = json::array();
  for (const bool training : {false, true}) {
    const auto env_ptr = benchmark_task(training).make_env();
    auto& env = dynamic_cast<Env3D&>(*env_ptr);
    for (uint64_t seed : {0, 1, 2, 3, 4, 5}) {
      json ep = play(env, seed + (training ? 1000 : 0), seed % 2 == 0);
      ep["training"] = training;
      eps.push_back(ep);
    }
  }
  return eps;
}

TEST(Baseline3D, ScenesAndEpisodesAreBitwiseTheRecordedOnes) {
  const json now = record();
  if (const char* r = std::getenv("RELNAV_RECORD_BASELINE"); r != nullptr && std::string(r) == "1") {
    std::ofstream(kFixture) << json{{"episodes", now}}.dump(1) << "\n";
    GTEST_SKIP() << "recorded " << kFixture;
  }
  std::ifstream in(kFixture);
  ASSERT_TRUE(in) << "cannot read " << kFixture;
  const json want = json::parse(in)["episodes"];
  ASSERT_EQ(want.size(), now.size());
  for (size_t i = 0; i < want.size(); ++i) {
    const json &w = want[i], &n = now[i];
    const std::string what = "episode seed " + std::to_string(w["seed"].get<uint64_t>()) + " (" +
                             w["player"].get<std::string>() + (w["training"].get<bool>() ? ", training" : "") + ")";
    EXPECT_EQ(n["scene"], w["scene"]) << what << ": the scene differs";
    EXPECT_EQ(n["goal"], w["goal"]) << what;
    const size_t steps = std::min(w["steps"].size(), n["steps"].size());
    for (size_t s = 0; s < steps; ++s)
      if (n["steps"][s] != w["steps"][s]) {
        ADD_FAILURE() << what << ": step " << s << " differs: now " << n["steps"][s].dump() << ", recorded "
                      << w["steps"][s].dump();
        break;
      }
    EXPECT_EQ(n["steps"].size(), w["steps"].size()) << what << ": episode length";
    EXPECT_EQ(n["outcome"], w["outcome"]) << what;
    EXPECT_EQ(n["spl"], w["spl"]) << what;
  }
}

}  // namespace
}  // namespace relnav
