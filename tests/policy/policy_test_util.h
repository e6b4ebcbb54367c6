// Shared fixtures of the policy tests: random typed scene graphs and a
// central-difference gradient probe.
#pragma once

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "graph/scene_graph.h"
#include "policy/graph_batch.h"
#include "policy/hgt.h"

namespace relnav {
namespace testing_util {

// Room node 0, then planes, then objects. The room contains every node; each
// object relates to a random plane, and to another object, with a random
// non-contains relation, so all node types and (over a few graphs) all edge
// types occur.
inline SceneGraph random_scene_graph(std::mt19937* rng, int num_planes, int num_objects,
                                     int vocab_size) {
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  std::uniform_int_distribution<int> category(1, vocab_size - 1);
  std::uniform_int_distribution<int> relation(1, kNumEdgeTypes - 1);
  SceneGraph g;
  Node room;
  room.type = NodeType::kRoom;
  room.category = 0;
  g.add_node(room);
  auto add = [&](NodeType type) {
    Node n;
    n.type = type;
    n.category = category(*rng);
    n.position = {unit(*rng), unit(*rng), unit(*rng)};
    n.size = {unit(*rng), unit(*rng), unit(*rng)};
    const int id = g.add_node(n);
    g.add_edge(0, id, EdgeType::kContains);
    return id;
  };
  std::vector<int> planes, objects;
  for (int i = 0; i < num_planes; ++i) planes.push_back(add(NodeType::kPlane));
  for (int i = 0; i < num_objects; ++i) objects.push_back(add(NodeType::kObject));
  for (size_t i = 0; i < objects.size(); ++i) {
    if (!planes.empty())
      g.add_edge(objects[i], planes[static_cast<size_t>((*rng)()) % planes.size()],
                 static_cast<EdgeType>(relation(*rng)));
    if (objects.size() > 1 && i % 2 == 0)
      g.add_edge(objects[i], objects[(i + 1) % objects.size()],
                 static_cast<EdgeType>(relation(*rng)));
  }
  return g;
}

// HGT index work for a batch, with the reverse edges the model adds.
inline HGTGraph hgt_graph(const GraphBatch& b) {
  const EdgeSet e = add_reverse_edges(b.edge_index, b.edge_type, kNumEdgeTypes);
  return HGTGraph::make(b.node_type, e.edge_index, e.edge_type, kNumNodeTypes, 2 * kNumEdgeTypes);
}

inline GraphBatch batch_of(const std::vector<GraphTensors>& graphs) {
  std::vector<const GraphTensors*> ptrs;
  for (const GraphTensors& g : graphs) ptrs.push_back(&g);
  return collate_graphs(ptrs);
}

struct GradError {
  double max_rel = 0;  // largest |a - n| / max(|a|, |n|, floor)
  double max_abs_analytic = 0;
};

// Compares d loss / d t at the flat entries `at` of leaf `t` with a
// five-point central difference of step `h`: truncation is O(h^4), so in
// double the difference is good to ~1e-12 absolute and even gradients of
// 1e-5 are checked to better than 1e-6 relative. The floor keeps entries that
// are zero up to rounding from reading as large relative errors.
inline GradError check_gradient(const std::function<torch::Tensor()>& loss, torch::Tensor t,
                                const std::vector<int64_t>& at, double h = 1e-4,
                                double floor = 1e-6) {
  if (t.grad().defined()) t.mutable_grad().zero_();
  loss().backward();
  const torch::Tensor analytic = t.grad().reshape({-1}).clone();
  GradError err;
  torch::NoGradGuard no_grad;
  torch::Tensor flat = t.view({-1});
  for (int64_t i : at) {
    const double orig = flat[i].item<double>();
    auto at_offset = [&](double d) {
      flat[i].fill_(orig + d);
      return loss().item<double>();
    };
    const double num =
        (8 * (at_offset(h) - at_offset(-h)) - (at_offset(2 * h) - at_offset(-2 * h))) / (12 * h);
    flat[i].fill_(orig);
    const double a = analytic[i].item<double>();
    const double rel = std::abs(a - num) / std::max({std::abs(a), std::abs(num), floor});
    err.max_rel = std::max(err.max_rel, rel);
    err.max_abs_analytic = std::max(err.max_abs_analytic, std::abs(a));
  }
  return err;
}

// Every flat index of a tensor with n entries.
inline std::vector<int64_t> all_indices(int64_t n) {
  std::vector<int64_t> v(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) v[static_cast<size_t>(i)] = i;
  return v;
}

}  // namespace testing_util
}  // namespace relnav
