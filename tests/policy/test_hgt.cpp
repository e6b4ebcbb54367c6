#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <iostream>
#include <random>

#include "policy/hgt.h"
#include "policy/pooling.h"
#include "tests/policy/policy_test_util.h"

namespace relnav {
namespace {

using testing_util::all_indices;
using testing_util::batch_of;
using testing_util::check_gradient;
using testing_util::hgt_graph;
using testing_util::random_scene_graph;

torch::Tensor i64(std::vector<int64_t> v) { return torch::tensor(v, torch::kInt64); }

torch::Tensor param(torch::nn::Module& m, const std::string& name) {
  for (const auto& p : m.named_parameters())
    if (p.key() == name) return p.value();
  throw std::runtime_error("no parameter " + name);
}

// Six nodes of all three types, one edge of every relation.
GraphTensors all_types_graph() {
  SceneGraph g;
  const NodeType types[] = {NodeType::kRoom,   NodeType::kPlane,  NodeType::kPlane,
                            NodeType::kObject, NodeType::kObject, NodeType::kObject};
  for (int i = 0; i < 6; ++i) {
    Node n;
    n.type = types[i];
    n.category = i;
    g.add_node(n);
  }
  for (int i = 1; i < 6; ++i) g.add_edge(0, i, EdgeType::kContains);
  g.add_edge(3, 1, EdgeType::kAbove);
  g.add_edge(4, 2, EdgeType::kBelow);
  g.add_edge(5, 3, EdgeType::kOnTop);
  g.add_edge(4, 1, EdgeType::kInside);
  g.add_edge(5, 2, EdgeType::kUnder);
  return to_tensors(g);
}

std::vector<int64_t> sample_indices(int64_t n, int count, std::mt19937* rng) {
  std::vector<int64_t> v;
  for (int i = 0; i < count; ++i)
    v.push_back(static_cast<int64_t>((*rng)() % static_cast<uint32_t>(n)));
  return v;
}

TEST(HGT, GradientsMatchFiniteDifferencesInDouble) {
  torch::manual_seed(7);
  std::mt19937 rng(7);
  const GraphTensors gt = all_types_graph();
  const GraphBatch b = batch_of({gt});
  const HGTGraph g = hgt_graph(b);
  HGTEncoder enc(4, 8, /*num_layers=*/3, kNumNodeTypes, 2 * kNumEdgeTypes, /*heads=*/2);
  enc->to(torch::kFloat64);
  {
    // Move mu and the gates off their initial values so their gradients are
    // probed at a generic point.
    torch::NoGradGuard no_grad;
    for (const HGTConv& l : enc->layers()) {
      l->prior.copy_(torch::rand_like(l->prior) + 0.5);  // U(0.5, 1.5)
      l->skip.copy_(torch::rand_like(l->skip) * 2 - 1);
    }
  }
  torch::Tensor x = torch::randn({6, 4}, torch::kFloat64).requires_grad_(true);
  const torch::Tensor r = torch::randn({6, 8}, torch::kFloat64);
  auto loss = [&] { return (enc->forward(x, g) * r).sum(); };

  const testing_util::GradError ex = check_gradient(loss, x, all_indices(x.numel()));
  EXPECT_LT(ex.max_rel, 1e-5) << "input";
  std::cout << "  grad check input: max rel error " << ex.max_rel << "\n";
  EXPECT_GT(ex.max_abs_analytic, 1e-3);

  const HGTConv& first = enc->layers().front();
  const HGTConv& last = enc->layers().back();
  // mu entries that edges actually use (one per layer and head).
  std::vector<int64_t> prior_at;
  for (int64_t e = 0; e < g.prior_index.size(0); e += 3)
    prior_at.push_back(g.prior_index[e].item<int64_t>() * 2 + e % 2);
  struct Probe {
    torch::Tensor t;
    std::vector<int64_t> at;
    const char* what;
  };
  const std::vector<Probe> probes = {
      {first->w_att, sample_indices(first->w_att.numel(), 12, &rng), "w_att[0]"},
      {first->w_msg, sample_indices(first->w_msg.numel(), 12, &rng), "w_msg[0]"},
      {first->prior, prior_at, "prior[0]"},
      {last->prior, prior_at, "prior[2]"},
      {first->skip, all_indices(3), "skip[0]"},
      {last->w_att, sample_indices(last->w_att.numel(), 12, &rng), "w_att[2]"},
      {param(*enc, "conv1.kqv.weight"), sample_indices(8 * 24 * 3, 12, &rng), "kqv[1]"},
      {param(*enc, "conv2.out.weight"), sample_indices(8 * 8 * 3, 12, &rng), "out[2]"},
  };
  for (const Probe& p : probes) {
    const testing_util::GradError e = check_gradient(loss, p.t, p.at);
    EXPECT_LT(e.max_rel, 1e-5) << p.what;
    std::cout << "  grad check " << p.what << ": max rel error " << e.max_rel << "\n";
    EXPECT_GT(e.max_abs_analytic, 1e-6) << p.what << " has no gradient at the probed entries";
  }
}

// The layer written out edge by edge and head by head, straight from the
// paper's equations, with this module's parameters.
torch::Tensor reference_conv(HGTConv& conv, const torch::Tensor& x,
                             const std::vector<int64_t>& type,
                             const std::vector<std::array<int64_t, 3>>& edges /*src, dst, type*/) {
  const int64_t n = x.size(0), out = conv->out_dim(), heads = conv->heads(), d = out / heads;
  const torch::Tensor w_kqv = param(*conv, "kqv.weight"), b_kqv = param(*conv, "kqv.bias");
  const torch::Tensor w_out = param(*conv, "out.weight"), b_out = param(*conv, "out.bias");
  std::vector<torch::Tensor> k, q, v;
  for (int64_t i = 0; i < n; ++i) {
    const torch::Tensor z = torch::matmul(x[i], w_kqv[type[i]]) + b_kqv[type[i]];
    k.push_back(z.slice(0, 0, out).view({heads, d}));
    q.push_back(z.slice(0, out, 2 * out).view({heads, d}));
    v.push_back(z.slice(0, 2 * out, 3 * out).view({heads, d}));
  }
  std::vector<torch::Tensor> rows;
  for (int64_t t = 0; t < n; ++t) {
    torch::Tensor agg = torch::zeros({heads, d}, x.options());
    for (int64_t h = 0; h < heads; ++h) {
      std::vector<double> score;
      std::vector<torch::Tensor> msg;
      for (const auto& e : edges) {
        if (e[1] != t) continue;
        const int64_t src = e[0], et = e[2];
        const double mu = conv->prior[type[src]][et][type[t]][h].item<double>();
        score.push_back(
            torch::dot(torch::matmul(k[src][h], conv->w_att[et][h]), q[t][h]).item<double>() * mu /
            std::sqrt(static_cast<double>(d)));
        msg.push_back(torch::matmul(v[src][h], conv->w_msg[et][h]));
      }
      double z = 0;
      for (double sc : score) z += std::exp(sc);
      for (size_t j = 0; j < score.size(); ++j) agg[h] += msg[j] * (std::exp(score[j]) / z);
    }
    const torch::Tensor a =
        torch::matmul(torch::gelu(agg.reshape({out})), w_out[type[t]]) + b_out[type[t]];
    const double gate = 1.0 / (1.0 + std::exp(-conv->skip[type[t]].item<double>()));
    rows.push_back(gate * a + (1 - gate) * x[t]);
  }
  return torch::stack(rows);
}

TEST(HGT, LayerMatchesThePaperWrittenOutPerEdgeAndHead) {
  torch::manual_seed(13);
  HGTConv conv(4, 4, kNumNodeTypes, 3, 2);
  conv->to(torch::kFloat64);
  torch::NoGradGuard no_grad;
  // A distinct mu per (src type, edge type, dst type, head), in [0.2, 2).
  conv->prior.copy_(torch::rand_like(conv->prior) * 1.8 + 0.2);
  conv->skip.copy_(torch::tensor({-1.0, 0.5, 2.0}));
  const std::vector<int64_t> type = {0, 1, 2, 2, 1};
  // Node 0 hears from three edge types, node 2 from two, node 1 from nobody.
  const std::vector<std::array<int64_t, 3>> edges = {{1, 0, 0}, {2, 0, 1}, {3, 0, 2}, {0, 2, 1},
                                                     {4, 2, 1}, {2, 3, 0}, {0, 4, 2}, {3, 4, 2}};
  std::vector<int64_t> ei(2 * edges.size()), et(edges.size());
  for (size_t j = 0; j < edges.size(); ++j) {
    ei[j] = edges[j][0];
    ei[edges.size() + j] = edges[j][1];
    et[j] = edges[j][2];
  }
  const torch::Tensor x = torch::randn({5, 4}, torch::kFloat64);
  const torch::Tensor got = conv->forward(x, i64(type), i64(ei).view({2, -1}), i64(et));
  const torch::Tensor want = reference_conv(conv, x, type, edges);
  EXPECT_TRUE(torch::allclose(got, want, 1e-10, 1e-10)) << got << "\n" << want;
}

TEST(HGT, NodeWithoutIncomingEdgesGetsZeroAggregate) {
  torch::manual_seed(11);
  HGTConv conv(4, 4, kNumNodeTypes, 2, 2);
  {
    torch::NoGradGuard no_grad;
    conv->skip.copy_(torch::tensor({-1.f, 0.5f, 2.f}));  // a different gate per type
  }
  const torch::Tensor node_type = i64({0, 1, 2});
  const torch::Tensor x = torch::randn({3, 4});
  // Only node 1 receives a message.
  const torch::Tensor out = conv->forward(x, node_type, i64({0, 1}).view({2, 1}), i64({1}));
  ASSERT_TRUE(torch::isfinite(out).all().item<bool>());
  const torch::Tensor gate = torch::sigmoid(conv->skip);
  const torch::Tensor a_bias = param(*conv, "out.bias");
  for (int64_t n : {0, 2}) {  // A(gelu(0)) = A's bias; the rest is the skip
    const torch::Tensor expect = gate[n] * a_bias[n] + (1 - gate[n]) * x[n];
    EXPECT_TRUE(torch::allclose(out[n], expect, 1e-6, 1e-6)) << n;
  }
  const torch::Tensor no_msg = gate[1] * a_bias[1] + (1 - gate[1]) * x[1];
  EXPECT_FALSE(torch::allclose(out[1], no_msg, 1e-4, 1e-4));
  // No edges at all.
  const torch::Tensor empty = conv->forward(x, node_type, torch::empty({2, 0}, torch::kInt64),
                                            torch::empty({0}, torch::kInt64));
  EXPECT_TRUE(torch::allclose(empty.select(0, 1), no_msg, 1e-6, 1e-6));
}

TEST(HGT, ReverseEdgesLetRoomsHearTheirObjects) {
  const torch::Tensor ei = i64({0, 0, 3, 1, 2, 1}).view({2, 3});
  const torch::Tensor et = i64({0, 0, 1});
  const EdgeSet both = add_reverse_edges(ei, et, kNumEdgeTypes);
  EXPECT_TRUE(
      torch::equal(both.edge_index, i64({0, 0, 3, 1, 2, 1, 1, 2, 1, 0, 0, 3}).view({2, 6})));
  EXPECT_TRUE(torch::equal(both.edge_type, i64({0, 0, 1, 6, 6, 7})));

  torch::manual_seed(5);
  HGTEncoder enc(4, 8, 2, kNumNodeTypes, 2 * kNumEdgeTypes, 2);
  const torch::Tensor node_type = i64({0, 2, 2, 2});
  torch::Tensor x = torch::randn({4, 4});
  torch::Tensor x2 = x.clone();
  x2[2] += 1.f;  // change one object
  const torch::Tensor fwd = enc->forward(x, node_type, ei, et);
  const torch::Tensor fwd2 = enc->forward(x2, node_type, ei, et);
  EXPECT_TRUE(torch::equal(fwd[0], fwd2[0]));  // edges only leave the room
  const torch::Tensor rev = enc->forward(x, node_type, both.edge_index, both.edge_type);
  const torch::Tensor rev2 = enc->forward(x2, node_type, both.edge_index, both.edge_type);
  EXPECT_FALSE(torch::allclose(rev[0], rev2[0], 1e-4, 1e-4));
}

// NodeEmbedding -> HGT -> all three poolings, the model's graph path.
struct GraphPipeline {
  NodeEmbedding embed{9, 16};
  HGTEncoder enc{16, 16, 3, kNumNodeTypes, 2 * kNumEdgeTypes, 4};
  LearnedAttentionPool ln{16, 6, 16};
  torch::Tensor goal_emb;  // [B, 6]

  struct Out {
    torch::Tensor nodes, mean, td, ln, ln_weights;
  };
  Out run(const GraphBatch& b, const torch::Tensor& goal) {
    const HGTGraph g = hgt_graph(b);
    const torch::Tensor x0 = embed(b.category, b.node_type, b.features);
    Out o;
    o.nodes = enc->forward(x0, g);
    o.mean = mean_pool(o.nodes, b.batch, b.num_graphs);
    o.td = task_driven_pool(o.nodes, b.category, b.batch, b.num_graphs, goal).pooled;
    const PoolResult r =
        ln(x0, o.nodes, g, b.batch, b.num_graphs, goal_emb.slice(0, 0, b.num_graphs));
    o.ln = r.pooled;
    o.ln_weights = r.weights;
    return o;
  }
};

TEST(HGT, OutputsFollowNodeAndEdgeOrder) {
  torch::manual_seed(21);
  std::mt19937 rng(21);
  const GraphTensors a = to_tensors(random_scene_graph(&rng, 2, 7, 9));
  const GraphTensors c = to_tensors(random_scene_graph(&rng, 1, 4, 9));
  const GraphBatch b = batch_of({a, c});
  const torch::Tensor goal = i64({1, 2, 3, 2, 4, 1}).view({2, 3});
  GraphPipeline p;
  p.goal_emb = torch::randn({2, 6});
  torch::NoGradGuard no_grad;
  const GraphPipeline::Out ref = p.run(b, goal);

  // Shuffle nodes across the whole batch (graphs interleaved) and edges.
  const int64_t n = b.node_type.size(0), e = b.edge_type.size(0);
  const torch::Tensor perm = torch::randperm(n, torch::kInt64);  // new k holds old perm[k]
  const torch::Tensor inv = torch::empty_like(perm).scatter_(0, perm, torch::arange(n));
  const torch::Tensor eperm = torch::randperm(e, torch::kInt64);
  GraphBatch s;
  s.num_graphs = b.num_graphs;
  s.node_type = b.node_type.index_select(0, perm);
  s.category = b.category.index_select(0, perm);
  s.features = b.features.index_select(0, perm);
  s.batch = b.batch.index_select(0, perm);
  s.edge_index =
      inv.index_select(0, b.edge_index.reshape({-1})).view({2, e}).index_select(1, eperm);
  s.edge_type = b.edge_type.index_select(0, eperm);
  const GraphPipeline::Out got = p.run(s, goal);

  EXPECT_TRUE(torch::allclose(got.nodes, ref.nodes.index_select(0, perm), 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(got.ln_weights, ref.ln_weights.index_select(0, perm), 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(got.mean, ref.mean, 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(got.td, ref.td, 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(got.ln, ref.ln, 1e-5, 1e-5));
  EXPECT_FALSE(torch::allclose(got.nodes, ref.nodes, 1e-3, 1e-3));  // the shuffle did something
}

TEST(HGT, BatchedGraphsMatchOneAtATime) {
  torch::manual_seed(31);
  std::mt19937 rng(31);
  const std::vector<GraphTensors> graphs = {to_tensors(random_scene_graph(&rng, 1, 2, 9)),
                                            to_tensors(random_scene_graph(&rng, 2, 9, 9)),
                                            to_tensors(random_scene_graph(&rng, 0, 3, 9))};
  const torch::Tensor goal = i64({1, 2, 1, 2, 3, 4, 1, 5, 2}).view({3, 3});
  GraphPipeline p;
  p.goal_emb = torch::randn({3, 6});
  torch::NoGradGuard no_grad;
  const GraphPipeline::Out all = p.run(batch_of(graphs), goal);
  int64_t off = 0;
  for (size_t k = 0; k < graphs.size(); ++k) {
    const auto ki = static_cast<int64_t>(k);
    GraphPipeline q = p;  // same modules (holders share)
    q.goal_emb = p.goal_emb.slice(0, ki, ki + 1);
    const GraphPipeline::Out one = q.run(batch_of({graphs[k]}), goal.slice(0, ki, ki + 1));
    const int64_t nk = graphs[k].num_nodes;
    EXPECT_TRUE(torch::allclose(one.nodes, all.nodes.slice(0, off, off + nk), 1e-5, 1e-5)) << k;
    EXPECT_TRUE(torch::allclose(one.ln_weights, all.ln_weights.slice(0, off, off + nk), 1e-5, 1e-5))
        << k;
    EXPECT_TRUE(torch::allclose(one.mean, all.mean.slice(0, ki, ki + 1), 1e-5, 1e-5)) << k;
    EXPECT_TRUE(torch::allclose(one.td, all.td.slice(0, ki, ki + 1), 1e-5, 1e-5)) << k;
    EXPECT_TRUE(torch::allclose(one.ln, all.ln.slice(0, ki, ki + 1), 1e-5, 1e-5)) << k;
    off += nk;
  }
}

TEST(HGT, EncoderStacksLayersWithReluBetween) {
  torch::manual_seed(41);
  std::mt19937 rng(41);
  const GraphBatch b = batch_of({to_tensors(random_scene_graph(&rng, 2, 4, 9))});
  const HGTGraph g = hgt_graph(b);
  HGTEncoder enc(6, 8, 3, kNumNodeTypes, 2 * kNumEdgeTypes, 2);
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({b.node_type.size(0), 6});
  std::vector<HGTConv> l = enc->layers();  // holders share the modules
  ASSERT_EQ(l.size(), 3u);
  const torch::Tensor want =
      l[2]->forward(torch::relu(l[1]->forward(torch::relu(l[0]->forward(x, g)), g)), g);
  const torch::Tensor got = enc->forward(x, g);
  EXPECT_TRUE(torch::allclose(got, want, 1e-6, 1e-6));
  EXPECT_LT(got.min().item<float>(), 0.f);  // no ReLU after the last layer
}

TEST(HGT, RejectsOutOfRangeTypesAndIndices) {
  HGTConv conv(4, 4, kNumNodeTypes, 2, 2);
  const torch::Tensor x = torch::randn({2, 4});
  const torch::Tensor ei = i64({0, 1});
  EXPECT_THROW(conv->forward(x, i64({0, 3}), ei.view({2, 1}), i64({0})), std::invalid_argument);
  EXPECT_THROW(conv->forward(x, i64({0, 1}), ei.view({2, 1}), i64({2})), std::invalid_argument);
  EXPECT_THROW(conv->forward(x, i64({0, 1}), i64({0, 2}).view({2, 1}), i64({0})),
               std::invalid_argument);
  EXPECT_THROW(HGTConv(4, 6, kNumNodeTypes, 2, 4), std::invalid_argument);  // 6 % 4 != 0
}

}  // namespace
}  // namespace relnav
