#include "policy/checkpoint.h"

#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "sim/task2d/env_2d.h"
#include "sim/base/json_strict.h"
#include "sim/base/file_io.h"

namespace relnav {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Format 2 adds "digest" to the metadata and keeps the optimiser state as
// its serialised bytes, so that the digest covers them; format 1 (the earlier
// format, bench/results/README.md "Format history") is still read, without
// the check.
constexpr const char* kFormat = "relnav-checkpoint-2";
constexpr const char* kFormatV1 = "relnav-checkpoint-1";

// FNV-1a over everything a checkpoint restores: the metadata without its
// digest, each weight's name, type, shape and bytes, the optimiser bytes and
// the generator state. A flipped bit anywhere in them changes it.
class Digest {
 public:
  void add(const void* data, size_t n) {
    const auto* b = static_cast<const uint8_t*>(data);
    for (size_t i = 0; i < n; ++i) h_ = (h_ ^ b[i]) * 1099511628211ull;
  }
  void add(const std::string& s) { add(s.data(), s.size() + 1); }
  void add(const torch::Tensor& t) {
    const torch::Tensor c = t.contiguous();
    add(std::string(c.dtype().name()));
    for (int64_t d : c.sizes()) add(&d, sizeof d);
    add(c.data_ptr(), c.nbytes());
  }
  std::string hex() const {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h_));
    return buf;
  }

 private:
  uint64_t h_ = 1469598103934665603ull;
};

std::string payload_digest(const json& meta_without_digest, PolicyModel& model, const std::string& optimizer_bytes,
                           const torch::Tensor& generator_state) {
  Digest d;
  d.add(meta_without_digest.dump());
  for (const auto& p : model->named_parameters()) {
    d.add(p.key());
    d.add(p.value());
  }
  for (const auto& b : model->named_buffers()) {
    d.add(b.key());
    d.add(b.value());
  }
  d.add(optimizer_bytes);
  if (generator_state.defined()) d.add(generator_state);
  return d.hex();
}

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
  if (!j.is_object() || (j.value("format", "") != kFormat && j.value("format", "") != kFormatV1))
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
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint " + path.string() + ": unreadable or corrupt (" + first_line(e.what()) + ")");
  }
  return ar;
}

json read_meta_json(torch::serialize::InputArchive& ar, const fs::path& path) {
  torch::Tensor t;
  try {
    ar.read("relnav_meta", t);
  } catch (const std::exception&) {
    throw std::runtime_error("checkpoint " + path.string() + ": not a relnav checkpoint (no metadata)");
  }
  json j;
  try {
    j = parse_json_strict(tensor_text(t));
  } catch (const std::invalid_argument&) {
    throw std::runtime_error("checkpoint " + path.string() + ": corrupt metadata");
  }
  return j;
}

CheckpointMeta read_meta(torch::serialize::InputArchive& ar, const fs::path& path) {
  return meta_from_json(read_meta_json(ar, path), path);
}

// The optimiser's serialised state: format 2 keeps it as bytes, format 1 as a
// nested archive. Empty where the checkpoint has none.
std::string optimizer_bytes(torch::serialize::InputArchive& ar) {
  torch::Tensor t;
  try {
    ar.read("relnav_optimizer_bytes", t);
  } catch (const std::exception&) {
    return "";
  }
  return tensor_text(t);
}

}  // namespace

std::string non_finite_weight(PolicyModel& model) {
  for (const auto& p : model->named_parameters())
    if (!torch::isfinite(p.value()).all().item<bool>()) return p.key();
  return "";
}

PolicyModel build_model(const TrainConfig& cfg) {
  PolicyModel model(cfg.model, cfg.filled_net());
  int64_t n = 0;
  for (const auto& p : model->parameters()) n += p.numel();
  if (n > kMaxModelParameters)
    throw std::invalid_argument("model " + cfg.model + " has " + std::to_string(n) + " parameters, over the budget of " +
                                std::to_string(kMaxModelParameters) + " (lower its widths: cnn_out, gnn_hidden, ...)");
  return model;
}

void save_checkpoint(const fs::path& path, PolicyModel& model, torch::optim::Optimizer* opt,
                     const torch::Tensor& generator_state, const CheckpointMeta& meta) {
  torch::serialize::OutputArchive ar;
  model->save(ar);
  std::string opt_bytes;
  if (opt) {
    torch::serialize::OutputArchive opt_ar;
    opt->save(opt_ar);
    std::ostringstream os;
    opt_ar.save_to(os);
    opt_bytes = os.str();
    ar.write("relnav_optimizer_bytes", text_tensor(opt_bytes));
  }
  if (generator_state.defined()) ar.write("relnav_generator", generator_state);
  json j = meta_to_json(meta);
  j["digest"] = payload_digest(j, model, opt_bytes, generator_state);
  ar.write("relnav_meta", text_tensor(j.dump()));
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
  json j = read_meta_json(ar, path);
  out.meta = meta_from_json(j, path);
  try {
    out.meta.config.validate();
    out.model = build_model(out.meta.config);
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint " + path.string() + ": " + e.what());
  }
  try {
    out.model->load(ar);
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint " + path.string() + ": weights do not match model '" +
                             out.meta.config.model + "' (" + first_line(e.what()) + ")");
  }
  try {
    ar.read("relnav_generator", out.generator_state);
  } catch (const std::exception&) {
    out.generator_state = torch::Tensor();
  }
  if (j.value("format", "") == kFormat) {
    const std::string want = j.value("digest", "");
    j.erase("digest");
    std::string got;
    try {
      got = payload_digest(j, out.model, optimizer_bytes(ar), out.generator_state);
    } catch (const std::exception& e) {
      throw std::runtime_error("checkpoint " + path.string() + ": unreadable or corrupt (" + first_line(e.what()) + ")");
    }
    if (got != want)
      throw std::runtime_error("checkpoint " + path.string() + ": corrupt (its contents do not match the digest " +
                               "recorded when it was written)");
  }
  if (const std::string bad = non_finite_weight(out.model); !bad.empty())
    throw std::runtime_error("checkpoint " + path.string() + ": weight " + bad + " holds NaN or infinity");
  return out;
}

void load_optimizer_state(const fs::path& path, torch::optim::Optimizer* opt) {
  auto ar = open_archive(path);
  torch::serialize::InputArchive opt_ar;
  try {
    const std::string bytes = optimizer_bytes(ar);
    if (bytes.empty()) {
      ar.read("relnav_optimizer", opt_ar);  // format 1
    } else {
      std::istringstream is(bytes);
      opt_ar.load_from(is);
    }
    opt->load(opt_ar);
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint " + path.string() + ": optimiser state missing or mismatched (" +
                             first_line(e.what()) + ")");
  }
}

}  // namespace relnav
