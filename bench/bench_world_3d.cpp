// The 3D world's costs on the standard scene (sim/task3d/scene_3d.h, default config:
// random furniture, 4 distractors):
//   build/bench/bench_world_3d
// BM_PhysicsStep: Bullet steps/s of a settled scene (nothing sleeps, so a
// resting scene costs what a moving one does). BM_SceneReset: whole scenes/s,
// sampling + world construction + settling + verification. BM_RenderScene:
// RGB + depth + segmentation frames/s of the agent camera at 128 x 128.
#include <benchmark/benchmark.h>

#include <cstdint>

#include "sim/task3d/scene_3d.h"
#include "sim/physics/world_3d.h"

namespace relnav {
namespace {

void BM_PhysicsStep(benchmark::State& state) {
  Scene3DConfig cfg;
  cfg.num_distractors = static_cast<int>(state.range(0));
  Scene3D sc = generate_scene_3d(cfg, shared_default_catalog(), 1);
  for (auto _ : state) sc.world->step(1);
  state.counters["steps/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["bodies"] = sc.world->num_bodies();
}
BENCHMARK(BM_PhysicsStep)->ArgName("distractors")->Arg(4)->Arg(20)->UseRealTime();

void BM_SceneReset(benchmark::State& state) {
  Scene3DConfig cfg;
  cfg.num_distractors = static_cast<int>(state.range(0));
  const auto catalog = shared_default_catalog();
  uint64_t seed = 0;
  int64_t steps = 0;
  for (auto _ : state) {
    const Scene3D sc = generate_scene_3d(cfg, catalog, seed++);
    steps += sc.world->steps_taken();
    benchmark::DoNotOptimize(sc.target_id);
  }
  state.counters["scenes/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["settle_steps"] = static_cast<double>(steps) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_SceneReset)->ArgName("distractors")->Arg(4)->Arg(20)->UseRealTime();

void BM_RenderScene(benchmark::State& state) {
  Scene3DConfig cfg;
  const Scene3D sc = generate_scene_3d(cfg, shared_default_catalog(), 1);
  WorldRenderer r(cfg.width, cfg.height);
  RenderOutput out;
  for (auto _ : state) {
    r.render(*sc.world, sc.camera, &out);
    benchmark::DoNotOptimize(out.seg.data.data());
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
// threads:2 gives each thread its own scene and renderer (OSMesa context); frames/s is the total.
BENCHMARK(BM_RenderScene)->UseRealTime()->Threads(1)->Threads(2);

}  // namespace
}  // namespace relnav

BENCHMARK_MAIN();
