// The 3D navigate-and-choose env's costs (sim/task3d/env_3d.h, default config:
// random furniture, 128 x 128):
//   build/bench/bench_env_3d
// BM_EnvStep: env.step/s of one env on one thread: render (RGB-D-seg) +
// visibility count + partial graph rebuild (physics is not stepped per action).
// The action cycle is one move then twelve left turns (half a turn), so every
// step renders and the agent walks back and forth without touching anything.
// BM_BatchedEnvStep: env steps/s of 8 envs in a BatchedEnv on 1 and 2 threads
// (each thread renders with its own GL context and its own copy of the driver). BM_EnvReset: episodes
// started/s (scene sampling + settling + NavGrid + the first render).
// BM_MemoryPerEnv: resident memory growth per added env after its reset
// (/proc/self/statm), averaged over 32 envs; BM_MemoryPerScene the same for
// bare scenes; BM_MemoryPerRenderThread what a rendering thread adds. Run the memory lines in a fresh process each
// (--benchmark_filter): memory freed by earlier benchmarks is reused and hides growth.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "sim/env/batched_env.h"
#include "sim/task3d/env_3d.h"
#include "sim/render/render_gl.h"

namespace relnav {
namespace {

Env3DConfig bench_config(int distractors) {
  Env3DConfig c;
  c.scene.num_distractors = distractors;
  c.max_episode_steps = 1 << 30;  // no truncation inside the timed loop
  return c;
}

int cycle_action(int64_t k) { return k % 13 == 0 ? kActForward : kActTurnLeft; }

void BM_EnvStep(benchmark::State& state) {
  Env3D env(bench_config(static_cast<int>(state.range(0))));
  env.reset(1);
  int64_t k = 0;
  for (auto _ : state) {
    const StepOutput out = env.step(cycle_action(k++));
    benchmark::DoNotOptimize(out.reward);
  }
  state.counters["steps/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["graph_nodes"] = env.observation().graph.num_nodes();
}
BENCHMARK(BM_EnvStep)->ArgName("distractors")->Arg(4)->Arg(20)->UseRealTime();

void BM_BatchedEnvStep(benchmark::State& state) {
  const int n = 8, threads = static_cast<int>(state.range(0));
  const EnvFactory make = [](int) { return std::make_unique<Env3D>(bench_config(4)); };
  BatchedEnv batch(n, make, 7, threads);
  batch.reset();
  std::vector<int> actions(n);
  int64_t k = 0;
  // One untimed step so every pool thread has made its GL context.
  for (int i = 0; i < n; ++i) actions[static_cast<size_t>(i)] = cycle_action(k);
  batch.step(actions);
  ++k;
  for (auto _ : state) {
    for (int i = 0; i < n; ++i) actions[static_cast<size_t>(i)] = cycle_action(k);
    ++k;
    benchmark::DoNotOptimize(batch.step(actions).data());
  }
  state.counters["env_steps/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BatchedEnvStep)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime();

void BM_EnvReset(benchmark::State& state) {
  Env3D env(bench_config(static_cast<int>(state.range(0))));
  uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(env.reset(seed++).rgb.data.data());
  state.counters["resets/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EnvReset)->ArgName("distractors")->Arg(4)->Arg(20)->UseRealTime();

double resident_bytes() {
  long size = 0, resident = 0;
  FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return 0;
  if (std::fscanf(f, "%ld %ld", &size, &resident) != 2) resident = 0;
  std::fclose(f);
  return double(resident) * double(::sysconf(_SC_PAGESIZE));
}

// Pages only this process has written (/proc/self/smaps_rollup): resident
// memory less the library code a second copy of a library maps again from the
// page cache, which is what a copy really costs.
double private_dirty_bytes() {
  FILE* f = std::fopen("/proc/self/smaps_rollup", "r");
  if (f == nullptr) return 0;
  char line[256];
  double kib = 0;
  while (std::fgets(line, sizeof line, f)) {
    long v = 0;
    if (std::sscanf(line, "Private_Dirty: %ld kB", &v) == 1) kib = double(v);
  }
  std::fclose(f);
  return kib * 1024.0;
}

void BM_MemoryPerEnv(benchmark::State& state) {
  const int added = 32;
  const int distractors = static_cast<int>(state.range(0));
  for (auto _ : state) {
    std::vector<std::unique_ptr<Env3D>> envs;
    // The first env pays for the catalog, the GL context and the meshes.
    envs.push_back(std::make_unique<Env3D>(bench_config(distractors)));
    envs.back()->reset(0);
    const double before = resident_bytes();
    for (int i = 1; i <= added; ++i) {
      envs.push_back(std::make_unique<Env3D>(bench_config(distractors)));
      envs.back()->reset(static_cast<uint64_t>(i));
    }
    state.counters["KiB/env"] = (resident_bytes() - before) / added / 1024.0;
  }
}
BENCHMARK(BM_MemoryPerEnv)->ArgName("distractors")->Arg(4)->Arg(20)->Iterations(1)->UseRealTime();

// The same for bare settled scenes (World3D and its Bullet world), to tell the
// env's own share from the simulator's.
void BM_MemoryPerScene(benchmark::State& state) {
  const int added = 32;
  Scene3DConfig cfg;
  cfg.num_distractors = static_cast<int>(state.range(0));
  for (auto _ : state) {
    std::vector<Scene3D> scenes;
    scenes.reserve(added + 1);
    scenes.push_back(generate_scene_3d(cfg, shared_default_catalog(), 0));
    const double before = resident_bytes();
    for (int i = 1; i <= added; ++i) scenes.push_back(generate_scene_3d(cfg, shared_default_catalog(), uint64_t(i)));
    state.counters["KiB/scene"] = (resident_bytes() - before) / added / 1024.0;
  }
}
BENCHMARK(BM_MemoryPerScene)->ArgName("distractors")->Arg(4)->Iterations(1)->UseRealTime();

// What a rendering thread costs on top of its envs: the first one (the GL
// context, shaders, meshes; the driver library is mapped at start-up) and each
// further one (the same plus its private copy of the driver, sim/render/gl_functions.h).
void BM_MemoryPerRenderThread(benchmark::State& state) {
  for (auto _ : state) {
    const double start = resident_bytes(), start_dirty = private_dirty_bytes();
    Env3D first(bench_config(4));
    first.reset(0);
    const double after_first = resident_bytes(), after_first_dirty = private_dirty_bytes();
    double after_second = 0, after_second_dirty = 0;
    int copy = -1;
    std::thread([&] {
      Env3D second(bench_config(4));
      second.reset(1);
      after_second = resident_bytes();
      after_second_dirty = private_dirty_bytes();
      copy = loaded_driver_copies();
    }).join();
    state.counters["first_thread_KiB"] = (after_first - start) / 1024.0;
    state.counters["first_thread_dirty_KiB"] = (after_first_dirty - start_dirty) / 1024.0;
    state.counters["extra_thread_KiB"] = (after_second - after_first) / 1024.0;
    state.counters["extra_thread_dirty_KiB"] = (after_second_dirty - after_first_dirty) / 1024.0;
    state.counters["driver_copies"] = copy;
  }
}
BENCHMARK(BM_MemoryPerRenderThread)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace relnav

BENCHMARK_MAIN();
