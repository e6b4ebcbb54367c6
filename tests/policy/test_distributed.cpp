// DD-PPO on localhost: the workers run as threads of this process, each with
// its own process group member, over real TCP and Gloo.
#include "policy/distributed.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <functional>
#include <memory>
#include <thread>

#include "policy/checkpoint.h"
#include "policy/trainer.h"
#include "sim/base/local_port.h"
#include "tests/policy/trainer_test_util.h"
#include "tests/temp_dir_test.h"

namespace relnav {
namespace {

namespace fs = std::filesystem;
using testing_util::quiet_run_in;
using testing_util::untimed_rows;

DistConfig worker(int rank, int world, int port) {
  DistConfig d = DistConfig::on_this_host(rank, world, port);
  d.timeout_s = 60;
  return d;
}

// train() on `world` workers at once, worker r with options(r); the first
// worker's exception, if any, is rethrown.
std::vector<TrainResult> train_workers(const TrainConfig& cfg, int world,
                                       const std::function<TrainOptions(int)>& options) {
  const int port = free_local_port();
  std::vector<TrainResult> results(static_cast<size_t>(world));
  std::vector<std::exception_ptr> errors(static_cast<size_t>(world));
  std::vector<std::thread> threads;
  for (int r = 0; r < world; ++r)
    threads.emplace_back([&, r] {
      try {
        TrainOptions o = options(r);
        o.dist = worker(r, world, port);
        results[static_cast<size_t>(r)] = train(cfg, o);
      } catch (...) {
        errors[static_cast<size_t>(r)] = std::current_exception();
      }
    });
  for (auto& t : threads) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return results;
}

TrainConfig small_2d(std::initializer_list<const char*> more) {
  TrainConfig cfg;
  for (const char* kv : {"model=sg_td", "distractors=0:5", "num_envs=4", "num_steps=2", "threads=1",
                         "checkpoint_every=0"})
    apply_override(&cfg, kv);
  for (const char* kv : more) apply_override(&cfg, kv);
  return cfg;
}

// One CSV line's cells.
std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> cells;
  for (size_t at = 0; at <= line.size();) {
    const size_t end = std::min(line.find(',', at), line.size());
    cells.push_back(line.substr(at, end - at));
    at = end + 1;
  }
  return cells;
}

// The column `name` of every data row.
std::vector<std::string> column(const fs::path& csv, const std::string& name) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> head = cells_of(line);
  const size_t c = static_cast<size_t>(std::find(head.begin(), head.end(), name) - head.begin());
  std::vector<std::string> out;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = cells_of(line);
    out.push_back(c < cells.size() ? cells[c] : "");
  }
  return out;
}

class DistributedTest : public TempDirTest {};

struct EnvVars {
  std::vector<std::string> names = {"RANK", "WORLD_SIZE", "LOCAL_RANK", "LOCAL_WORLD_SIZE", "MASTER_ADDR",
                                    "MASTER_PORT", "RELNAV_DIST_TIMEOUT"};
  EnvVars() { clear(); }
  ~EnvVars() { clear(); }
  void clear() {
    for (const auto& n : names) ::unsetenv(n.c_str());
  }
};

void expect_refused(const std::string& needle) {
  try {
    DistConfig::from_env();
    ADD_FAILURE() << "accepted; expected an error naming " << needle;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(DistConfig, ReadsTorchrunVariablesAndRefusesBadOnesByName) {
  EnvVars env;
  DistConfig alone = DistConfig::from_env();
  EXPECT_FALSE(alone.enabled());
  EXPECT_EQ(alone.rank, 0);

  ::setenv("RANK", "3", 1);
  ::setenv("WORLD_SIZE", "4", 1);
  ::setenv("LOCAL_WORLD_SIZE", "2", 1);
  ::setenv("MASTER_ADDR", "node7", 1);
  ::setenv("MASTER_PORT", "23456", 1);
  ::setenv("RELNAV_DIST_TIMEOUT", "30", 1);
  const DistConfig d = DistConfig::from_env();
  EXPECT_TRUE(d.enabled());
  EXPECT_EQ(d.rank, 3);
  EXPECT_EQ(d.world_size, 4);
  EXPECT_EQ(d.local_world_size, 2);
  EXPECT_EQ(d.local_rank, 1);  // RANK % LOCAL_WORLD_SIZE without LOCAL_RANK
  EXPECT_EQ(d.master_addr, "node7");
  EXPECT_EQ(d.master_port, 23456);
  EXPECT_EQ(d.timeout_s, 30);

  ::setenv("RANK", "4", 1);
  expect_refused("RANK");
  ::setenv("RANK", "-1", 1);
  expect_refused("RANK");
  ::setenv("RANK", "1x", 1);
  expect_refused("RANK");
  ::setenv("RANK", "1", 1);
  ::setenv("MASTER_PORT", "70000", 1);
  expect_refused("MASTER_PORT");
  ::setenv("MASTER_PORT", "29500", 1);
  ::setenv("WORLD_SIZE", "", 1);
  expect_refused("WORLD_SIZE");
  ::setenv("WORLD_SIZE", "4", 1);
  ::setenv("RELNAV_DIST_TIMEOUT", "0", 1);
  expect_refused("RELNAV_DIST_TIMEOUT");
  env.clear();
  ::setenv("WORLD_SIZE", "2", 1);
  expect_refused("RANK is not");

  DistConfig bad;
  bad.world_size = 2;
  bad.rank = 2;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(ProcessGroup, AllReduceBroadcastAndGatherAgreeOnEveryRank) {
  const int port = free_local_port(), world = 3;
  std::vector<std::vector<float>> sums(world), casts(world);
  std::vector<std::vector<std::string>> gathered(world);
  std::vector<std::string> errors(world);
  std::vector<std::thread> threads;
  for (int r = 0; r < world; ++r)
    threads.emplace_back([&, r] {
      try {
        ProcessGroup pg(worker(r, world, port));
        torch::Tensor t = torch::full({5}, static_cast<float>(r + 1));
        pg.allreduce_sum(t, "a test tensor");
        sums[r].assign(t.data_ptr<float>(), t.data_ptr<float>() + 5);
        torch::Tensor b = torch::full({2}, static_cast<float>(10 * r));
        pg.broadcast(b, 1, "a test tensor");
        casts[r].assign(b.data_ptr<float>(), b.data_ptr<float>() + 2);
        gathered[r] = pg.gather("from " + std::to_string(r), "g");
        torch::Tensor done = torch::zeros({1});
        pg.allreduce_sum(done, "the end");
      } catch (const std::exception& e) {
        errors[r] = e.what();
      }
    });
  for (auto& t : threads) t.join();
  for (int r = 0; r < world; ++r) {
    ASSERT_EQ(errors[r], "");
    EXPECT_EQ(sums[r], std::vector<float>(5, 6.f));
    EXPECT_EQ(casts[r], std::vector<float>(2, 10.f));
  }
  EXPECT_EQ(gathered[0], (std::vector<std::string>{"from 0", "from 1", "from 2"}));
  EXPECT_TRUE(gathered[1].empty());
}

TEST(ProcessGroup, AMissingWorkerIsAnErrorWithinTheTimeout) {
  DistConfig d = worker(0, 2, free_local_port());
  d.timeout_s = 2;
  try {
    ProcessGroup pg(d);
    FAIL() << "joined without worker 1";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("worker 0 of 2: joining the process group"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST_F(DistributedTest, TwoWorkersEndWithBitwiseIdenticalWeightsAndRankZeroWritesTheRun) {
  const TrainConfig cfg = small_2d({"steps=80"});  // 5 updates of 2 workers x 4 envs x 2 steps
  const auto r = train_workers(cfg, 2, [&](int) { return quiet_run_in(dir_ / "run"); });
  EXPECT_EQ(r[0].workers, 2);
  EXPECT_EQ(r[0].weights_digest, r[1].weights_digest);
  EXPECT_EQ(r[0].counters.env_steps, 80);
  EXPECT_EQ(r[1].counters.env_steps, 80);
  EXPECT_EQ(r[0].counters.updates, 5);
  EXPECT_EQ(r[0].counters.episodes, 80);  // one-step episodes, pooled over both workers
  EXPECT_EQ(r[0].window_success_rate, r[1].window_success_rate);
  LoadedCheckpoint ck = load_checkpoint(dir_ / "run" / "checkpoint.pt");
  EXPECT_EQ(weights_digest(ck.model), r[0].weights_digest);
  EXPECT_EQ(ck.meta.extra.at("world_size"), 2);
  ASSERT_EQ(ck.meta.extra.at("workers").size(), 2u);
  // Each worker played its own episodes.
  EXPECT_NE(ck.meta.extra.at("workers")[0].at("envs").at("episode_seed"),
            ck.meta.extra.at("workers")[1].at("envs").at("episode_seed"));
  EXPECT_EQ(column(dir_ / "run" / "metrics.csv", "env_steps"),
            (std::vector<std::string>{"16", "32", "48", "64", "80"}));
  for (const std::string& c : column(dir_ / "run" / "metrics.csv", "comm_s")) EXPECT_GT(std::stod(c), 0.0);
  // Only the files a single run writes.
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_ / "run")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"checkpoint.pt", "config.json", "metrics.csv"}));
}

// Same total batch (1 x 8 envs against 2 x 4), one epoch over one minibatch
// and no per-minibatch advantage normalisation: the averaged gradient is the
// single worker's, so the first update matches up to summation order
// (measured: 3e-8 for sg_td, 2.5e-6 for rgb_sg_td, of a step of 1e-3).
TEST_F(DistributedTest, TwoWorkersFirstUpdateMatchesOneWorkerWithTheSameTotalBatch) {
  for (const char* model : {"sg_td", "rgb_sg_td"}) {
    SCOPED_TRACE(model);
    const std::initializer_list<const char*> common = {"steps=16", "update_epochs=1", "num_minibatches=1",
                                                       "norm_adv=false", "anneal_lr=false"};
    TrainConfig one = small_2d(common), two = small_2d(common);
    apply_override(&one, ("model=" + std::string(model)).c_str());
    apply_override(&two, ("model=" + std::string(model)).c_str());
    apply_override(&one, "num_envs=8");
    const fs::path d1 = dir_ / (std::string(model) + "_one"), d2 = dir_ / (std::string(model) + "_two");
    train(one, quiet_run_in(d1));
    train_workers(two, 2, [&](int) { return quiet_run_in(d2); });

    torch::manual_seed(one.seed);
    PolicyModel init = build_model(one);
    LoadedCheckpoint a = load_checkpoint(d1 / "checkpoint.pt"), b = load_checkpoint(d2 / "checkpoint.pt");
    double moved = 0, apart = 0;
    const auto pa = a.model->named_parameters(), pb = b.model->named_parameters(), p0 = init->named_parameters();
    for (const auto& p : pa) {
      moved = std::max(moved, (p.value() - p0[p.key()]).abs().max().item<double>());
      apart = std::max(apart, (p.value() - pb[p.key()]).abs().max().item<double>());
    }
    std::printf("[%s] first update: largest weight change %.3g, largest difference 1 x 8 vs 2 x 4 envs %.3g\n",
                model, moved, apart);
    // Adam's first step moves weights by about lr; summation order changes
    // the gradients in their last bits, which Adam's eps (1e-5) amplifies
    // only for gradients near zero.
    EXPECT_GT(moved, 1e-4);
    EXPECT_LT(apart, 0.01 * moved);
    EXPECT_EQ(column(d1 / "metrics.csv", "success_rate"), column(d2 / "metrics.csv", "success_rate"));
    EXPECT_EQ(column(d1 / "metrics.csv", "episodes"), column(d2 / "metrics.csv", "episodes"));
  }
}

TEST_F(DistributedTest, StopOnOneWorkerStopsAllAndTheResumedRunEndsLikeAnUninterruptedOne) {
  const TrainConfig cfg = small_2d({"steps=160"});  // 10 updates
  const auto whole = train_workers(cfg, 2, [&](int) { return quiet_run_in(dir_ / "whole"); });

  auto polls = std::make_shared<int>(0);
  const auto first = train_workers(cfg, 2, [&](int r) {
    TrainOptions o = quiet_run_in(dir_ / "split");
    if (r == 1) o.should_stop = [polls] { return ++*polls == 4; };  // as SIGTERM to worker 1 alone
    return o;
  });
  EXPECT_TRUE(first[0].stopped);
  EXPECT_TRUE(first[1].stopped);
  EXPECT_EQ(first[0].counters.updates, 4);
  EXPECT_EQ(first[1].counters.updates, 4);

  try {  // the checkpoint holds two workers' state
    TrainOptions o = quiet_run_in(dir_ / "split");
    o.resume = true;
    train(cfg, o);
    FAIL() << "resumed a 2-worker run alone";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("written by 2 worker(s), this run has 1"), std::string::npos) << e.what();
  }

  const auto second = train_workers(cfg, 2, [&](int) {
    TrainOptions o = quiet_run_in(dir_ / "split");
    o.resume = true;
    return o;
  });
  EXPECT_FALSE(second[0].stopped);
  EXPECT_EQ(second[0].weights_digest, whole[0].weights_digest);
  EXPECT_EQ(second[0].counters.episodes, whole[0].counters.episodes);
  EXPECT_EQ(second[0].window_success_rate, whole[0].window_success_rate);
  const auto rows = untimed_rows(dir_ / "whole" / "metrics.csv");
  EXPECT_EQ(rows.size(), 11u);
  EXPECT_EQ(untimed_rows(dir_ / "split" / "metrics.csv"), rows);
  LoadedCheckpoint a = load_checkpoint(dir_ / "whole" / "checkpoint.pt"),
                   b = load_checkpoint(dir_ / "split" / "checkpoint.pt");
  EXPECT_TRUE(torch::equal(a.generator_state, b.generator_state));
  EXPECT_EQ(a.meta.extra.at("workers"), b.meta.extra.at("workers"));
}

// A recurrent 3D run: each worker's hidden state and episodes in flight
// survive the checkpoint.
TEST_F(DistributedTest, RecurrentThreeDRunOnTwoWorkersResumesMidEpisode) {
  TrainConfig cfg;
  for (const char* kv : {"task=3d", "model=sg_td", "memory=gru", "memory_dim=16", "distractors=1", "width=32",
                         "height=32", "max_episode_steps=7", "threads=1", "checkpoint_every=0", "num_envs=2",
                         "num_steps=5", "steps=60"})
    apply_override(&cfg, kv);
  const auto whole = train_workers(cfg, 2, [&](int) { return quiet_run_in(dir_ / "whole"); });
  EXPECT_EQ(whole[0].weights_digest, whole[1].weights_digest);
  auto polls = std::make_shared<int>(0);
  train_workers(cfg, 2, [&](int r) {
    TrainOptions o = quiet_run_in(dir_ / "split");
    if (r == 0) o.should_stop = [polls] { return ++*polls == 2; };
    return o;
  });
  const auto second = train_workers(cfg, 2, [&](int) {
    TrainOptions o = quiet_run_in(dir_ / "split");
    o.resume = true;
    return o;
  });
  EXPECT_EQ(second[0].weights_digest, whole[0].weights_digest);
  EXPECT_EQ(untimed_rows(dir_ / "split" / "metrics.csv"), untimed_rows(dir_ / "whole" / "metrics.csv"));
}

}  // namespace
}  // namespace relnav
