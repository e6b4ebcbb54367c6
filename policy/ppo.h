// The maths of PPO, after CleanRL's ppo.py: generalised advantage estimation
// and the clipped surrogate loss, as pure functions so that tests can check
// them against hand-computed values.
#pragma once

#include <torch/torch.h>

namespace relnav {

struct PpoHyper {
  double gamma = 0.99;
  double gae_lambda = 0.95;
  double clip_coef = 0.2;
  bool clip_vloss = true;
  bool norm_adv = true;
  double ent_coef = 0.01;
  double vf_coef = 0.5;
  double max_grad_norm = 0.5;
};

// rewards, values, dones: [T, N]; dones[t] = 1 when the episode ended at step t
// (so s_{t+1} belongs to a new episode); next_value: [N], V(s_T).
// Returns advantages [T, N]; returns are advantages + values.
torch::Tensor compute_gae(const torch::Tensor& rewards, const torch::Tensor& values,
                          const torch::Tensor& dones, const torch::Tensor& next_value, double gamma,
                          double gae_lambda);

struct PpoLoss {
  torch::Tensor loss;      // pg_loss - ent_coef * entropy + vf_coef * v_loss
  torch::Tensor pg_loss;
  torch::Tensor v_loss;
  torch::Tensor entropy;   // mean
  torch::Tensor approx_kl; // mean((ratio - 1) - log ratio)
  torch::Tensor clipfrac;  // fraction of |ratio - 1| > clip_coef
};

// All inputs [B]. Advantages are normalised inside when h.norm_adv (mean 0,
// unbiased std 1, as torch.std does).
PpoLoss ppo_loss(const torch::Tensor& new_logprob, const torch::Tensor& old_logprob,
                 const torch::Tensor& advantages, const torch::Tensor& new_value,
                 const torch::Tensor& old_value, const torch::Tensor& returns,
                 const torch::Tensor& entropy, const PpoHyper& h);

}  // namespace relnav
