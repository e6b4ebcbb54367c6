// The actor-critic of the seed report (section 3): ResNet encoders for RGB and
// depth, an HGT over the scene graph with mean / task-driven / learned
// pooling, a goal embedding, and small actor and critic heads.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "policy/graph_batch.h"
#include "policy/hgt.h"
#include "policy/pooling.h"
#include "policy/resnet.h"
#include "sim/env/env.h"

namespace relnav {

enum class GraphPooling { kNone, kMean, kTaskDriven, kLearned };

struct ModelSpec {
  std::string name;
  bool rgb = false;
  bool depth = false;
  bool graph = false;
  GraphPooling pooling = GraphPooling::kNone;  // kNone exactly when !graph
};

// rgb, rgb_sg, rgb_sg_td, rgb_sg_ln, sg, sg_td, sg_ln, rgbd, rgbd_sg,
// rgbd_sg_td, rgbd_sg_ln.
const std::vector<std::string>& model_names();
// Returns false (leaving *out alone) for a name not in model_names().
bool parse_model_name(const std::string& name, ModelSpec* out);
// Throws std::invalid_argument that lists the valid names.
ModelSpec model_spec(const std::string& name);

struct ModelConfig {
  ResNetConfig resnet;  // RGB encoder; depth uses a copy with in_channels = 1
  // RGB-D models: "separate" encoders for RGB and depth, or one "fused"
  // encoder over the 4 channels stacked (half the convolutions). No effect
  // on a model without depth.
  std::string rgbd_encoder = "separate";
  int node_dim = 64;    // node input embedding
  int gnn_hidden = 64;
  int gnn_layers = 3;
  int gnn_heads = 4;
  int ln_hidden = 32;  // learned-attention scorer
  int ln_layers = 1;
  int ln_heads = 2;
  int goal_dim = 16;       // per goal part (relation, target, reference, room)
  int head_hidden = 128;   // actor and critic MLPs
  float max_depth = 10.f;  // metres that map to 1; farther is clipped
  // Recurrent core: "none", or "gru" (a GRU cell over the fused embedding whose
  // state the actor and critic read; docs/training.md, "Memory").
  std::string memory = "none";
  int memory_dim = 128;
  // From the task (model_config_for fills them).
  int vocab_size = 0;
  int num_actions = 0;
  int image_height = 0, image_width = 0;  // 0 = accept any size
  bool has_depth = false;
  bool goal_room = false;  // the goal's fourth part, its room (EnvSpec::goal_has_room)
  int doorway_category = -1;  // task-driven attention keeps these nodes too; -1: the task has none
  int goal_parts() const { return goal_room ? 4 : 3; }
  void validate() const;  // throws std::invalid_argument naming the field
};

ModelConfig model_config_for(const EnvSpec& spec);

struct PolicyInput {
  torch::Tensor rgb;    // [B, 3, H, W] float 0..1, may be undefined
  torch::Tensor depth;  // [B, 1, H, W] float 0..1, or undefined
  GraphBatch graphs;    // num_graphs == B where the model uses graphs
  torch::Tensor goal;   // [B, 3] int64: relation, target, reference; [B, 4] with the room
  // With memory: the recurrent state before this step, [B, memory_dim] (zeros
  // at an episode's start); ignored without.
  torch::Tensor memory;
};

struct PolicyOutput {
  torch::Tensor logits;        // [B, num_actions]
  torch::Tensor value;         // [B]
  torch::Tensor node_weights;  // [N] TD mask or learned attention; undefined otherwise
  torch::Tensor memory;        // with memory: the state after the (last) step; else undefined
};

// Which parts of an observation to convert.
struct InputOptions {
  bool rgb = true;
  bool depth = false;
  bool graph = true;
  float max_depth = 10.f;
  bool goal_room = false;  // the goal's room as a fourth column
};

// rgb: HWC uint8 -> CHW float / 255; depth: metres / max_depth clipped to
// [0, 1], negative -> 0, NaN and +inf (no return) -> 1; graphs: to_tensors +
// collate_graphs; goal: [B, 3], or [B, 4] with the room. Only the parts `opts` asks for are built.
// Throws std::invalid_argument for an empty batch or images of differing sizes.
PolicyInput make_policy_input(const std::vector<const Observation*>& obs, const InputOptions& opts);

class PolicyModelImpl : public torch::nn::Module {
 public:
  // Throws std::invalid_argument for an unknown name (listing the valid
  // ones), a depth model on a task without depth, or a bad config.
  PolicyModelImpl(const std::string& name, const ModelConfig& cfg);
  // One step of a batch of envs (in.memory their states, with memory).
  PolicyOutput forward(const PolicyInput& in);
  // T steps of N envs unrolled (CleanRL's ppo_atari_lstm): the batch is
  // t-major (row t * N + i is env i at step t), in.memory the N states before
  // step 0, and starts [T, N] float marks the steps that begin an episode
  // (the state is zeroed before them). Without memory this is forward().
  // Outputs are t-major too; out.memory is the states after step T - 1.
  PolicyOutput forward_sequence(const PolicyInput& in, int64_t steps, const torch::Tensor& starts);
  bool has_memory() const { return static_cast<bool>(gru_); }
  bool fused_depth() const { return spec_.depth && cfg_.rgbd_encoder == "fused"; }
  // Zero states for `batch` envs ([batch, memory_dim]); undefined without memory.
  torch::Tensor initial_memory(int64_t batch) const;

  const ModelSpec& spec() const { return spec_; }
  const ModelConfig& config() const { return cfg_; }
  InputOptions input_options() const;
  PolicyInput make_input(const std::vector<const Observation*>& obs) const {
    return make_policy_input(obs, input_options());
  }
  int64_t feature_dim() const { return feature_dim_; }

 private:
  torch::Tensor encode_goal(const torch::Tensor& goal);

  ModelSpec spec_;
  ModelConfig cfg_;
  int64_t feature_dim_ = 0;
  ResNetEncoder rgb_enc_{nullptr}, depth_enc_{nullptr};
  NodeEmbedding node_embed_{nullptr};
  HGTEncoder gnn_{nullptr};
  LearnedAttentionPool ln_pool_{nullptr};
  torch::nn::Embedding goal_relation_{nullptr}, goal_target_{nullptr}, goal_reference_{nullptr}, goal_room_{nullptr};
  torch::nn::Sequential actor_{nullptr}, critic_{nullptr};
  torch::nn::GRUCell gru_{nullptr};
};
TORCH_MODULE(PolicyModel);

}  // namespace relnav
