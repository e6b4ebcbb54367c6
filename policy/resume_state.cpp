#include "policy/resume_state.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace relnav {

namespace fs = std::filesystem;

void SuccessWindow::add(bool success, float spl) {
  wins_.push_back(success);
  hits_ += success;
  spl_.push_back(spl);
  if (static_cast<int>(wins_.size()) > capacity_) {
    hits_ -= wins_.front();
    wins_.pop_front();
  }
  if (static_cast<int>(spl_.size()) > capacity_) spl_.pop_front();
}

double SuccessWindow::spl_sum() const {
  double sum = 0;
  for (float v : spl_) sum += v;
  return sum;
}

nlohmann::json SuccessWindow::to_json() const {
  std::string w;
  for (bool b : wins_) w += b ? '1' : '0';
  return {{"window", w}, {"window_spl", std::vector<float>(spl_.begin(), spl_.end())}};
}

void SuccessWindow::restore(const nlohmann::json& state) {
  for (char c : state.at("window").get<std::string>()) {
    wins_.push_back(c == '1');
    hits_ += c == '1';
  }
  if (state.contains("window_spl"))
    for (float v : state.at("window_spl").get<std::vector<float>>()) spl_.push_back(v);
}

nlohmann::json env_state_to_json(const BatchedEnvState& st) {
  nlohmann::json j = {{"rng", st.rng}, {"episode_seed", st.episode_seed}, {"episode_actions", st.episode_actions}};
  // Seed runs matter only where scenes are shared (a run of one seed is over).
  const bool shared =
      std::any_of(st.scene_runs.begin(), st.scene_runs.end(), [](const auto& r) { return r.size() > 1; });
  if (shared) j["scene_runs"] = st.scene_runs, j["next_run"] = st.next_run;
  return j;
}

BatchedEnvState env_state_from_json(const nlohmann::json& j) {
  BatchedEnvState st;
  st.rng = j.at("rng").get<std::vector<std::array<uint64_t, 4>>>();
  st.episode_seed = j.at("episode_seed").get<std::vector<uint64_t>>();
  // Older checkpoints restart their episodes in flight.
  if (j.contains("episode_actions")) st.episode_actions = j.at("episode_actions").get<std::vector<std::vector<int>>>();
  if (j.contains("scene_runs")) {
    st.scene_runs = j.at("scene_runs").get<std::vector<std::vector<uint64_t>>>();
    st.next_run = j.at("next_run").get<std::vector<int>>();
  }
  return st;
}

nlohmann::json tensor_bits(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous();
  std::vector<uint32_t> bits(static_cast<size_t>(c.numel()));
  std::memcpy(bits.data(), c.data_ptr<float>(), bits.size() * sizeof(float));
  return {{"shape", c.sizes().vec()}, {"bits", bits}};
}

torch::Tensor tensor_from_bits(const nlohmann::json& j) {
  const auto bits = j.at("bits").get<std::vector<uint32_t>>();
  torch::Tensor t = torch::empty(j.at("shape").get<std::vector<int64_t>>());
  if (static_cast<size_t>(t.numel()) != bits.size()) throw std::runtime_error("recurrent state of the wrong size");
  std::memcpy(t.data_ptr<float>(), bits.data(), bits.size() * sizeof(float));
  return t;
}

bool same_run_config(const TrainConfig& a, const TrainConfig& b) {
  nlohmann::json ja = config_to_json(a), jb = config_to_json(b);
  ja.erase("threads");
  jb.erase("threads");
  return ja == jb;
}

std::string metrics_rows_upto(const fs::path& path, const std::string& header, int64_t last) {
  std::ifstream in(path);
  std::string out = header, line;
  std::getline(in, line);  // the old header
  while (std::getline(in, line)) {
    const size_t comma = line.find(',');
    if (comma == std::string::npos) break;
    int64_t update = 0;
    try {
      update = std::stoll(line.substr(0, comma));
    } catch (const std::exception&) {
      break;
    }
    if (update > last) break;
    out += line + "\n";
  }
  return out;
}

}  // namespace relnav
