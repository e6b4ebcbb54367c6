#include "policy/model.h"

#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sim/base/printable.h"

namespace relnav {

namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

std::string joined_names() {
  std::string s;
  for (const std::string& n : model_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) parts.push_back(cur);
  if (!s.empty() && s.back() == sep) parts.emplace_back();  // "rgb_" must not parse
  return parts;
}

// Rows of an int64 column must lie in [0, size).
void require_ids(const torch::Tensor& col, int64_t size, const char* what) {
  if (col.numel() == 0) return;
  const int64_t lo = col.min().item<int64_t>(), hi = col.max().item<int64_t>();
  require(lo >= 0 && hi < size, std::string("PolicyModel: goal ") + what + " id " +
                                    std::to_string(lo < 0 ? lo : hi) + " outside [0, " +
                                    std::to_string(size) + ")");
}

torch::nn::Sequential mlp(int64_t in, int64_t hidden, int64_t out, double last_scale) {
  torch::nn::Sequential s(torch::nn::Linear(in, hidden), torch::nn::ReLU(),
                          torch::nn::Linear(hidden, out));
  torch::NoGradGuard no_grad;
  auto last = s->ptr<torch::nn::LinearImpl>(2);
  last->weight.mul_(last_scale);
  last->bias.zero_();
  return s;
}

}  // namespace

const std::vector<std::string>& model_names() {
  static const std::vector<std::string> names = {"rgb",     "rgb_sg",     "rgb_sg_td", "rgb_sg_ln",
                                                 "sg",      "sg_td",      "sg_ln",     "rgbd",
                                                 "rgbd_sg", "rgbd_sg_td", "rgbd_sg_ln"};
  return names;
}

bool parse_model_name(const std::string& name, ModelSpec* out) {
  // Grammar: (rgb | rgbd) [_sg [_td | _ln]]  |  sg [_td | _ln]
  const std::vector<std::string> parts = split(name, '_');
  if (parts.empty()) return false;
  ModelSpec s;
  s.name = name;
  size_t i = 0;
  if (parts[0] == "rgb" || parts[0] == "rgbd") {
    s.rgb = true;
    s.depth = parts[0] == "rgbd";
    i = 1;
  }
  if (i < parts.size()) {
    if (parts[i] != "sg") return false;
    s.graph = true;
    s.pooling = GraphPooling::kMean;
    ++i;
    if (i < parts.size()) {
      if (parts[i] == "td")
        s.pooling = GraphPooling::kTaskDriven;
      else if (parts[i] == "ln")
        s.pooling = GraphPooling::kLearned;
      else
        return false;
      ++i;
    }
  }
  if (i != parts.size() || (!s.rgb && !s.graph)) return false;
  *out = s;
  return true;
}

ModelSpec model_spec(const std::string& name) {
  ModelSpec s;
  if (!parse_model_name(name, &s))
    throw std::invalid_argument("unknown model '" + printable(name) + "'; valid models: " + joined_names());
  return s;
}

void ModelConfig::validate() const {
  auto positive = [](int v, const char* field) {
    require(v >= 1,
            std::string("ModelConfig: ") + field + " must be >= 1, got " + std::to_string(v));
  };
  resnet.validate();
  require(rgbd_encoder == "separate" || rgbd_encoder == "fused",
          "ModelConfig: unknown rgbd_encoder '" + rgbd_encoder + "' (separate or fused)");
  // Each width and depth bounded, so that even the largest model is built
  // (and its size checked against kMaxModelParameters) in well under a GB.
  auto within = [](int v, const char* field, int hi) {
    require(v >= 1 && v <= hi, std::string("ModelConfig: ") + field + " must be 1.." + std::to_string(hi) +
                                   ", got " + std::to_string(v));
  };
  within(node_dim, "node_dim", 1024);
  within(gnn_hidden, "gnn_hidden", 1024);
  within(gnn_layers, "gnn_layers", 8);
  within(gnn_heads, "gnn_heads", 64);
  within(ln_hidden, "ln_hidden", 1024);
  within(ln_layers, "ln_layers", 8);
  within(ln_heads, "ln_heads", 64);
  within(goal_dim, "goal_dim", 1024);
  within(head_hidden, "head_hidden", 1024);
  positive(vocab_size, "vocab_size");
  positive(num_actions, "num_actions");
  require(doorway_category >= -1 && doorway_category < vocab_size,
          "ModelConfig: doorway_category must be -1 or a category id below vocab_size");
  require(gnn_hidden % gnn_heads == 0, "ModelConfig: gnn_hidden must be divisible by gnn_heads");
  require(ln_hidden % ln_heads == 0, "ModelConfig: ln_hidden must be divisible by ln_heads");
  require(image_height >= 0 && image_width >= 0, "ModelConfig: negative image size");
  require(max_depth > 0.f, "ModelConfig: max_depth must be > 0");
  require(memory == "none" || memory == "gru", "ModelConfig: memory must be none or gru, got '" + memory + "'");
  within(memory_dim, "memory_dim", 4096);
}

ModelConfig model_config_for(const EnvSpec& spec) {
  ModelConfig c;
  c.vocab_size = spec.vocabulary.size();
  c.num_actions = spec.num_actions();
  c.image_height = spec.height;
  c.image_width = spec.width;
  c.has_depth = spec.has_depth;
  c.goal_room = spec.goal_has_room;
  c.doorway_category = spec.vocabulary.id("doorway");
  return c;
}

PolicyInput make_policy_input(const std::vector<const Observation*>& obs,
                              const InputOptions& opts) {
  require(!obs.empty(), "make_policy_input: empty batch");
  const auto b = static_cast<int64_t>(obs.size());
  PolicyInput in;

  if (opts.rgb || opts.depth) {
    const ImageU8& first = obs[0]->rgb;
    for (const Observation* o : obs) {
      require(o->rgb.channels == 3 && !o->rgb.empty(), "make_policy_input: rgb must be H x W x 3");
      require(o->rgb.height == first.height && o->rgb.width == first.width,
              "make_policy_input: images of different sizes in one batch");
    }
  }
  if (opts.rgb) {
    const int64_t h = obs[0]->rgb.height, w = obs[0]->rgb.width, hw = h * w;
    in.rgb = torch::empty({b, 3, h, w}, torch::kFloat32);
    std::array<float, 256> lut;  // a table lookup beats a divide per byte
    for (int v = 0; v < 256; ++v) lut[static_cast<size_t>(v)] = static_cast<float>(v) / 255.f;
    float* dst = in.rgb.data_ptr<float>();
    for (int64_t k = 0; k < b; ++k) {
      const uint8_t* src = obs[static_cast<size_t>(k)]->rgb.data.data();
      float* r = dst + k * 3 * hw;
      float* g = r + hw;
      float* bl = g + hw;
      for (int64_t i = 0; i < hw; ++i) {  // one pass: HWC in, three planes out
        r[i] = lut[src[3 * i]];
        g[i] = lut[src[3 * i + 1]];
        bl[i] = lut[src[3 * i + 2]];
      }
    }
  }
  if (opts.depth) {
    const int64_t h = obs[0]->rgb.height, w = obs[0]->rgb.width, hw = h * w;
    in.depth = torch::empty({b, 1, h, w}, torch::kFloat32);
    float* dst = in.depth.data_ptr<float>();
    const float inv = 1.f / opts.max_depth;
    for (int64_t k = 0; k < b; ++k) {
      const ImageF32& d = obs[static_cast<size_t>(k)]->depth;
      require(d.channels == 1 && d.height == h && d.width == w,
              "make_policy_input: depth must be H x W x 1 matching rgb");
      const float* src = d.data.data();
      float* out = dst + k * hw;
      for (int64_t i = 0; i < hw; ++i) {
        const float v = src[i] * inv;
        // Missing readings (NaN, +inf) count as far, like a ray that hit nothing.
        out[i] = v > 0.f ? (v < 1.f ? v : 1.f) : (std::isnan(v) ? 1.f : 0.f);
      }
    }
  }
  if (opts.graph) {
    std::vector<GraphTensors> tensors(obs.size());
    std::vector<const GraphTensors*> ptrs(obs.size());
    for (size_t k = 0; k < obs.size(); ++k) {
      to_tensors(obs[k]->graph, &tensors[k]);
      ptrs[k] = &tensors[k];
    }
    in.graphs = collate_graphs(ptrs);
  }
  const int64_t parts = opts.goal_room ? 4 : 3;
  in.goal = torch::empty({b, parts}, torch::kInt64);
  int64_t* gp = in.goal.data_ptr<int64_t>();
  for (int64_t k = 0; k < b; ++k) {
    const Goal& g = obs[static_cast<size_t>(k)]->goal;
    int64_t* row = gp + parts * k;
    row[0] = static_cast<int64_t>(g.relation);
    row[1] = g.target_category;
    row[2] = g.reference_category;
    if (opts.goal_room) row[3] = g.room_category;
  }
  return in;
}

PolicyModelImpl::PolicyModelImpl(const std::string& name, const ModelConfig& cfg)
    : spec_(model_spec(name)), cfg_(cfg) {
  cfg_.validate();
  require(!spec_.depth || cfg_.has_depth,
          "model '" + name + "' needs depth, which this task does not provide");
  if (spec_.rgb) {
    ResNetConfig rc = cfg_.resnet;
    if (fused_depth()) rc.in_channels = 4;
    rgb_enc_ = register_module("rgb_encoder", ResNetEncoder(rc));
    feature_dim_ += cfg_.resnet.out_dim;
  }
  if (spec_.depth && !fused_depth()) {
    ResNetConfig dc = cfg_.resnet;
    dc.in_channels = 1;
    depth_enc_ = register_module("depth_encoder", ResNetEncoder(dc));
    feature_dim_ += dc.out_dim;
  }
  if (spec_.graph) {
    node_embed_ = register_module("node_embedding", NodeEmbedding(cfg_.vocab_size, cfg_.node_dim));
    gnn_ = register_module("gnn", HGTEncoder(cfg_.node_dim, cfg_.gnn_hidden, cfg_.gnn_layers,
                                             kNumNodeTypes, 2 * kNumEdgeTypes, cfg_.gnn_heads));
    if (spec_.pooling == GraphPooling::kLearned)
      ln_pool_ = register_module(
          "ln_pool",
          LearnedAttentionPool(cfg_.node_dim, cfg_.goal_parts() * cfg_.goal_dim, cfg_.ln_hidden, cfg_.ln_layers,
                               kNumNodeTypes, 2 * kNumEdgeTypes, cfg_.ln_heads));
    feature_dim_ += cfg_.gnn_hidden;
  }
  goal_relation_ =
      register_module("goal_relation", torch::nn::Embedding(kNumEdgeTypes, cfg_.goal_dim));
  goal_target_ =
      register_module("goal_target", torch::nn::Embedding(cfg_.vocab_size, cfg_.goal_dim));
  goal_reference_ =
      register_module("goal_reference", torch::nn::Embedding(cfg_.vocab_size, cfg_.goal_dim));
  if (cfg_.goal_room)
    goal_room_ = register_module("goal_room", torch::nn::Embedding(cfg_.vocab_size, cfg_.goal_dim));
  feature_dim_ += cfg_.goal_parts() * cfg_.goal_dim;
  // Small last actor layer: the initial policy is near uniform, the usual PPO
  // choice (it keeps early updates from committing to an arbitrary action).
  int64_t head_in = feature_dim_;
  if (cfg_.memory == "gru") {
    gru_ = register_module("memory", torch::nn::GRUCell(torch::nn::GRUCellOptions(feature_dim_, cfg_.memory_dim)));
    head_in = cfg_.memory_dim;
  }
  actor_ = register_module("actor", mlp(head_in, cfg_.head_hidden, cfg_.num_actions, 0.01));
  critic_ = register_module("critic", mlp(head_in, cfg_.head_hidden, 1, 1.0));
}

torch::Tensor PolicyModelImpl::initial_memory(int64_t batch) const {
  if (!gru_) return {};
  return torch::zeros({batch, cfg_.memory_dim});
}

InputOptions PolicyModelImpl::input_options() const {
  InputOptions o;
  o.rgb = spec_.rgb;
  o.depth = spec_.depth;
  o.graph = spec_.graph;
  o.max_depth = cfg_.max_depth;
  o.goal_room = cfg_.goal_room;
  return o;
}

torch::Tensor PolicyModelImpl::encode_goal(const torch::Tensor& goal) {
  require_ids(goal.select(1, 0), kNumEdgeTypes, "relation");
  require_ids(goal.select(1, 1), cfg_.vocab_size, "target");
  require_ids(goal.select(1, 2), cfg_.vocab_size, "reference");
  std::vector<torch::Tensor> parts = {goal_relation_(goal.select(1, 0)), goal_target_(goal.select(1, 1)),
                                      goal_reference_(goal.select(1, 2))};
  if (goal_room_) {
    require_ids(goal.select(1, 3), cfg_.vocab_size, "room");
    parts.push_back(goal_room_(goal.select(1, 3)));
  }
  return torch::cat(parts, 1);
}

PolicyOutput PolicyModelImpl::forward(const PolicyInput& in) { return forward_sequence(in, 1, {}); }

PolicyOutput PolicyModelImpl::forward_sequence(const PolicyInput& in, int64_t steps, const torch::Tensor& starts) {
  const int64_t parts = cfg_.goal_parts();
  require(in.goal.defined() && in.goal.dim() == 2 && in.goal.size(1) == parts &&
              in.goal.scalar_type() == torch::kInt64,
          "PolicyModel: goal must be [B, " + std::to_string(parts) + "] int64");
  const int64_t b = in.goal.size(0);
  auto check_image = [&](const torch::Tensor& t, int64_t channels, const char* what) {
    require(t.defined(), std::string("PolicyModel '") + spec_.name + "' needs " + what);
    require(t.dim() == 4 && t.size(0) == b && t.size(1) == channels,
            std::string("PolicyModel: ") + what + " must be [" + std::to_string(b) + ", " +
                std::to_string(channels) + ", H, W]");
    require((cfg_.image_height == 0 || t.size(2) == cfg_.image_height) &&
                (cfg_.image_width == 0 || t.size(3) == cfg_.image_width),
            std::string("PolicyModel: ") + what + " is " + std::to_string(t.size(2)) + "x" +
                std::to_string(t.size(3)) + ", the task's images are " +
                std::to_string(cfg_.image_height) + "x" + std::to_string(cfg_.image_width));
  };

  std::vector<torch::Tensor> feats;
  PolicyOutput out;
  if (spec_.rgb) check_image(in.rgb, 3, "rgb");
  if (spec_.depth) check_image(in.depth, 1, "depth");
  if (fused_depth()) {
    feats.push_back(rgb_enc_(torch::cat({in.rgb, in.depth}, 1)));
  } else {
    if (spec_.rgb) feats.push_back(rgb_enc_(in.rgb));
    if (spec_.depth) feats.push_back(depth_enc_(in.depth));
  }
  const torch::Tensor goal_emb = encode_goal(in.goal);
  if (spec_.graph) {
    const GraphBatch& gb = in.graphs;
    require(gb.batch.defined() && gb.num_graphs == b,
            "PolicyModel: graphs hold " + std::to_string(gb.num_graphs) +
                " graphs for a batch of " + std::to_string(b));
    const EdgeSet edges = add_reverse_edges(gb.edge_index, gb.edge_type, kNumEdgeTypes);
    const HGTGraph g = HGTGraph::make(gb.node_type, edges.edge_index, edges.edge_type,
                                      kNumNodeTypes, 2 * kNumEdgeTypes);
    const torch::Tensor x0 = node_embed_(gb.category, gb.node_type, gb.features);
    const torch::Tensor h = gnn_->forward(x0, g);
    switch (spec_.pooling) {
      case GraphPooling::kMean:
        feats.push_back(mean_pool(h, gb.batch, b));
        break;
      case GraphPooling::kTaskDriven: {
        PoolResult r = task_driven_pool(h, gb.category, gb.batch, b, in.goal, cfg_.doorway_category);
        feats.push_back(r.pooled);
        out.node_weights = r.weights;
        break;
      }
      case GraphPooling::kLearned: {
        PoolResult r = ln_pool_(x0, h, g, gb.batch, b, goal_emb);
        feats.push_back(r.pooled);
        out.node_weights = r.weights;
        break;
      }
      case GraphPooling::kNone:
        break;
    }
  }
  feats.push_back(goal_emb);
  torch::Tensor f = torch::cat(feats, 1);
  if (gru_) {
    require(steps >= 1 && b % steps == 0, "PolicyModel: a batch of " + std::to_string(b) + " is not " +
                                              std::to_string(steps) + " steps of whole envs");
    const int64_t n = b / steps;
    require(in.memory.defined() && in.memory.dim() == 2 && in.memory.size(0) == n &&
                in.memory.size(1) == cfg_.memory_dim,
            "PolicyModel: memory must be [" + std::to_string(n) + ", " + std::to_string(cfg_.memory_dim) + "]");
    require(!starts.defined() || (starts.dim() == 2 && starts.size(0) == steps && starts.size(1) == n),
            "PolicyModel: starts must be [" + std::to_string(steps) + ", " + std::to_string(n) + "]");
    torch::Tensor h = in.memory;
    std::vector<torch::Tensor> hs;
    hs.reserve(static_cast<size_t>(steps));
    for (int64_t t = 0; t < steps; ++t) {
      if (starts.defined()) h = h * (1 - starts[t]).unsqueeze(1);
      h = gru_->forward(f.slice(0, t * n, (t + 1) * n), h);
      hs.push_back(h);
    }
    out.memory = h;
    f = steps == 1 ? h : torch::cat(hs, 0);
  }
  out.logits = actor_->forward(f);
  out.value = critic_->forward(f).squeeze(1);
  return out;
}

}  // namespace relnav
