// Policy throughput on the 2D task with 0-75 distractors: training samples/s
// (forward + backward + Adam step), inference samples/s, and HGT forward +
// backward time against graph size. BM_Train3D / BM_Infer3D: the same on 3D
// observations (64 x 64 RGB-D, 4 distractors, graphs grown over a few steps)
// with the default image encoder (cnn:0) and the benchmark's 64-px one
// (cnn:1, widths 16,32,64, one block per stage, 2 x 2 grid), on every core
// (threads:0) or, at a shard's batch sizes, on one (threads:1).
//   build/bench/bench_policy
#include <benchmark/benchmark.h>

#include <memory>
#include <thread>

#include "policy/checkpoint.h"
#include "policy/hgt.h"
#include "policy/trainer.h"
#include "sim/task2d/env_2d.h"
#include "sim/task3d/env_3d.h"

namespace relnav {
namespace {

const std::vector<std::string> kModels = {"rgb", "rgb_sg", "rgb_sg_td", "rgb_sg_ln", "sg", "sg_td", "sg_ln"};

std::vector<Observation> observations(int n, int min_d, int max_d) {
  Env2DConfig cfg;
  cfg.min_distractors = min_d;
  cfg.max_distractors = max_d;
  Env2D env(cfg);
  std::vector<Observation> out;
  for (int i = 0; i < n; ++i) out.push_back(env.reset(static_cast<uint64_t>(i)));
  return out;
}

std::vector<const Observation*> pointers(const std::vector<Observation>& obs) {
  std::vector<const Observation*> p;
  for (const auto& o : obs) p.push_back(&o);
  return p;
}

PolicyModel model_named(const std::string& name) {
  TrainConfig cfg;
  cfg.model = name;
  return build_model(cfg);
}

// The model named by range(0) and a batch of range(1) observations.
struct ModelCase {
  explicit ModelCase(const benchmark::State& state)
      : name(kModels[static_cast<size_t>(state.range(0))]),
        batch(static_cast<int>(state.range(1))),
        obs(observations(batch, 0, 75)),
        ptrs(pointers(obs)),
        model(model_named(name)) {
    set_torch_threads(0);
  }
  void report(benchmark::State& state) const {
    state.SetLabel(name);
    state.counters["samples/s"] =
        benchmark::Counter(static_cast<double>(state.iterations()) * batch, benchmark::Counter::kIsRate);
  }
  std::string name;
  int batch;
  std::vector<Observation> obs;
  std::vector<const Observation*> ptrs;
  PolicyModel model;
};

// Forward + backward + Adam step over the case's batch; Case is ModelCase or ModelCase3D.
template <class Case>
void BM_TrainCase(benchmark::State& state) {
  Case c(state);
  torch::optim::Adam opt(c.model->parameters(), torch::optim::AdamOptions(1e-4));
  for (auto _ : state) {
    const PolicyOutput out = c.model->forward(c.model->make_input(c.ptrs));
    const auto loss = out.logits.logsumexp(-1).mean() + out.value.pow(2).mean();
    opt.zero_grad();
    loss.backward();
    opt.step();
  }
  c.report(state);
}

template <class Case>
void BM_InferCase(benchmark::State& state) {
  Case c(state);
  c.model->eval();
  torch::NoGradGuard ng;
  for (auto _ : state) benchmark::DoNotOptimize(c.model->forward(c.model->make_input(c.ptrs)).logits.data_ptr());
  c.report(state);
}

void BM_Train(benchmark::State& state) { BM_TrainCase<ModelCase>(state); }
void BM_Infer(benchmark::State& state) { BM_InferCase<ModelCase>(state); }

void model_args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"model", "batch"});
  for (int m = 0; m < static_cast<int>(kModels.size()); ++m)
    for (int batch : {32, 128}) b->Args({m, batch});
  b->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
}
BENCHMARK(BM_Train)->Apply(model_args);
BENCHMARK(BM_Infer)->Apply(model_args);

const std::vector<std::string> kModels3D = {"sg_td", "rgbd", "rgbd_sg_td"};

// Observations as a 3D rollout sees them: each episode a few steps in, so the
// graphs hold what the agent has seen so far.
std::vector<Observation> observations_3d(int n) {
  Env3DConfig cfg;
  cfg.scene.width = cfg.scene.height = 64;
  cfg.scene.num_distractors = 4;
  Env3D env(cfg);
  std::vector<Observation> out;
  for (int i = 0; i < n; ++i) {
    env.reset(static_cast<uint64_t>(i));
    for (int k = 0; k < i % 4; ++k) env.step(kActTurnLeft);
    out.push_back(env.observation());
  }
  return out;
}

struct ModelCase3D {
  explicit ModelCase3D(const benchmark::State& state)
      : name(kModels3D[static_cast<size_t>(state.range(0))]),
        compact(state.range(1) != 0),
        batch(static_cast<int>(state.range(2))),
        obs(observations_3d(batch)),
        ptrs(pointers(obs)) {
    const int threads = static_cast<int>(state.range(3));
    TrainConfig cfg;
    cfg.task.kind = TaskKind::k3D;
    cfg.task.width = cfg.task.height = 64;
    cfg.model = name;
    if (compact) {
      cfg.net.resnet.widths = {16, 32, 64};
      cfg.net.resnet.blocks_per_stage = 1;
      cfg.net.resnet.pool_grid = 2;
    }
    model = build_model(cfg);
    set_torch_threads(threads);
  }
  void report(benchmark::State& state) const {
    state.SetLabel(name + (compact ? " (64-px cnn)" : ""));
    state.counters["samples/s"] =
        benchmark::Counter(static_cast<double>(state.iterations()) * batch, benchmark::Counter::kIsRate);
  }
  std::string name;
  bool compact;
  int batch;
  std::vector<Observation> obs;
  std::vector<const Observation*> ptrs;
  PolicyModel model{nullptr};
};

void BM_Train3D(benchmark::State& state) { BM_TrainCase<ModelCase3D>(state); }
void BM_Infer3D(benchmark::State& state) { BM_InferCase<ModelCase3D>(state); }

void model_args_3d(benchmark::internal::Benchmark* b) {
  b->ArgNames({"model", "cnn", "batch", "threads"});
  for (int m = 0; m < static_cast<int>(kModels3D.size()); ++m)
    for (int compact : {0, 1}) {
      if (m == 0 && compact) continue;  // sg_td has no image encoder
      for (int batch : {16, 128}) b->Args({m, compact, batch, 0});
      // What one of the 3D defaults' two shards runs: half a minibatch (64)
      // or half the rollout's 16 envs (8), on one thread.
      for (int batch : {8, 64}) b->Args({m, compact, batch, 1});
    }
  b->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
}
BENCHMARK(BM_Train3D)->Apply(model_args_3d);
BENCHMARK(BM_Infer3D)->Apply(model_args_3d);

// One graph of `nodes` nodes (room, 2 planes, 2 circles, distractors), in a
// batch of `graphs` copies, through the 3-layer HGT of the default model.
void BM_HGT(benchmark::State& state) {
  set_torch_threads(0);
  const int nodes = static_cast<int>(state.range(0)), graphs = static_cast<int>(state.range(1));
  const auto one = observations(1, nodes - 5, nodes - 5);
  std::vector<const Observation*> ptrs(static_cast<size_t>(graphs), &one[0]);
  TrainConfig cfg;
  cfg.model = "sg";
  const ModelConfig net = build_model(cfg)->config();
  NodeEmbedding embed(net.vocab_size, net.node_dim, kNumNodeTypes);
  HGTEncoder gnn(net.node_dim, net.gnn_hidden, net.gnn_layers, kNumNodeTypes, 2 * kNumEdgeTypes, net.gnn_heads);
  InputOptions io;
  io.rgb = false;
  const PolicyInput in = make_policy_input(ptrs, io);
  const EdgeSet edges = add_reverse_edges(in.graphs.edge_index, in.graphs.edge_type, kNumEdgeTypes);
  const HGTGraph g = HGTGraph::make(in.graphs.node_type, edges.edge_index, edges.edge_type, kNumNodeTypes,
                                    2 * kNumEdgeTypes);
  for (auto _ : state) {
    const auto h = gnn->forward(embed(in.graphs.category, in.graphs.node_type, in.graphs.features), g);
    h.sum().backward();
  }
  state.counters["edges/graph"] = static_cast<double>(one[0].graph.num_edges());
  state.counters["graphs/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * graphs, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_HGT)
    ->ArgNames({"nodes", "graphs"})
    ->ArgsProduct({{10, 40, 80}, {1, 32}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace relnav

BENCHMARK_MAIN();
