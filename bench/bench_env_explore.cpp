// The exploratory task's costs (docs/task-explore.md), at the benchmark's
// setting: 64 x 64 RGB-D, 8 distractors, homes of ROOMS rooms:
//   build/bench/bench_env_explore
// BM_ExploreStep: env steps/s of one env on one thread with its resets
// amortised: the agent walks (one move, then twelve left turns), never
// chooses, and each episode ends at the 500-step limit, when the next one is
// reset inside the timed loop. BM_ExploreReset: episodes started/s (the home,
// its furniture and objects, settling, the navigation grid, the witness and
// the first render); BM_HomeScene the scene alone (generation with its checks
// and settling), without the env's grid, witness and render.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>

#include "sim/asset/asset_catalog.h"
#include "sim/task/task_config.h"
#include "sim/task3d/env_3d.h"
#include "sim/task3d/home_scene_3d.h"

namespace relnav {
namespace {

TaskConfig bench_task(int64_t rooms) {
  TaskConfig t;
  set_task_config_value(&t, "task", "explore");
  t = t.standard_setting();
  set_task_config_value(&t, "rooms", std::to_string(rooms));
  t.validate();
  return t;
}

int cycle_action(int64_t k) { return k % 13 == 0 ? kActForward : kActTurnLeft; }

void BM_ExploreStep(benchmark::State& state) {
  Env3D env(bench_task(state.range(0)).env_3d());
  uint64_t seed = 0;
  env.reset(seed++);
  int64_t k = 0, resets = 0;
  for (auto _ : state) {
    const StepOutput out = env.step(cycle_action(k++));
    if (out.done) {
      env.reset(seed++);
      ++resets;
    }
    benchmark::DoNotOptimize(out.reward);
  }
  state.counters["steps/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["resets"] = static_cast<double>(resets);
  state.counters["graph_nodes"] = env.observation().graph.num_nodes();
}
BENCHMARK(BM_ExploreStep)->ArgName("rooms")->Arg(3)->Arg(5)->Arg(9)->MinTime(3)->UseRealTime();

void BM_ExploreReset(benchmark::State& state) {
  Env3D env(bench_task(state.range(0)).env_3d());
  uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(env.reset(seed++).rgb.data.data());
}
BENCHMARK(BM_ExploreReset)->ArgName("rooms")->Arg(3)->Arg(5)->Arg(9)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_HomeScene(benchmark::State& state) {
  const Env3DConfig cfg = bench_task(state.range(0)).env_3d();
  const std::shared_ptr<const AssetCatalog> catalog = shared_default_catalog();
  uint64_t seed = 0;
  for (auto _ : state) {
    HomeScene3D h = generate_home_scene_3d(cfg.scene, cfg.home, catalog, seed++);
    benchmark::DoNotOptimize(h.scene.target_id);
  }
}
BENCHMARK(BM_HomeScene)->ArgName("rooms")->Arg(5)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace relnav

BENCHMARK_MAIN();
