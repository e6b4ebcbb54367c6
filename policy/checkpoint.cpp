#include "policy/checkpoint.h"

#include <cstring>
#include <sstream>
#include <stdexcept>

#include "sim/task2d/env_2d.h"
#include "sim/io/file_io.h"

namespace relnav {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "relnav-checkpoint-1";

torch::Tensor text_tensor(const std::string& s) {
  auto t = torch::empty({static_cast<int64_t>(s.size())}, torch::kUInt8);
  std::memcpy(t.data_ptr<uint8_t>(), s.data(), s.size());
  return t;
}
std::string tensor_text(const torch::Tensor& t) {
  const auto c = t.contiguous();
  return std::string(reinterpret_cast<const char*>(c.data_ptr<uint8_t>()), static_cast<size_t>(c.numel()));
}

json meta_to_json(const CheckpointMeta& m) {
  return {{"format", kFormat},
          {"config", config_to_json(m.config)},
          {"counters",
           {{"env_steps", m.counters.env_steps},
            {"updates", m.counters.updates},
            {"episodes", m.counters.episodes},
            {"wall_seconds", m.counters.wall_seconds}}},
          {"extra", m.extra}};
}

CheckpointMeta meta_from_json(const json& j, const fs::path& path) {
  if (!j.is_object() || j.value("format", "") != kFormat)
    throw std::runtime_error("checkpoint " + path.string() + ": not a relnav checkpoint (format " +
                             (j.is_object() ? j.value("format", "?") : "?") + ")");
  CheckpointMeta m;
  try {
    apply_json(&m.config, j.at("config"));
    const json& c = j.at("counters");
    m.counters.env_steps = c.at("env_steps");
    m.counters.updates = c.at("updates");
    m.counters.episodes = c.at("episodes");
    m.counters.wall_seconds = c.at("wall_seconds");
    m.extra = j.value("extra", json::object());
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint " + path.string() + ": bad metadata: " + e.what());
  }
  return m;
}

// LibTorch messages run to many lines with a C++ backtrace; keep the first.
std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

torch::serialize::InputArchive open_archive(const fs::path& path) {
  if (!fs::is_regular_file(path)) throw std::runtime_error("checkpoint " + path.string() + ": no such file");
  torch::serialize::InputArchive ar;
  try {
    ar.load_from(path.string());
  } catch (const c10::Error& e) {
    throw std::runtime_error("checkpoint " + path.string() + ": unreadable or corrupt (" +
                             first_line(e.what_without_backtrace()) + ")");
  }
  return ar;
}

CheckpointMeta read_meta(torch::serialize::InputArchive& ar, const fs::path& path) {
  torch::Tensor t;
  try {
    ar.read("relnav_meta", t);
  } catch (const c10::Error&) {
    throw std::runtime_error("checkpoint " + path.string() + ": not a relnav checkpoint (no metadata)");
  }
  json j;
  try {
    j = json::parse(tensor_text(t));
  } catch (const json::exception& e) {
    throw std::runtime_error("checkpoint " + path.string() + ": corrupt metadata");
  }
  return meta_from_json(j, path);
}

}  // namespace

PolicyModel build_model(const TrainConfig& cfg) { return PolicyModel(cfg.model, cfg.filled_net()); }

void save_checkpoint(const fs::path& path, PolicyModel& model, torch::optim::Optimizer* opt,
                     const torch::Tensor& generator_state, const CheckpointMeta& meta) {
  torch::serialize::OutputArchive ar;
  model->save(ar);
  if (opt) {
    torch::serialize::OutputArchive opt_ar;
    opt->save(opt_ar);
    ar.write("relnav_optimizer", opt_ar);
  }
  if (generator_state.defined()) ar.write("relnav_generator", generator_state);
  ar.write("relnav_meta", text_tensor(meta_to_json(meta).dump()));
  // Serialised in memory, then written by write_file_atomic: when LibTorch's
  // own file writer fails (a full disk) it throws through miniz's C code,
  // which ends the process instead of reaching any catch.
  std::ostringstream bytes;
  try {
    ar.save_to(bytes);
  } catch (const c10::Error& e) {
    throw std::runtime_error("cannot write checkpoint " + path.string() + ": " +
                             first_line(e.what_without_backtrace()));
  }
  write_file_atomic(path, bytes.str());  // "cannot write PATH: <reason>"
}

CheckpointMeta read_checkpoint_meta(const fs::path& path) {
  auto ar = open_archive(path);
  return read_meta(ar, path);
}

LoadedCheckpoint load_checkpoint(const fs::path& path) {
  auto ar = open_archive(path);
  LoadedCheckpoint out;
  out.meta = read_meta(ar, path);
  try {
    out.meta.config.validate();
    out.model = build_model(out.meta.config);
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint " + path.string() + ": " + e.what());
  }
  try {
    out.model->load(ar);
  } catch (const c10::Error& e) {
    throw std::runtime_error("checkpoint " + path.string() + ": weights do not match model '" +
                             out.meta.config.model + "' (" + first_line(e.what_without_backtrace()) + ")");
  }
  try {
    ar.read("relnav_generator", out.generator_state);
  } catch (const c10::Error&) {
    out.generator_state = torch::Tensor();
  }
  return out;
}

void load_optimizer_state(const fs::path& path, torch::optim::Optimizer* opt) {
  auto ar = open_archive(path);
  torch::serialize::InputArchive opt_ar;
  try {
    ar.read("relnav_optimizer", opt_ar);
    opt->load(opt_ar);
  } catch (const c10::Error& e) {
    throw std::runtime_error("checkpoint " + path.string() + ": optimiser state missing or mismatched (" +
                             first_line(e.what_without_backtrace()) + ")");
  }
}

}  // namespace relnav
