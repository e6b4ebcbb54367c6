#include "policy/trainer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <cmath>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>

#include "sim/env/batched_env.h"
#include "sim/task2d/env_2d.h"
#include "sim/base/file_io.h"
#include "tests/policy/trainer_test_util.h"
#include "tests/temp_dir_test.h"

namespace relnav {
namespace {

namespace fs = std::filesystem;
using testing_util::quiet_run_in;
using testing_util::untimed_rows;

class TrainerTest : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    torch::manual_seed(0);
  }
};

TEST(TrainConfig, KeysParseAndRoundTripThroughJson) {
  TrainConfig c;
  apply_override(&c, "model=sg_ln");
  apply_override(&c, "distractors=3:9");
  apply_override(&c, "lr=0.005");
  apply_override(&c, "anneal_lr=false");
  apply_override(&c, "cnn_widths=8,16");
  EXPECT_EQ(c.task.env_2d().min_distractors, 3);
  EXPECT_EQ(c.task.env_2d().max_distractors, 9);
  EXPECT_DOUBLE_EQ(c.lr, 0.005);
  EXPECT_FALSE(c.anneal_lr);
  EXPECT_EQ(c.net.resnet.widths, (std::vector<int>{8, 16}));
  TrainConfig d;
  apply_json(&d, nlohmann::json::parse(config_to_json(c).dump()));
  EXPECT_EQ(config_to_json(d), config_to_json(c));
}

TEST(TrainConfig, BadKeysAndValuesAreRefusedByName) {
  TrainConfig c;
  try {
    apply_override(&c, "learning_rate=1");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown config key 'learning_rate'"), std::string::npos);
  }
  EXPECT_THROW(apply_override(&c, "lr=fast"), std::invalid_argument);
  EXPECT_THROW(apply_override(&c, "steps=1.5"), std::invalid_argument);
  EXPECT_THROW(apply_override(&c, "anneal_lr=maybe"), std::invalid_argument);
  EXPECT_THROW(apply_override(&c, "distractors=9:1"), std::invalid_argument);
  EXPECT_THROW(apply_override(&c, "noequals"), std::invalid_argument);
  c.model = "cnn";
  EXPECT_THROW(c.validate(), std::invalid_argument);
  TrainConfig big_minibatches;
  big_minibatches.num_minibatches = 1000;
  EXPECT_THROW(big_minibatches.validate(), std::invalid_argument);
  TrainConfig no_task;
  EXPECT_THROW(apply_override(&no_task, "task=4d"), std::invalid_argument);
  TrainConfig depth_in_2d;
  depth_in_2d.model = "rgbd_sg";
  EXPECT_THROW(depth_in_2d.validate(), std::invalid_argument);
  TrainConfig range_in_3d;
  apply_override(&range_in_3d, "task=3d");
  apply_override(&range_in_3d, "distractors=2:6");
  try {
    range_in_3d.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("one count"), std::string::npos) << e.what();
  }
  TrainConfig bad_furniture;
  apply_override(&bad_furniture, "task=3d");
  apply_override(&bad_furniture, "furniture=sofa");
  EXPECT_THROW(bad_furniture.validate(), std::invalid_argument);
  // Finite but out of its documented range.
  for (const char* kv : {"vf_coef=-1", "ent_coef=-0.5", "lr=2", "lr=0", "vf_coef=11", "threads=257"}) {
    TrainConfig r;
    apply_override(&r, kv);
    const std::string key = std::string(kv).substr(0, std::string(kv).find('='));
    try {
      r.validate();
      ADD_FAILURE() << kv << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'" + key + "' must be"), std::string::npos) << e.what();
    }
  }
}

TEST_F(TrainerTest, ADivergedUpdateIsRefusedNamingTheLastGoodCheckpoint) {
  TrainConfig cfg;
  cfg.model = "sg";
  PolicyModel m = build_model(cfg);
  const fs::path ck = dir_ / "checkpoint.pt";
  EXPECT_NO_THROW(check_update_finite(torch::tensor(0.5), m, 3, ck));
  auto message = [&](const torch::Tensor& loss) {
    try {
      check_update_finite(loss, m, 3, ck);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(torch::tensor(NAN)).find("diverged at update 3"), std::string::npos);
  EXPECT_NE(message(torch::tensor(INFINITY)).find("no checkpoint was written yet"), std::string::npos);
  write_file_atomic(ck, std::string("x"));
  { torch::NoGradGuard no_grad; m->parameters().back().index_put_({0}, NAN); }
  const std::string e = message(torch::tensor(0.5));
  EXPECT_NE(e.find(ck.string() + " holds the last good state"), std::string::npos) << e;
}

// doorway_nodes: the env's graph and vocabulary have doorways, and the
// model's task-driven attention keeps them; a 3d task refuses the key.
TEST(TrainConfig, DoorwayNodesReachTheEnvAndTheModel) {
  TrainConfig c;
  for (const char* kv : {"task=explore", "model=rgbd_sg_td", "doorway_nodes=true"}) apply_override(&c, kv);
  c.validate();
  EXPECT_TRUE(c.task.env_3d().doorway_nodes);
  const int doorway = c.task.spec().vocabulary.id("doorway");
  ASSERT_GE(doorway, 0);
  EXPECT_EQ(c.filled_net().doorway_category, doorway);
  TrainConfig d;
  apply_json(&d, nlohmann::json::parse(config_to_json(c).dump()));
  EXPECT_TRUE(d.task.env_3d().doorway_nodes);
  TrainConfig plain;
  apply_override(&plain, "task=explore");
  EXPECT_EQ(plain.filled_net().doorway_category, -1);
  TrainConfig directed;
  for (const char* kv : {"task=3d", "doorway_nodes=true"}) apply_override(&directed, kv);
  EXPECT_THROW(directed.validate(), std::invalid_argument);
}

TEST(TrainConfig, ThreeDKeysReachTheEnvAndRoundTrip) {
  TrainConfig c;
  for (const char* kv : {"task=3d", "model=rgbd_sg_ln", "distractors=3", "furniture=table", "width=64", "height=48",
                         "hfov=90", "max_episode_steps=40", "success_reward=5", "time_penalty=0.02",
                         "timeout_penalty=3", "curriculum_start_prob=0.25", "curriculum_start_distance=0.75",
                         "curriculum_far_prob=0.25", "curriculum_far_distance=12", "room_reward=0.5"})
    apply_override(&c, kv);
  c.validate();
  EXPECT_EQ(c.task.env_3d().scene.num_distractors, 3);
  EXPECT_EQ(c.task.env_3d().scene.furniture, "table");
  EXPECT_EQ(c.task.env_3d().scene.width, 64);
  EXPECT_EQ(c.task.env_3d().scene.height, 48);
  EXPECT_FLOAT_EQ(c.task.env_3d().scene.hfov_deg, 90.f);
  EXPECT_EQ(c.task.env_3d().max_episode_steps, 40);
  EXPECT_FLOAT_EQ(c.task.env_3d().success_reward, 5.f);
  EXPECT_FLOAT_EQ(c.task.env_3d().timeout_penalty, 3.f);
  EXPECT_FLOAT_EQ(c.task.env_3d().curriculum_start_prob, 0.25f);
  EXPECT_FLOAT_EQ(c.task.env_3d().curriculum_start_distance, 0.75f);
  EXPECT_FLOAT_EQ(c.task.env_3d().room_reward, 0.5f);
  EXPECT_FLOAT_EQ(c.task.env_3d().curriculum_far_prob, 0.25f);
  EXPECT_FLOAT_EQ(c.task.env_3d().curriculum_far_distance, 12.f);
  EXPECT_EQ(c.task.for_evaluation().env_3d().curriculum_far_prob, 0.f);
  const EnvSpec spec = c.task.spec();
  EXPECT_EQ(spec.task, "3d");
  EXPECT_TRUE(spec.has_depth);
  EXPECT_EQ(spec.max_episode_steps, 40);
  TrainConfig d;
  apply_json(&d, nlohmann::json::parse(config_to_json(c).dump()));
  EXPECT_EQ(config_to_json(d), config_to_json(c));
  EXPECT_EQ(d.task.env_3d().scene.num_distractors, 3);
  const TrainConfig defaults;
  EXPECT_EQ(defaults.task.spec().task, "2d");
}

TEST_F(TrainerTest, CheckpointRoundTripIsBitwise) {
  TrainConfig cfg;
  cfg.model = "rgb_sg_ln";
  cfg.net.resnet.widths = {8, 16};
  cfg.net.resnet.blocks_per_stage = 1;
  PolicyModel m = build_model(cfg);
  torch::optim::Adam opt(m->parameters(), torch::optim::AdamOptions(1e-3));
  // One step so that the optimiser has state worth saving.
  Env2D env(cfg.task.env_2d());
  const Observation obs = env.reset(3);
  const PolicyInput in = m->make_input({&obs});
  m->forward(in).logits.sum().backward();
  opt.step();
  CheckpointMeta meta;
  meta.config = cfg;
  meta.counters.env_steps = 1234;
  save_checkpoint(dir_ / "ck.pt", m, &opt, torch::ones({3}), meta);

  LoadedCheckpoint ck = load_checkpoint(dir_ / "ck.pt");
  EXPECT_EQ(ck.meta.counters.env_steps, 1234);
  EXPECT_EQ(config_to_json(ck.meta.config), config_to_json(cfg));
  const auto a = m->named_parameters(), b = ck.model->named_parameters();
  ASSERT_EQ(a.size(), b.size());
  for (const auto& p : a) EXPECT_TRUE(torch::equal(p.value(), b[p.key()])) << p.key();
  m->eval();
  ck.model->eval();
  EXPECT_TRUE(torch::equal(m->forward(in).logits, ck.model->forward(in).logits));
  torch::optim::Adam opt2(ck.model->parameters(), torch::optim::AdamOptions(1e-3));
  load_optimizer_state(dir_ / "ck.pt", &opt2);
  EXPECT_TRUE(torch::equal(ck.generator_state, torch::ones({3})));
  // No temporaries left beside the checkpoint.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(TrainerTest, MissingCorruptAndMismatchedCheckpointsAreClearErrors) {
  auto message = [&](const fs::path& p) {
    try {
      load_checkpoint(p);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(dir_ / "none.pt").find("no such file"), std::string::npos);
  write_file_atomic(dir_ / "junk.pt", std::string("this is not a checkpoint"));
  EXPECT_NE(message(dir_ / "junk.pt").find("corrupt"), std::string::npos);

  TrainConfig cfg;
  cfg.model = "sg";
  PolicyModel m = build_model(cfg);
  CheckpointMeta meta;
  meta.config = cfg;
  meta.config.model = "sg_ln";  // claims a model whose weights it does not hold
  save_checkpoint(dir_ / "mismatch.pt", m, nullptr, torch::Tensor(), meta);
  const std::string mm = message(dir_ / "mismatch.pt");
  EXPECT_NE(mm.find("do not match model 'sg_ln'"), std::string::npos) << mm;
  EXPECT_EQ(mm.find('\n'), std::string::npos) << "one line: " << mm;

  // Truncated file.
  save_checkpoint(dir_ / "good.pt", m, nullptr, torch::Tensor(), CheckpointMeta{cfg, {}, {}});
  const std::string bytes = read_file(dir_ / "good.pt");
  write_file_atomic(dir_ / "cut.pt", bytes.substr(0, bytes.size() / 2));
  EXPECT_NE(message(dir_ / "cut.pt").find("cut.pt"), std::string::npos);
}

// Bit flips, truncations, zeroed and random ranges over a whole checkpoint:
// each mutant is refused with one line naming the file, or (a change the
// archive's layout ignores) loads exactly the saved weights and state.
TEST_F(TrainerTest, MutatedCheckpointsAreRefusedOrLoadExactlyWhatWasSaved) {
  TrainConfig cfg;
  cfg.model = "sg_td";
  PolicyModel m = build_model(cfg);
  torch::optim::Adam opt(m->parameters(), torch::optim::AdamOptions(1e-3));
  Env2D env(cfg.task.env_2d());
  const Observation obs = env.reset(3);
  m->forward(m->make_input({&obs})).logits.sum().backward();
  opt.step();
  const fs::path good = dir_ / "good.pt";
  save_checkpoint(good, m, &opt, torch::arange(5), CheckpointMeta{cfg, {}, {}});
  const std::string bytes = read_file(good);
  const size_t n = bytes.size();
  std::vector<std::pair<std::string, std::string>> mutants;
  for (size_t i = 0; i < 97; ++i) {
    std::string b = bytes;
    const size_t at = (i * 7919 + 13) % n;
    b[at] = static_cast<char>(b[at] ^ (1 << (i % 8)));
    mutants.emplace_back("flip@" + std::to_string(at), b);
  }
  for (size_t k = 1; k <= 9; ++k) mutants.emplace_back("cut@" + std::to_string(n * k / 10), bytes.substr(0, n * k / 10));
  std::mt19937 rng(5);
  for (size_t k = 0; k < 12; ++k) {
    std::string z = bytes, r = bytes;
    const size_t at = (k * n) / 12;
    for (size_t q = at; q < std::min(n, at + 64); ++q) {
      z[q] = 0;
      r[q] = static_cast<char>(rng());
    }
    mutants.emplace_back("zero@" + std::to_string(at), z);
    mutants.emplace_back("random@" + std::to_string(at), r);
  }
  int refused = 0, same = 0;
  for (const auto& [what, b] : mutants) {
    const fs::path p = dir_ / "mutant.pt";
    write_file_atomic(p, b);
    try {
      LoadedCheckpoint ck = load_checkpoint(p);
      torch::optim::Adam opt2(ck.model->parameters(), torch::optim::AdamOptions(1e-3));
      load_optimizer_state(p, &opt2);
      for (const auto& q : m->named_parameters())
        ASSERT_TRUE(torch::equal(q.value(), ck.model->named_parameters()[q.key()])) << what << " changed " << q.key();
      ASSERT_TRUE(torch::equal(ck.generator_state, torch::arange(5))) << what;
      ++same;
    } catch (const std::runtime_error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("mutant.pt"), std::string::npos) << what << ": " << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << what << ": " << msg;
      ++refused;
    }
  }
  std::printf("%zu mutants: %d refused, %d loaded exactly the saved state\n", mutants.size(), refused, same);
  EXPECT_GT(refused, static_cast<int>(mutants.size()) * 3 / 4) << same << " loaded unchanged";

  // Weights of NaN are refused, though the file itself is intact.
  { torch::NoGradGuard no_grad; m->parameters()[0].fill_(NAN); }
  save_checkpoint(dir_ / "nan.pt", m, nullptr, torch::Tensor(), CheckpointMeta{cfg, {}, {}});
  try {
    load_checkpoint(dir_ / "nan.pt");
    ADD_FAILURE() << "NaN weights loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("holds NaN or infinity"), std::string::npos) << e.what();
  }
}

// The CI training run: the default model and config must lift SR well above
// chance on the no-distractor task within about a minute (here: 4k steps in
// 51 s, eval SR 1.000). The graph-only sg_td needs more gradient steps per
// sample than the defaults give, so it is not the one tested.
TEST_F(TrainerTest, TinyTrainingRunLearnsTheTask) {
  TrainConfig cfg;
#if RELNAV_SANITIZED
  // Under ASan the 4k steps take 15 minutes; the sanitizer pass is here for
  // memory errors, which a few updates already exercise.
  cfg.steps = 256;
#else
  cfg.steps = 4000;
#endif
  cfg.seed = 3;
  cfg.threads = 1;  // ctest runs tests side by side; OpenMP spinning would crawl
  TrainOptions opts;
  opts.out_dir = dir_;
  opts.progress = false;
  [[maybe_unused]] const TrainResult r = train(cfg, opts);
  LoadedCheckpoint ck = load_checkpoint(dir_ / "checkpoint.pt");
  const EvalResult e = evaluate(ck.model, ck.meta.config, 1000, 0);
#if !RELNAV_SANITIZED
  EXPECT_EQ(r.counters.env_steps, 4032);  // whole updates of 64
  EXPECT_GT(e.success_rate, 0.9) << "training-window SR " << r.window_success_rate;
#endif
  EXPECT_EQ(e.episodes, 1000);
  EXPECT_DOUBLE_EQ(e.episode_length, 1.0);  // one choice per episode
  // A choice of the target or of its twin, nothing else.
  EXPECT_EQ(e.outcomes[static_cast<size_t>(Outcome::kTarget)], std::llround(e.success_rate * 1000));
  EXPECT_EQ(e.outcomes[static_cast<size_t>(Outcome::kTarget)] + e.outcomes[static_cast<size_t>(Outcome::kTwin)], 1000);
  std::ifstream metrics(dir_ / "metrics.csv");
  std::string header;
  std::getline(metrics, header);
  EXPECT_EQ(header.rfind("update,env_steps,episodes,success_rate", 0), 0u);
  EXPECT_TRUE(fs::exists(dir_ / "config.json"));
}

}  // namespace
}  // namespace relnav

namespace relnav {
namespace {

// `o`, stopped (as by SIGINT) after its `updates`-th update.
TrainOptions stopping_after(TrainOptions o, int updates) {
  auto polls = std::make_shared<int>(0);
  o.should_stop = [polls, updates] { return ++*polls == updates; };
  return o;
}

// The same trainer drives the multi-step 3D task: episodes span updates, the
// depth model reads RGB-D, evaluation plays every episode to its end.
TEST_F(TrainerTest, ThreeDTaskTrainsChecksAndEvaluates) {
  TrainConfig cfg;
  for (const char* kv : {"task=3d", "model=rgbd_sg_td", "distractors=1", "width=32", "height=32",
                         "max_episode_steps=6", "num_envs=2", "num_steps=4", "num_minibatches=2", "steps=24",
                         "threads=1"})
    apply_override(&cfg, kv);
  TrainOptions opts;
  opts.out_dir = dir_;
  opts.progress = false;
  const TrainResult r = train(cfg, opts);
  EXPECT_EQ(r.counters.env_steps, 24);
  EXPECT_EQ(r.counters.updates, 3);
  // 2 envs x 12 steps with episodes of at most 6 steps: each env ended at least two.
  EXPECT_GE(r.counters.episodes, 4);
  LoadedCheckpoint ck = load_checkpoint(dir_ / "checkpoint.pt");
  EXPECT_EQ(task_name(ck.meta.config.task.kind), std::string("3d"));
  EXPECT_TRUE(ck.model->spec().depth);
  const EvalResult e = evaluate(ck.model, ck.meta.config, 3, 0);
  EXPECT_EQ(e.episodes, 3);
  EXPECT_GE(e.episode_length, 1.0);
  EXPECT_LE(e.episode_length, 6.0);
  EXPECT_GE(e.spl, 0.0);
  EXPECT_LE(e.spl, e.success_rate);  // SPL <= 1 per success, 0 per failure
  // Every episode ended one way; the successes are the target's choices.
  int64_t ended = 0;
  for (int64_t n : e.outcomes) ended += n;
  EXPECT_EQ(ended, 3);
  EXPECT_EQ(static_cast<double>(e.outcomes[static_cast<size_t>(Outcome::kTarget)]), e.success_rate * 3);
  // Same seeds, same episodes.
  const EvalResult again = evaluate(ck.model, ck.meta.config, 3, 0);
  EXPECT_EQ(again.episode_length, e.episode_length);
  EXPECT_EQ(again.success_rate, e.success_rate);
  // Sampled actions are seeded: the same seed plays the same episodes again.
  const EvalResult sampled = evaluate(ck.model, ck.meta.config, 8, 0, /*sample=*/true);
  const EvalResult sampled_again = evaluate(ck.model, ck.meta.config, 8, 0, /*sample=*/true);
  EXPECT_EQ(sampled.episode_length, sampled_again.episode_length);
  EXPECT_EQ(sampled.outcomes, sampled_again.outcomes);
  EXPECT_EQ(sampled.spl, sampled_again.spl);
  // The curriculum start is for training only: evaluation starts at the origin.
  TrainConfig with_curriculum = ck.meta.config;
  with_curriculum.task.nav3d.curriculum_start_prob = 1;
  const EvalResult standard = evaluate(ck.model, with_curriculum, 3, 0);
  EXPECT_EQ(standard.episode_length, e.episode_length);
  EXPECT_EQ(standard.success_rate, e.success_rate);
  EXPECT_EQ(standard.spl, e.spl);
}

void expect_same_weights_and_generator(const fs::path& a, const fs::path& b) {
  LoadedCheckpoint ca = load_checkpoint(a), cb = load_checkpoint(b);
  const auto pa = ca.model->named_parameters(), pb = cb.model->named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (const auto& p : pa) EXPECT_TRUE(torch::equal(p.value(), pb[p.key()])) << p.key();
  EXPECT_TRUE(torch::equal(ca.generator_state, cb.generator_state));
}

TEST_F(TrainerTest, StoppedAndResumedRunEndsLikeAnUninterruptedOne) {
  TrainConfig cfg;
  cfg.model = "sg_td";
  set_config_value(&cfg, "distractors", "0:5");
  cfg.steps = 640;  // 40 updates of 8 envs x 2 steps
  cfg.num_envs = 8;
  cfg.threads = 1;
  cfg.checkpoint_every = 0;
  const TrainOptions whole = quiet_run_in(dir_ / "whole");
  const TrainResult a = train(cfg, whole);

  TrainOptions split = stopping_after(quiet_run_in(dir_ / "split"), 13);
  const TrainResult first = train(cfg, split);
  ASSERT_TRUE(first.stopped);
  EXPECT_EQ(first.counters.updates, 13);
  {  // as if killed after logging one more row than the checkpoint holds
    std::ofstream(split.out_dir / "metrics.csv", std::ios::app) << "14,224,224,0.5,0.5,0,0,0,0,0,0.001,1,1,1,0,1,1\n";
  }
  split.should_stop = nullptr;
  split.resume = true;
  const TrainResult second = train(cfg, split);
  EXPECT_FALSE(second.stopped);
  EXPECT_EQ(second.counters.env_steps, a.counters.env_steps);
  EXPECT_EQ(second.counters.episodes, a.counters.episodes);
  EXPECT_DOUBLE_EQ(second.window_success_rate, a.window_success_rate);

  const auto rows_a = untimed_rows(whole.out_dir / "metrics.csv");
  EXPECT_EQ(rows_a.size(), 41u);
  EXPECT_EQ(untimed_rows(split.out_dir / "metrics.csv"), rows_a);
  expect_same_weights_and_generator(whole.out_dir / "checkpoint.pt", split.out_dir / "checkpoint.pt");

  TrainConfig other = cfg;
  other.lr = 5e-4;
  try {
    train(other, split);
    FAIL() << "resumed with another config";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("another config"), std::string::npos) << e.what();
  }
  TrainOptions nothing = split;
  nothing.out_dir = dir_ / "never";
  EXPECT_THROW(train(cfg, nothing), std::runtime_error);  // no checkpoint.pt to resume
}

TrainConfig recurrent_3d(std::initializer_list<const char*> more) {
  TrainConfig cfg;
  for (const char* kv : {"task=3d", "model=sg_td", "memory=gru", "memory_dim=32", "distractors=1", "width=32",
                         "height=32", "max_episode_steps=7", "threads=1", "checkpoint_every=0"})
    apply_override(&cfg, kv);
  for (const char* kv : more) apply_override(&cfg, kv);
  return cfg;
}

// With unchanged weights the unrolled minibatch (whole env sequences from the
// stored initial states, done masks inside) gives back the rollout's
// log-probabilities: one minibatch, one epoch, so the logged statistics are
// taken before the only step. Episodes of at most 7 steps end inside the
// 16-step rollouts, so most rollouts start mid-episode from a stored state.
// A high learning rate sharpens the policy within 10 updates (entropy falls
// from ln 4 to below 1), so that a state given to the wrong env moves the
// log-probabilities well past the bound; rounding alone stays near 1e-9.
// Also in 3 shards, one env each: each part unrolls its own envs from their
// own stored states.
TEST_F(TrainerTest, RecurrentUnrollRecomputesTheRolloutLogProbs) {
  for (const char* shards : {"shards=1", "shards=3"}) {
  SCOPED_TRACE(shards);
  const TrainConfig cfg = recurrent_3d({"num_envs=3", "num_steps=16", "num_minibatches=1", "update_epochs=1",
                                        "steps=480", "lr=0.01", "anneal_lr=false", shards});
  TrainOptions opts;
  opts.out_dir = dir_ / shards;
  opts.progress = false;
  const TrainResult r = train(cfg, opts);
  EXPECT_EQ(r.counters.updates, 10);
  EXPECT_GE(r.counters.episodes, 20);
  std::ifstream in(opts.out_dir / "metrics.csv");
  std::string line;
  std::getline(in, line);
  int rows = 0;
  double min_entropy = 10;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 17u);
    EXPECT_LT(std::fabs(v[8]), 1e-7) << "approx_kl, update " << v[0];
    EXPECT_EQ(v[9], 0.0) << "clipfrac, update " << v[0];
    min_entropy = std::min(min_entropy, v[7]);
    ++rows;
  }
  EXPECT_EQ(rows, 10);
  EXPECT_LT(min_entropy, 1.0) << "the policy never sharpened, so the bound tells nothing";
  LoadedCheckpoint ck = load_checkpoint(opts.out_dir / "checkpoint.pt");
  EXPECT_TRUE(ck.model->has_memory());
  const EvalResult e = evaluate(ck.model, ck.meta.config, 4, 0);
  EXPECT_EQ(e.episodes, 4);
  EXPECT_EQ(evaluate(ck.model, ck.meta.config, 4, 0).episode_length, e.episode_length);
  }
}

// Largest difference between two checkpoints' weights.
double max_weight_difference(const fs::path& a, const fs::path& b) {
  LoadedCheckpoint ca = load_checkpoint(a), cb = load_checkpoint(b);
  double worst = 0;
  for (const auto& p : ca.model->named_parameters())
    worst = std::max(worst, (p.value() - cb.model->named_parameters()[p.key()]).abs().max().item<double>());
  return worst;
}

// A sharded run is the same run whatever the thread count, and follows the
// unsharded one up to rounding: the parts' gradients sum to the minibatch's.
// 5 envs make uneven parts (2 and 3 envs in the rollout, 2 and 3 rows of a
// 5-row minibatch); with memory, parts of whole env sequences.
TEST_F(TrainerTest, ShardsChangeRoundingOnlyAndThreadsNothing) {
  TrainConfig flat;
  for (const char* kv : {"model=sg_td", "distractors=0:5", "num_envs=5", "num_steps=2", "steps=40", "checkpoint_every=0"})
    apply_override(&flat, kv);
  const TrainConfig recurrent = recurrent_3d({"num_envs=4", "num_steps=8", "num_minibatches=1", "steps=64"});
  for (const TrainConfig& base : {flat, recurrent}) {
    SCOPED_TRACE(base.net.memory);
    const fs::path root = dir_ / base.net.memory;
    const auto run = [&](const char* name, int shards, int threads) {
      TrainConfig cfg = base;
      cfg.shards = shards;
      cfg.threads = threads;
      train(cfg, quiet_run_in(root / name));
      return root / name;
    };
    const fs::path whole = run("whole", 1, 1), one = run("shards2_thread1", 2, 1), two = run("shards2_threads2", 2, 2);
    expect_same_weights_and_generator(one / "checkpoint.pt", two / "checkpoint.pt");
    EXPECT_EQ(untimed_rows(one / "metrics.csv"), untimed_rows(two / "metrics.csv"));
    // One Adam step moves a weight by about lr (1e-3): a part's gradient lost
    // or counted twice would show at that scale.
    EXPECT_LT(max_weight_difference(whole / "checkpoint.pt", one / "checkpoint.pt"), 1e-5);
  }
}

TEST(TrainConfig, ShardsMustFitTheBatches) {
  const auto message = [](std::initializer_list<const char*> kvs) {
    TrainConfig cfg;
    for (const char* kv : kvs) apply_override(&cfg, kv);
    try {
      cfg.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("valid");
  };
  EXPECT_EQ(message({"shards=2"}), "valid");
  EXPECT_NE(message({"shards=0"}).find("'shards' must be 1..32"), std::string::npos) << message({"shards=0"});
  EXPECT_NE(message({"num_envs=4", "shards=5"}).find("'shards' must be 1..4"), std::string::npos);
  // 8 envs in 2 minibatches of whole envs: 4 envs a minibatch.
  EXPECT_NE(message({"memory=gru", "num_envs=8", "shards=5"}).find("'shards' must be 1..4 (at most num_envs and the envs of a minibatch)"),
            std::string::npos)
      << message({"memory=gru", "num_envs=8", "shards=5"});
  EXPECT_EQ(message({"memory=gru", "num_envs=8", "shards=4"}), "valid");
}

// Checkpoints land inside episodes (5-step rollouts, episodes up to 7 steps):
// the envs replay their episodes' actions and the recurrent state is restored,
// so the resumed run is the uninterrupted one.
// Resumes the stopped run `split` to its end: the same episodes, metrics rows,
// weights and generator as the uninterrupted run `whole` (result `a`).
void resume_and_expect_the_whole_run(const TrainConfig& cfg, TrainOptions split, const TrainOptions& whole,
                                     const TrainResult& a) {
  split.should_stop = nullptr;
  split.resume = true;
  const TrainResult b = train(cfg, split);
  EXPECT_EQ(b.counters.episodes, a.counters.episodes);
  EXPECT_EQ(untimed_rows(split.out_dir / "metrics.csv"), untimed_rows(whole.out_dir / "metrics.csv"));
  expect_same_weights_and_generator(whole.out_dir / "checkpoint.pt", split.out_dir / "checkpoint.pt");
}

TEST_F(TrainerTest, RecurrentRunResumedMidEpisodeEndsLikeAnUninterruptedOne) {
  const TrainConfig cfg = recurrent_3d({"num_envs=2", "num_steps=5", "num_minibatches=2", "steps=80"});
  const TrainOptions whole = quiet_run_in(dir_ / "whole");
  const TrainResult a = train(cfg, whole);
  TrainOptions split = stopping_after(quiet_run_in(dir_ / "split"), 3);
  ASSERT_TRUE(train(cfg, split).stopped);
  const BatchedEnvState st = [&] {
    const auto j = read_checkpoint_meta(split.out_dir / "checkpoint.pt").extra.at("envs");
    BatchedEnvState s;
    s.episode_actions = j.at("episode_actions").get<std::vector<std::vector<int>>>();
    return s;
  }();
  int mid = 0;
  for (const auto& acts : st.episode_actions) mid += !acts.empty();
  EXPECT_GT(mid, 0) << "no episode was in flight at the checkpoint";
  resume_and_expect_the_whole_run(cfg, split, whole, a);
  EXPECT_EQ(read_checkpoint_meta(whole.out_dir / "checkpoint.pt").extra.at("memory"),
            read_checkpoint_meta(split.out_dir / "checkpoint.pt").extra.at("memory"));
}

// Scenes shared by episodes (episodes_per_scene 3): the checkpoint keeps each
// env's seed runs, and the resumed run plays the same episodes.
TEST_F(TrainerTest, SharedScenesRunResumedEndsLikeAnUninterruptedOne) {
  const TrainConfig cfg = recurrent_3d({"memory=none", "episodes_per_scene=3", "num_envs=2", "num_steps=5",
                                        "num_minibatches=2", "steps=80"});
  const TrainOptions whole = quiet_run_in(dir_ / "whole");
  const TrainResult a = train(cfg, whole);
  TrainOptions split = stopping_after(quiet_run_in(dir_ / "split"), 3);
  ASSERT_TRUE(train(cfg, split).stopped);
  const auto envs = read_checkpoint_meta(split.out_dir / "checkpoint.pt").extra.at("envs");
  ASSERT_TRUE(envs.contains("scene_runs"));
  EXPECT_EQ(envs.at("scene_runs").size(), 2u);
  EXPECT_EQ(envs.at("scene_runs").at(0).size(), 3u);
  resume_and_expect_the_whole_run(cfg, split, whole, a);
}

TEST_F(TrainerTest, MemoryKeysAreChecked) {
  const auto message = [](TrainConfig cfg) {
    try {
      cfg.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("valid");
  };
  TrainConfig cfg;
  apply_override(&cfg, "memory=lstm");
  EXPECT_NE(message(cfg).find("'memory'"), std::string::npos) << message(cfg);
  apply_override(&cfg, "memory=gru");
  EXPECT_EQ(message(cfg), "valid");
  apply_override(&cfg, "num_envs=5");  // 5 envs in 2 minibatches of whole envs
  EXPECT_NE(message(cfg).find("divide num_envs"), std::string::npos) << message(cfg);
  apply_override(&cfg, "memory=none");
  EXPECT_EQ(message(cfg), "valid");
  EXPECT_EQ(config_to_json(cfg).at("memory"), "none");
}

}  // namespace
}  // namespace relnav
