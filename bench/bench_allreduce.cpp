// DD-PPO's communication cost: for each model the benchmark trains, its
// parameter count and the time of one all-reduce of its flattened gradients
// between workers on this machine (threads of this process over loopback TCP
// and Gloo, as `relnav train --nproc` uses), and per update (one all-reduce
// per minibatch: update_epochs x num_minibatches of the benchmark's settings).
//   bench_allreduce [--workers N] [--repeats K]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "policy/checkpoint.h"
#include "policy/distributed.h"
#include "policy/torch_runtime.h"
#include "sim/base/local_port.h"

namespace {

using namespace relnav;

struct Case {
  const char* name;
  std::vector<const char*> keys;
  int minibatches_per_update;  // update_epochs x num_minibatches
};

// Median milliseconds of one all-reduce of `numel` floats over `workers`.
double allreduce_ms(int64_t numel, int workers, int repeats) {
  const int port = free_local_port();
  std::vector<double> times;
  std::vector<std::thread> threads;
  std::vector<std::string> errors(static_cast<size_t>(workers));
  for (int r = 0; r < workers; ++r)
    threads.emplace_back([&, r] {
      try {
        DistConfig d = DistConfig::on_this_host(r, workers, port);
        d.timeout_s = 60;
        ProcessGroup pg(d);
        torch::Tensor t = torch::ones({numel});
        for (int k = 0; k < 3 + repeats; ++k) {
          const auto t0 = std::chrono::steady_clock::now();
          pg.allreduce_sum(t, "the benchmark buffer");
          const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
          if (r == 0 && k >= 3) times.push_back(ms);
        }
      } catch (const std::exception& e) {
        errors[static_cast<size_t>(r)] = e.what();
      }
    });
  for (auto& t : threads) t.join();
  for (const auto& e : errors)
    if (!e.empty()) throw std::runtime_error(e);
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"DD-PPO all-reduce cost per model"};
  int workers = 2, repeats = 21;
  app.add_option("--workers", workers, "Workers (threads of this process)")->check(CLI::Range(2, 16));
  app.add_option("--repeats", repeats, "Timed all-reduces per model")->check(CLI::Range(1, 1000));
  CLI11_PARSE(app, argc, argv);
  set_torch_threads(1);
  const std::vector<const char*> bench3d = {"task=3d", "width=64", "height=64", "distractors=4",
                                            "cnn_widths=16,32,64", "cnn_blocks=1", "cnn_pool_grid=2"};
  auto with = [](std::vector<const char*> base, std::initializer_list<const char*> more) {
    base.insert(base.end(), more.begin(), more.end());
    return base;
  };
  // 2D: the trainer's defaults (4 epochs x 2 minibatches); 3D: the benchmark's (4 x 4).
  const std::vector<Case> cases = {
      {"2d rgb", {"task=2d", "model=rgb"}, 8},
      {"2d rgb_sg", {"task=2d", "model=rgb_sg"}, 8},
      {"2d rgb_sg_td", {"task=2d", "model=rgb_sg_td"}, 8},
      {"2d rgb_sg_ln", {"task=2d", "model=rgb_sg_ln"}, 8},
      {"2d sg_td", {"task=2d", "model=sg_td"}, 8},
      {"3d rgbd", with(bench3d, {"model=rgbd"}), 16},
      {"3d rgbd_sg_td", with(bench3d, {"model=rgbd_sg_td"}), 16},
      {"3d rgbd_sg_td gru", with(bench3d, {"model=rgbd_sg_td", "memory=gru"}), 16},
      {"3d rgbd_sg_ln", with(bench3d, {"model=rgbd_sg_ln"}), 16},
  };
  std::printf("| model | parameters | gradient MB | all-reduce ms (median of %d, %d workers) | per update ms |\n",
              repeats, workers);
  std::printf("| --- | ---: | ---: | ---: | ---: |\n");
  for (const Case& c : cases) {
    TrainConfig cfg;
    for (const char* kv : c.keys) apply_override(&cfg, kv);
    int64_t params = 0;
    for (const auto& p : build_model(cfg)->parameters()) params += p.numel();
    const double ms = allreduce_ms(params, workers, repeats);
    std::printf("| %s | %lld | %.2f | %.2f | %.1f |\n", c.name, static_cast<long long>(params), params * 4 / 1e6, ms,
                ms * c.minibatches_per_update);
    std::fflush(stdout);
  }
  return 0;
}
