#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "policy/model.h"
#include "sim/task2d/env_2d.h"
#include "tests/policy/policy_test_util.h"

namespace relnav {
namespace {

using testing_util::random_scene_graph;

constexpr int kVocab = 9;
constexpr int kSide = 32;  // small images keep the per-model forward cheap

ModelConfig small_config() {
  ModelConfig c;
  c.vocab_size = kVocab;
  c.num_actions = 5;
  c.image_height = kSide;
  c.image_width = kSide;
  c.has_depth = true;
  return c;
}

std::vector<Observation> random_observations(int count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<Observation> obs(static_cast<size_t>(count));
  for (int k = 0; k < count; ++k) {
    Observation& o = obs[static_cast<size_t>(k)];
    o.rgb.resize(kSide, kSide, 3);
    for (uint8_t& v : o.rgb.data) v = static_cast<uint8_t>(rng() & 0xff);
    o.depth.resize(kSide, kSide, 1);
    for (float& v : o.depth.data) v = static_cast<float>(rng() % 1500) / 100.f;
    o.graph = random_scene_graph(&rng, 1 + k % 2, 2 + 3 * k, kVocab);
    o.goal.relation = static_cast<EdgeType>(1 + k % 2);
    o.goal.target_category = 2 + k;
    o.goal.reference_category = 1;
  }
  return obs;
}

std::vector<const Observation*> pointers(const std::vector<Observation>& obs) {
  std::vector<const Observation*> p;
  for (const Observation& o : obs) p.push_back(&o);
  return p;
}

TEST(ModelNames, EveryListedNameParsesToItsParts) {
  ASSERT_EQ(model_names().size(), 11u);
  for (const std::string& name : model_names()) {
    ModelSpec s;
    ASSERT_TRUE(parse_model_name(name, &s)) << name;
    EXPECT_EQ(s.name, name);
    EXPECT_EQ(s.rgb, name.rfind("rgb", 0) == 0) << name;
    EXPECT_EQ(s.depth, name.rfind("rgbd", 0) == 0) << name;
    EXPECT_EQ(s.graph, name.find("sg") != std::string::npos) << name;
  }
  ModelSpec s;
  ASSERT_TRUE(parse_model_name("rgbd_sg_ln", &s));
  EXPECT_EQ(s.pooling, GraphPooling::kLearned);
  ASSERT_TRUE(parse_model_name("sg_td", &s));
  EXPECT_EQ(s.pooling, GraphPooling::kTaskDriven);
  EXPECT_FALSE(s.rgb);
  ASSERT_TRUE(parse_model_name("rgb_sg", &s));
  EXPECT_EQ(s.pooling, GraphPooling::kMean);
  ASSERT_TRUE(parse_model_name("rgb", &s));
  EXPECT_EQ(s.pooling, GraphPooling::kNone);
}

TEST(ModelNames, UnknownNamesAreErrorsThatListTheValidOnes) {
  for (const char* bad : {"", "rgb_", "_sg", "rgb_td", "sg_sg", "rgb_sg_td_ln", "RGB", "d",
                          "rgbd_ln", "sg_mean", "rgb_sg_xx", "rgbsg"}) {
    ModelSpec s;
    s.name = "untouched";
    EXPECT_FALSE(parse_model_name(bad, &s)) << bad;
    EXPECT_EQ(s.name, "untouched");
  }
  try {
    PolicyModel m("rgb_gnn", small_config());
    FAIL() << "no error for an unknown model";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("rgb_gnn"), std::string::npos) << msg;
    for (const std::string& name : model_names())
      EXPECT_NE(msg.find(name), std::string::npos) << msg;
  }
}

TEST(Model, ForwardShapesForEveryModel) {
  torch::manual_seed(0);
  const std::vector<Observation> obs = random_observations(3, 1);
  int64_t num_nodes = 0;
  for (const Observation& o : obs) num_nodes += o.graph.num_nodes();
  for (const std::string& name : model_names()) {
    PolicyModel m(name, small_config());
    const PolicyInput in = m->make_input(pointers(obs));
    EXPECT_EQ(in.rgb.defined(), m->spec().rgb) << name;
    EXPECT_EQ(in.depth.defined(), m->spec().depth) << name;
    EXPECT_EQ(in.graphs.batch.defined(), m->spec().graph) << name;
    torch::NoGradGuard no_grad;
    const PolicyOutput out = m->forward(in);
    ASSERT_EQ(out.logits.sizes(), (std::vector<int64_t>{3, 5})) << name;
    ASSERT_EQ(out.value.sizes(), (std::vector<int64_t>{3})) << name;
    EXPECT_TRUE(torch::isfinite(out.logits).all().item<bool>()) << name;
    EXPECT_TRUE(torch::isfinite(out.value).all().item<bool>()) << name;
    const bool weighted = m->spec().pooling == GraphPooling::kTaskDriven ||
                          m->spec().pooling == GraphPooling::kLearned;
    ASSERT_EQ(out.node_weights.defined(), weighted) << name;
    if (weighted) {
      EXPECT_EQ(out.node_weights.sizes(), (std::vector<int64_t>{num_nodes})) << name;
    }
  }
}

TEST(Model, BatchedMatchesOneAtATimeAndTrains) {
  torch::manual_seed(1);
  const std::vector<Observation> obs = random_observations(3, 2);
  PolicyModel m("rgbd_sg_ln", small_config());
  PolicyOutput all;
  {
    torch::NoGradGuard no_grad;
    all = m->forward(m->make_input(pointers(obs)));
    int64_t off = 0;
    for (size_t k = 0; k < obs.size(); ++k) {
      const auto ki = static_cast<int64_t>(k);
      const PolicyOutput one = m->forward(m->make_input({&obs[k]}));
      EXPECT_TRUE(torch::allclose(one.logits, all.logits.slice(0, ki, ki + 1), 1e-5, 1e-5)) << k;
      EXPECT_TRUE(torch::allclose(one.value, all.value.slice(0, ki, ki + 1), 1e-5, 1e-5)) << k;
      const int64_t nk = obs[k].graph.num_nodes();
      EXPECT_TRUE(
          torch::allclose(one.node_weights, all.node_weights.slice(0, off, off + nk), 1e-5, 1e-5))
          << k;
      off += nk;
    }
  }
  // Samples differ, so the outputs do too.
  EXPECT_FALSE(torch::allclose(all.value[0], all.value[1]));
  // One backward reaches every encoder.
  const PolicyOutput out = m->forward(m->make_input(pointers(obs)));
  (out.logits.pow(2).sum() + out.value.pow(2).sum()).backward();
  for (const char* prefix :
       {"rgb_encoder.stem.weight", "depth_encoder.stem.weight", "node_embedding.category.weight",
        "gnn.conv0.w_att", "ln_pool.score.weight", "goal_target.weight", "critic.0.weight"}) {
    bool found = false;
    for (const auto& p : m->named_parameters())
      if (p.key() == prefix) {
        found = true;
        ASSERT_TRUE(p.value().grad().defined()) << prefix;
        EXPECT_GT(p.value().grad().abs().sum().item<float>(), 0.f) << prefix;
      }
    EXPECT_TRUE(found) << prefix;
  }
}

TEST(Model, FusedRgbdEncoderIsOneEncoderOverFourChannelsThatSeesBoth) {
  torch::manual_seed(4);
  ModelConfig c = small_config();
  c.rgbd_encoder = "fused";
  PolicyModel fused("rgbd_sg_td", c);
  PolicyModel separate("rgbd_sg_td", small_config());
  bool has_depth_encoder = false;
  for (const auto& p : fused->named_parameters()) {
    has_depth_encoder |= p.key().rfind("depth_encoder.", 0) == 0;
    if (p.key() == "rgb_encoder.stem.weight") {
      EXPECT_EQ(p.value().size(1), 4);
    }
  }
  EXPECT_FALSE(has_depth_encoder);
  int64_t n_fused = 0, n_separate = 0;
  for (const auto& p : fused->parameters()) n_fused += p.numel();
  for (const auto& p : separate->parameters()) n_separate += p.numel();
  EXPECT_LT(n_fused, n_separate);
  // Changing only the depth, or only the colours, changes the output.
  std::vector<Observation> obs = random_observations(1, 5);
  torch::NoGradGuard no_grad;
  const torch::Tensor base = fused->forward(fused->make_input(pointers(obs))).value;
  std::vector<Observation> deeper = obs;
  for (float& v : deeper[0].depth.data) v = 14.f - v;
  EXPECT_FALSE(torch::allclose(fused->forward(fused->make_input(pointers(deeper))).value, base));
  std::vector<Observation> recoloured = obs;
  for (uint8_t& v : recoloured[0].rgb.data) v = static_cast<uint8_t>(255 - v);
  EXPECT_FALSE(torch::allclose(fused->forward(fused->make_input(pointers(recoloured))).value, base));
  // A model without depth has its one encoder either way; only the two
  // values exist.
  PolicyModel rgb_fused("rgb_sg_td", c);
  PolicyModel rgb_plain("rgb_sg_td", small_config());
  EXPECT_EQ(rgb_fused->parameters().size(), rgb_plain->parameters().size());
  for (const auto& p : rgb_fused->named_parameters())
    if (p.key() == "rgb_encoder.stem.weight") {
      EXPECT_EQ(p.value().size(1), 3);
    }
  c.rgbd_encoder = "both";
  EXPECT_THROW(PolicyModel("rgbd", c), std::invalid_argument);
}

TEST(Model, OutputDependsOnEveryGoalPart) {
  torch::manual_seed(6);
  const std::vector<Observation> obs = random_observations(2, 7);
  for (const char* name : {"rgb", "sg_td"}) {
    PolicyModel m(name, small_config());
    torch::NoGradGuard no_grad;
    const PolicyInput in = m->make_input(pointers(obs));
    const torch::Tensor base = m->forward(in).value;
    for (int64_t col = 0; col < 3; ++col) {
      PolicyInput changed = in;
      changed.goal = in.goal.clone();
      changed.goal.select(1, col).fill_(col == 0 ? 4 : 7);  // unused by the originals
      EXPECT_FALSE(torch::allclose(m->forward(changed).value, base, 1e-6, 1e-6))
          << name << " ignores goal column " << col;
    }
  }
}

// The exploratory task's goal names a room: a fourth column, embedded beside
// the others, which the output depends on; the directed task's models have no
// room embedding and take three columns.
TEST(Model, AGoalWithARoomIsAFourthColumnTheOutputDependsOn) {
  torch::manual_seed(6);
  std::vector<Observation> obs = random_observations(2, 7);
  obs[0].goal.room_category = 3;
  obs[1].goal.room_category = 5;
  ModelConfig c = small_config();
  c.goal_room = true;
  for (const char* name : {"rgb", "sg_td", "sg_ln"}) {
    PolicyModel m(name, c);
    torch::NoGradGuard no_grad;
    const PolicyInput in = m->make_input(pointers(obs));
    EXPECT_TRUE(torch::equal(in.goal.select(1, 3), torch::tensor({3, 5}, torch::kInt64)));
    const torch::Tensor base = m->forward(in).value;
    PolicyInput changed = in;
    changed.goal = in.goal.clone();
    changed.goal.select(1, 3).fill_(8);
    EXPECT_FALSE(torch::allclose(m->forward(changed).value, base, 1e-6, 1e-6)) << name << " ignores the room";
    PolicyInput three = in;
    three.goal = in.goal.slice(1, 0, 3);
    EXPECT_THROW(m->forward(three), std::invalid_argument) << name;
    PolicyInput bad = in;
    bad.goal = in.goal.clone();
    bad.goal[0][3] = kVocab;
    EXPECT_THROW(m->forward(bad), std::invalid_argument) << name;
  }
  PolicyModel plain("sg_td", small_config());
  EXPECT_EQ(plain->make_input(pointers(obs)).goal.size(1), 3);
  for (const auto& p : plain->named_parameters()) EXPECT_EQ(p.key().find("goal_room"), std::string::npos);
}

TEST(Model, InputConversion) {
  std::vector<Observation> obs = random_observations(2, 3);
  obs[1].rgb.at(5, 7)[0] = 255;
  obs[1].rgb.at(5, 7)[1] = 0;
  obs[1].rgb.at(5, 7)[2] = 51;
  float* d = obs[0].depth.data.data();
  d[0] = 5.f;
  d[1] = 25.f;
  d[2] = -1.f;
  d[3] = std::numeric_limits<float>::quiet_NaN();
  d[4] = std::numeric_limits<float>::infinity();
  InputOptions opts;
  opts.depth = true;
  opts.max_depth = 10.f;
  const PolicyInput in = make_policy_input(pointers(obs), opts);
  ASSERT_EQ(in.rgb.sizes(), (std::vector<int64_t>{2, 3, kSide, kSide}));
  EXPECT_FLOAT_EQ(in.rgb[1][0][5][7].item<float>(), 1.f);
  EXPECT_FLOAT_EQ(in.rgb[1][1][5][7].item<float>(), 0.f);
  EXPECT_FLOAT_EQ(in.rgb[1][2][5][7].item<float>(), 0.2f);
  // The whole tensor against a direct per-element conversion.
  for (int64_t k = 0; k < 2; ++k)
    for (int64_t y = 0; y < kSide; y += 3)
      for (int64_t x = 0; x < kSide; x += 5)
        for (int64_t c = 0; c < 3; ++c)
          ASSERT_FLOAT_EQ(
              in.rgb[k][c][y][x].item<float>(),
              obs[static_cast<size_t>(k)].rgb.at(static_cast<int>(y), static_cast<int>(x))[c] /
                  255.f);
  ASSERT_EQ(in.depth.sizes(), (std::vector<int64_t>{2, 1, kSide, kSide}));
  const torch::Tensor d0 = in.depth[0][0][0];
  EXPECT_FLOAT_EQ(d0[0].item<float>(), 0.5f);
  EXPECT_FLOAT_EQ(d0[1].item<float>(), 1.f);  // clipped
  EXPECT_FLOAT_EQ(d0[2].item<float>(), 0.f);
  EXPECT_FLOAT_EQ(d0[3].item<float>(), 1.f);  // NaN reads as far
  EXPECT_FLOAT_EQ(d0[4].item<float>(), 1.f);
  EXPECT_TRUE(torch::equal(in.goal, torch::tensor({1, 2, 1, 2, 3, 1}, torch::kInt64).view({2, 3})));
  EXPECT_EQ(in.graphs.num_graphs, 2);
  EXPECT_EQ(in.graphs.node_type.size(0), obs[0].graph.num_nodes() + obs[1].graph.num_nodes());

  std::vector<Observation> mixed = random_observations(2, 4);
  mixed[1].rgb.resize(kSide, kSide + 1, 3);
  EXPECT_THROW(make_policy_input(pointers(mixed), opts), std::invalid_argument);
  EXPECT_THROW(make_policy_input({}, opts), std::invalid_argument);
}

TEST(Model, RejectsDepthModelWithoutDepthAndBadInputs) {
  ModelConfig c = small_config();
  c.has_depth = false;
  EXPECT_THROW(PolicyModel("rgbd", c), std::invalid_argument);
  PolicyModel m("rgb_sg", small_config());
  const std::vector<Observation> obs = random_observations(2, 5);
  PolicyInput in = m->make_input(pointers(obs));
  PolicyInput no_rgb = in;
  no_rgb.rgb = torch::Tensor();
  EXPECT_THROW(m->forward(no_rgb), std::invalid_argument);
  PolicyInput big = in;
  big.rgb = torch::zeros({2, 3, 64, 64});
  EXPECT_THROW(m->forward(big), std::invalid_argument);
  PolicyInput bad_goal = in;
  bad_goal.goal = in.goal.clone();
  bad_goal.goal[0][1] = kVocab;
  EXPECT_THROW(m->forward(bad_goal), std::invalid_argument);
}

TEST(Model, TaskDrivenWeightsOnTheTwoDTask) {
  Env2DConfig ec;
  ec.min_distractors = 3;
  ec.max_distractors = 6;
  Env2D env(ec);
  std::vector<Observation> obs = {env.reset(10), env.reset(11)};
  torch::manual_seed(2);
  PolicyModel m("rgb_sg_td", model_config_for(env.spec()));
  torch::NoGradGuard no_grad;
  const PolicyOutput out = m->forward(m->make_input(pointers(obs)));
  EXPECT_EQ(out.logits.sizes(), (std::vector<int64_t>{2, 2}));
  std::vector<float> expect;
  for (const Observation& o : obs)
    for (const Node& n : o.graph.nodes)
      expect.push_back(
          n.category == o.goal.target_category || n.category == o.goal.reference_category ? 1.f
                                                                                          : 0.f);
  EXPECT_TRUE(torch::equal(out.node_weights, torch::tensor(expect)));
  EXPECT_EQ(out.node_weights.sum().item<float>(), 8.f);  // two circles, two rectangles each
}

// Two episodes that differ only in their first observation and end on the
// same one; the label is which first observation it was. A memoryless model
// gives both second steps the same output, so it cannot beat chance; the GRU
// learns it, and zeroing its state at an episode start forgets it.
TEST(Memory, GruCarriesInformationAcrossStepsWhereAMemorylessModelCannot) {
  torch::manual_seed(0);
  const std::vector<Observation> obs = random_observations(3, 21);
  // Rows t-major: t = 0 (episode A first, episode B first), t = 1 (both the same).
  const std::vector<const Observation*> seq = {&obs[0], &obs[1], &obs[2], &obs[2]};
  const auto starts = torch::tensor({1.f, 1.f, 0.f, 0.f}).reshape({2, 2});
  const auto labels = torch::tensor({int64_t{0}, int64_t{1}});
  for (const char* memory : {"none", "gru"}) {
    ModelConfig c = small_config();
    c.memory = memory;
    c.memory_dim = 16;
    PolicyModel m("sg", c);
    EXPECT_EQ(m->has_memory(), std::string(memory) == "gru");
    torch::optim::Adam opt(m->parameters(), torch::optim::AdamOptions(3e-3));
    PolicyInput in = m->make_input(seq);
    in.memory = m->has_memory() ? m->initial_memory(2) : torch::Tensor();
    double loss_value = 0;
    for (int it = 0; it < 300; ++it) {
      const PolicyOutput out = m->forward_sequence(in, 2, starts);
      const auto loss = torch::nn::functional::cross_entropy(out.logits.slice(0, 2, 4), labels);
      opt.zero_grad();
      loss.backward();
      opt.step();
      loss_value = loss.item<double>();
    }
    torch::NoGradGuard ng;
    const PolicyOutput out = m->forward_sequence(in, 2, starts);
    const auto last = out.logits.slice(0, 2, 4);
    if (!m->has_memory()) {
      EXPECT_TRUE(torch::equal(last[0], last[1]));  // the same input, the same output
      EXPECT_GT(loss_value, 0.69);                  // no better than log 2
      continue;
    }
    EXPECT_LT(loss_value, 0.05);
    EXPECT_EQ(last.argmax(1)[0].item<int64_t>(), 0);
    EXPECT_EQ(last.argmax(1)[1].item<int64_t>(), 1);
    EXPECT_EQ(out.memory.sizes(), (std::vector<int64_t>{2, 16}));
    // An episode that starts at the second step knows nothing of the first.
    const PolicyOutput fresh = m->forward_sequence(in, 2, torch::ones({2, 2}));
    EXPECT_TRUE(torch::equal(fresh.logits[2], fresh.logits[3]));
    // Step by step with the state carried by hand: the same as the unroll.
    PolicyInput first = m->make_input({seq[0], seq[1]}), second = m->make_input({seq[2], seq[3]});
    first.memory = m->initial_memory(2);
    second.memory = m->forward(first).memory;
    EXPECT_TRUE(torch::allclose(m->forward(second).logits, last, 0, 1e-6));
  }
}

TEST(Memory, BadMemoryInputsAreErrors) {
  ModelConfig c = small_config();
  c.memory = "lstm";
  EXPECT_THROW(PolicyModel("sg", c), std::invalid_argument);
  c.memory = "gru";
  PolicyModel m("sg", c);
  const std::vector<Observation> obs = random_observations(2, 3);
  PolicyInput in = m->make_input(pointers(obs));
  EXPECT_THROW(m->forward(in), std::invalid_argument);  // no state given
  in.memory = m->initial_memory(3);
  EXPECT_THROW(m->forward(in), std::invalid_argument);  // a state per env
  in.memory = m->initial_memory(1);
  EXPECT_THROW(m->forward_sequence(in, 2, torch::zeros({3, 1})), std::invalid_argument);
  EXPECT_NO_THROW(m->forward_sequence(in, 2, torch::zeros({2, 1})));
}

}  // namespace
}  // namespace relnav
