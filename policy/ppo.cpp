#include "policy/ppo.h"

namespace relnav {

torch::Tensor compute_gae(const torch::Tensor& rewards, const torch::Tensor& values,
                          const torch::Tensor& dones, const torch::Tensor& next_value, double gamma,
                          double gae_lambda) {
  TORCH_CHECK(rewards.dim() == 2 && rewards.sizes() == values.sizes() && rewards.sizes() == dones.sizes(),
              "compute_gae: rewards, values and dones must all be [T, N]");
  TORCH_CHECK(next_value.dim() == 1 && next_value.size(0) == rewards.size(1),
              "compute_gae: next_value must be [N]");
  const int64_t T = rewards.size(0);
  auto adv = torch::zeros_like(rewards);
  auto last = torch::zeros_like(next_value);
  for (int64_t t = T - 1; t >= 0; --t) {
    const auto nonterminal = 1.0 - dones[t];
    const auto next_v = t == T - 1 ? next_value : values[t + 1];
    const auto delta = rewards[t] + gamma * next_v * nonterminal - values[t];
    last = delta + gamma * gae_lambda * nonterminal * last;
    adv[t] = last;
  }
  return adv;
}

PpoLoss ppo_loss(const torch::Tensor& new_logprob, const torch::Tensor& old_logprob,
                 const torch::Tensor& advantages, const torch::Tensor& new_value,
                 const torch::Tensor& old_value, const torch::Tensor& returns,
                 const torch::Tensor& entropy, const PpoHyper& h) {
  PpoLoss out;
  const auto logratio = new_logprob - old_logprob;
  const auto ratio = logratio.exp();
  {
    torch::NoGradGuard ng;
    out.approx_kl = ((ratio - 1) - logratio).mean();
    out.clipfrac = ((ratio - 1.0).abs() > h.clip_coef).to(torch::kFloat32).mean();
  }
  auto adv = advantages;
  if (h.norm_adv) adv = (adv - adv.mean()) / (adv.std() + 1e-8);
  const auto pg1 = -adv * ratio;
  const auto pg2 = -adv * torch::clamp(ratio, 1.0 - h.clip_coef, 1.0 + h.clip_coef);
  out.pg_loss = torch::max(pg1, pg2).mean();
  if (h.clip_vloss) {
    const auto unclipped = (new_value - returns).pow(2);
    const auto clipped_v = old_value + torch::clamp(new_value - old_value, -h.clip_coef, h.clip_coef);
    const auto clipped = (clipped_v - returns).pow(2);
    out.v_loss = 0.5 * torch::max(unclipped, clipped).mean();
  } else {
    out.v_loss = 0.5 * (new_value - returns).pow(2).mean();
  }
  out.entropy = entropy.mean();
  out.loss = out.pg_loss - h.ent_coef * out.entropy + h.vf_coef * out.v_loss;
  return out;
}

}  // namespace relnav
