// What checkpoint.pt holds besides the weights, Adam and the sampling
// generator, so that a stopped run resumes as if never stopped: each env's RNG
// and episode in flight, the training-success window and the recurrent state
// (docs/file-formats.md, "checkpoint.pt").
#pragma once

#include <deque>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "policy/train_config.h"
#include "sim/env/batched_env.h"

namespace relnav {

// The last `capacity` training episodes' success and SPL.
class SuccessWindow {
 public:
  explicit SuccessWindow(int capacity) : capacity_(capacity) {}
  void add(bool success, float spl);
  int hits() const { return hits_; }
  int size() const { return static_cast<int>(wins_.size()); }
  double success_rate() const { return wins_.empty() ? 0.0 : static_cast<double>(hits_) / wins_.size(); }
  double spl_sum() const;
  int spl_size() const { return static_cast<int>(spl_.size()); }
  nlohmann::json to_json() const;  // {"window": "0110...", "window_spl": [...]}
  // From a worker's saved state; a state from before the SPL column has no
  // SPL window, which then refills.
  void restore(const nlohmann::json& state);

 private:
  int capacity_;
  std::deque<bool> wins_;
  std::deque<float> spl_;
  int hits_ = 0;
};

nlohmann::json env_state_to_json(const BatchedEnvState& st);
BatchedEnvState env_state_from_json(const nlohmann::json& j);

// A float tensor's values as their bit patterns: JSON keeps them exactly.
nlohmann::json tensor_bits(const torch::Tensor& t);
torch::Tensor tensor_from_bits(const nlohmann::json& j);

// A resumed run must be the same run: every key but the thread count agrees.
bool same_run_config(const TrainConfig& a, const TrainConfig& b);

// metrics.csv cut back to `header` and the rows of updates 1..last (a stopped
// run may have logged a row or two past its last checkpoint).
std::string metrics_rows_upto(const std::filesystem::path& path, const std::string& header, int64_t last);

}  // namespace relnav
