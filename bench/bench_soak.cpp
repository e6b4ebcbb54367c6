// Soak: does memory level off over long runs? Four phases, each printing the
// process's resident set (RSS) and malloc's bytes in use at its start, middle
// and end, the tensor pool's bytes (live + idle; its blocks from 1 MiB are
// mappings malloc does not count), and the RSS growth per million steps over
// its second half (after warm-up, where a leak shows as a steady slope):
//   env2d  random actions in 2D envs, 0-75 distractors (default 1,000,000 episodes)
//   env3d  random actions in 3D envs (default 100,000 steps)
//   eval   evaluate() of an untrained rgb_sg_td on the 2D task (default 200,000 episodes)
//   train  train() of sg_td on the 2D task (default 200,000 steps)
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "policy/checkpoint.h"
#include "policy/torch_runtime.h"
#include "policy/trainer.h"
#include "sim/env/batched_env.h"
#include "sim/base/rng.h"
#include "sim/task/task_config.h"

namespace {

using namespace relnav;
namespace fs = std::filesystem;

struct Memory {
  double rss_mb = 0, heap_mb = 0, pool_mb = 0;
};

Memory now() {
  Memory m;
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  m.rss_mb = static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / (1 << 20);
  const struct mallinfo2 mi = ::mallinfo2();
  m.heap_mb = static_cast<double>(mi.uordblks + mi.hblkhd) / (1 << 20);
  const TensorPoolStats pool = tensor_pool_stats();
  m.pool_mb = static_cast<double>(pool.live_bytes + pool.idle_bytes) / (1 << 20);
  return m;
}

void print_row(const char* name, int64_t steps, double secs, const Memory& start, const Memory& mid,
               const Memory& end, double second_half_steps) {
  std::printf("| %-5s | %10lld | %7.0f | %6.1f / %6.1f / %6.1f | %6.1f / %6.1f / %6.1f | %6.1f / %6.1f | %+8.2f |\n",
              name, static_cast<long long>(steps), secs, start.rss_mb, mid.rss_mb, end.rss_mb, start.heap_mb,
              mid.heap_mb, end.heap_mb, mid.pool_mb, end.pool_mb,
              (end.rss_mb - mid.rss_mb) / std::max(1.0, second_half_steps) * 1e6);
  std::fflush(stdout);
}

// Runs `chunk(k)` for k = 0..chunks-1 (each `steps_per_chunk` steps), sampling
// memory before the first, after the middle one and after the last.
void phase(const char* name, int chunks, int64_t steps_per_chunk, const std::function<void(int)>& chunk) {
  const auto t0 = std::chrono::steady_clock::now();
  const Memory start = now();
  Memory mid;
  for (int k = 0; k < chunks; ++k) {
    chunk(k);
    if (k == chunks / 2 - 1) mid = now();
    std::fprintf(stderr, "\r%s: %d/%d", name, k + 1, chunks);
  }
  const Memory end = now();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double second_half = static_cast<double>(steps_per_chunk) * (chunks - chunks / 2);
  std::fprintf(stderr, "\r");
  print_row(name, steps_per_chunk * chunks, secs, start, mid, end, second_half);
}

void random_steps(BatchedEnv& envs, int64_t steps, Rng& rng) {
  const int n = envs.size(), a = envs.spec().num_actions();
  std::vector<int> actions(static_cast<size_t>(n));
  for (int64_t s = 0; s < steps; s += n) {
    for (int& x : actions) x = static_cast<int>(rng.uniform_int(0, a - 1));
    envs.step(actions);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_soak: RSS over long 2D/3D env, eval and training runs"};
  int64_t env2d = 1000000, env3d = 100000, eval = 200000, train_steps = 200000;
  int threads = 2, chunks = 10;
  std::string eval_model = "rgb_sg_td";
  app.add_option("--env2d-episodes", env2d)->check(CLI::NonNegativeNumber);
  app.add_option("--env3d-steps", env3d)->check(CLI::NonNegativeNumber);
  app.add_option("--eval-episodes", eval)->check(CLI::NonNegativeNumber);
  app.add_option("--train-steps", train_steps)->check(CLI::NonNegativeNumber);
  app.add_option("--eval-model", eval_model, "Model the eval phase plays (untrained)");
  app.add_option("--threads", threads)->check(CLI::Range(1, 64));
  app.add_option("--chunks", chunks, "Samples per phase (the middle one splits it)")->check(CLI::Range(2, 1000));
  CLI11_PARSE(app, argc, argv);
  set_torch_threads(threads);

  std::printf("| phase | steps | wall s | RSS MB start / mid / end | malloc in use MB start / mid / end | tensor pool MB mid / end | RSS MB per 1M steps, 2nd half |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- |\n");
  TaskConfig t2;
  t2.distractors = "0:75";
  t2.dummy_types = "3";
  t2.validate();
  if (env2d > 0) {
    BatchedEnv envs(64, [&t2](int) { return t2.make_env(); }, 1, threads);
    envs.reset();
    Rng rng(7);
    phase("env2d", chunks, env2d / chunks, [&](int) { random_steps(envs, env2d / chunks, rng); });
  }
  if (env3d > 0) {
    TaskConfig t3;
    t3.kind = TaskKind::k3D;
    t3.width = t3.height = 64;
    t3.distractors = "4";
    t3.validate();
    BatchedEnv envs(16, [&t3](int) { return t3.make_env(); }, 1, threads);
    envs.reset();
    Rng rng(8);
    phase("env3d", chunks, env3d / chunks, [&](int) { random_steps(envs, env3d / chunks, rng); });
  }
  if (eval > 0) {
    TrainConfig cfg;
    cfg.task = t2;
    cfg.model = eval_model;
    cfg.threads = threads;
    PolicyModel model = build_model(cfg);
    phase("eval", chunks, eval / chunks, [&](int k) { evaluate(model, cfg, eval / chunks, static_cast<uint64_t>(k)); });
  }
  if (train_steps > 0) {
    TrainConfig cfg;
    cfg.task = t2;
    cfg.model = "sg_td";
    cfg.threads = threads;
    cfg.steps = train_steps;
    const fs::path dir = fs::temp_directory_path() / ("relnav_soak_" + std::to_string(::getpid()));
    TrainOptions opts;
    opts.out_dir = dir;
    opts.progress = false;
    // train() is one call: sampled from its per-update hook, at the same
    // fractions as the other phases.
    const int64_t per_chunk = train_steps / chunks;
    const auto t0 = std::chrono::steady_clock::now();
    const Memory start = now();
    Memory mid;
    int64_t steps = 0, mid_steps = 0;
    const int64_t batch = cfg.batch_size();
    opts.should_stop = [&] {
      steps += batch;
      if (mid_steps == 0 && steps >= per_chunk * (chunks / 2)) {
        mid = now();
        mid_steps = steps;
      }
      return false;
    };
    train(cfg, opts);
    const Memory end = now();
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    print_row("train", train_steps, secs, start, mid, end, static_cast<double>(steps - mid_steps));
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  return 0;
}
