// Env steps per second for the 2D task: each step is one episode, so it
// includes scene generation, rendering and the scene graph.
//   build/bench/bench_env_2d
#include <benchmark/benchmark.h>

#include <memory>

#include "sim/env/batched_env.h"
#include "sim/task2d/env_2d.h"
#include "sim/task2d/render_2d.h"

namespace relnav {
namespace {

Env2DConfig config(int distractors) {
  Env2DConfig cfg;
  cfg.min_distractors = cfg.max_distractors = distractors;
  cfg.dummy_types = parse_dummy_types("1");
  return cfg;
}

void BM_Env2D_Single(benchmark::State& state) {
  Env2D env(config(static_cast<int>(state.range(0))));
  uint64_t seed = 0;
  env.reset(seed++);
  for (auto _ : state) {
    benchmark::DoNotOptimize(env.step(0).reward);
    env.reset(seed++);
  }
  state.counters["steps/s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                 benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Env2D_Single)->ArgName("distractors")->Arg(0)->Arg(75)->UseRealTime();

void BM_Env2D_Batched(benchmark::State& state) {
  const int distractors = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  constexpr int kEnvs = 64;
  BatchedEnv batch(
      kEnvs, [&](int) { return std::make_unique<Env2D>(config(distractors)); }, 0, threads);
  batch.reset();
  const std::vector<int> actions(kEnvs, 1);
  for (auto _ : state) benchmark::DoNotOptimize(batch.step(actions).data());
  state.counters["steps/s"] = benchmark::Counter(static_cast<double>(state.iterations()) * kEnvs,
                                                 benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Env2D_Batched)
    ->ArgNames({"distractors", "threads"})
    ->Args({0, 2})
    ->Args({75, 1})
    ->Args({75, 2})
    ->UseRealTime();

// The pieces of one step, at 75 distractors.
void BM_Env2D_Part(benchmark::State& state) {
  const Env2DConfig cfg = config(75);
  Rng rng(1);
  Scene2D scene;
  ImageU8 img;
  SceneGraph graph;
  generate_scene_2d(cfg, &rng, &scene);
  for (auto _ : state) {
    switch (state.range(0)) {
      case 0: generate_scene_2d(cfg, &rng, &scene); break;
      case 1: render_scene_2d(scene, &img); break;
      case 2: build_graph_2d(scene, &graph); break;
      case 3: render_scene_2d_opencv(scene, &img); break;
    }
    benchmark::ClobberMemory();
  }
  static const char* const kNames[] = {"generate", "render", "graph", "render with OpenCV LINE_AA"};
  state.SetLabel(kNames[state.range(0)]);
}
BENCHMARK(BM_Env2D_Part)->ArgName("part")->DenseRange(0, 3);

}  // namespace
}  // namespace relnav

BENCHMARK_MAIN();
