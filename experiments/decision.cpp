#include "experiments/decision.h"

namespace relnav::experiments {

Decision model_decision(PolicyModel& model, const Observation& obs, torch::Tensor* memory, bool advance) {
  torch::NoGradGuard ng;
  PolicyInput in = model->make_input({&obs});
  in.memory = *memory;
  const PolicyOutput po = model->forward(in);
  if (advance) *memory = po.memory;
  const torch::Tensor p = torch::softmax(po.logits, -1)[0].contiguous();
  Decision d;
  d.probs.assign(p.data_ptr<float>(), p.data_ptr<float>() + p.numel());
  d.action = static_cast<int>(po.logits.argmax(-1).item<int64_t>());
  if (po.node_weights.defined()) {
    const torch::Tensor w = po.node_weights.contiguous();
    d.node_weights.assign(w.data_ptr<float>(), w.data_ptr<float>() + w.numel());
  }
  return d;
}

int sampled_action(const std::vector<float>& probs, Rng& rng) {
  double total = 0;
  for (float p : probs) total += p;
  double u = rng.uniform() * total;
  for (size_t a = 0; a + 1 < probs.size(); ++a) {
    u -= probs[a];
    if (u < 0) return static_cast<int>(a);
  }
  return static_cast<int>(probs.size()) - 1;
}

}  // namespace relnav::experiments
