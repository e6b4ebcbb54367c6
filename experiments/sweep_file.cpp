#include "experiments/sweep_file.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "policy/train_config.h"
#include "sim/base/file_io.h"
#include "sim/base/json_strict.h"
#include "sim/base/limits.h"

namespace relnav::experiments {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

[[noreturn]] void bad(const fs::path& file, const std::string& what) {
  throw std::invalid_argument("sweep " + file.string() + ": " + what);
}

// j[key] (or `fallback` when absent) as an integer in lo..hi: a JSON number
// outside int's range would otherwise be truncated.
long long bounded_int(const fs::path& file, const json& j, const std::string& key, long long fallback, long long lo,
                      long long hi, const std::string& where) {
  if (!j.contains(key)) return fallback;
  const json& v = j.at(key);
  const bool whole = v.is_number_integer() || (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>());
  const double d = v.is_number() ? v.get<double>() : 0;
  if (!whole || d < static_cast<double>(lo) || d > static_cast<double>(hi) ||
      (v.is_number_unsigned() && v.get<unsigned long long>() > static_cast<unsigned long long>(hi)))
    bad(file, where + " must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", not " +
                  printable(v.dump()));
  return v.is_number_unsigned() ? static_cast<long long>(v.get<unsigned long long>()) : v.get<long long>();
}

// bounded_int as an int (every bound passed is within int's range).
int bounded(const fs::path& file, const json& j, const std::string& key, int fallback, int lo, int hi,
            const std::string& where) {
  return static_cast<int>(bounded_int(file, j, key, fallback, lo, hi, where));
}

// Merges the keys of `layer` over `base`; both must be objects of config keys.
void merge_into(json* base, const json& layer, const fs::path& file, const std::string& where) {
  if (layer.is_null()) return;
  if (!layer.is_object()) bad(file, where + " must be an object of config keys");
  for (auto it = layer.begin(); it != layer.end(); ++it) (*base)[it.key()] = it.value();
}

// Setting and model names become folder names. Returns what is wrong, or "".
std::string folder_name_problem(const std::string& what, const std::string& s) {
  if (s.empty() || s == "." || s == "..") return what + " name '" + printable(s) + "' is not a folder name";
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      return what + " name '" + printable(s) + "' may hold only letters, digits, '_', '-' and '.'";
  return "";
}

// The file as a JSON object of known top-level fields.
json read_sweep_json(const fs::path& file) {
  json j;
  try {
    j = read_json_file_strict(file);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("sweep ") + e.what());
  }
  if (!j.is_object()) bad(file, "must be a JSON object");
  static const char* known[] = {"name",   "out",      "jobs",   "threads_per_run", "workers_per_run", "slurm",
                                "eval",   "common",   "settings", "models",        "seeds",           "per_model"};
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool ok = false;
    for (const char* k : known) ok |= it.key() == k;
    if (!ok) bad(file, "unknown field '" + it.key() + "'");
  }
  return j;
}

// name, out, jobs, threads_per_run, workers_per_run.
void read_sizes(const fs::path& file, const json& j, const fs::path& out_override, SweepSpec* spec) {
  spec->name = j.value("name", file.stem().string());
  // The name names job scripts and logs: a file name, nothing that leaves out/slurm/.
  if (const std::string why = folder_name_problem("sweep", spec->name); !why.empty())
    bad(file, why + (j.contains("name") ? "" : " (taken from the file's name; give a \"name\")"));
  if (!out_override.empty())
    spec->out = out_override;
  else if (j.contains("out"))
    spec->out = file.parent_path() / j.at("out").get<std::string>();
  else
    bad(file, "no \"out\" folder (give one in the file or with --out)");
  // Paths go into job scripts, where a line break would start a command.
  for (const std::string& path : {spec->out.string(), fs::absolute(file).string()})
    if (has_control_character(path))
      bad(file, "the path '" + printable(path) + "' holds a control character (a line break, tab or NUL)");
  spec->jobs = bounded(file, j, "jobs", 0, 0, kMaxThreads, "jobs (0: one per core)");
  spec->threads_per_run = bounded(file, j, "threads_per_run", 1, 0, kMaxThreads, "threads_per_run (0: all cores)");
  spec->workers_per_run = bounded(file, j, "workers_per_run", 1, 1, kMaxThreads, "workers_per_run");
}

// slurm.<key> into `to` when given: what goes into an #SBATCH line, so no
// spaces, quotes or line breaks (letters, digits and `allowed` only).
void read_slurm_word(const fs::path& file, const json& sl, const char* key, std::string* to, const char* allowed,
                     const char* shape) {
  if (!sl.contains(key)) return;
  if (!sl.at(key).is_string()) bad(file, std::string("slurm.") + key + " must be a string (" + shape + ")");
  const std::string v = sl.at(key).get<std::string>();
  bool ok = !v.empty();
  for (char c : v) ok &= std::isalnum(static_cast<unsigned char>(c)) || std::strchr(allowed, c) != nullptr;
  if (!ok) bad(file, std::string("slurm.") + key + " '" + printable(v) + "' is not " + shape);
  *to = v;
}

void read_slurm(const fs::path& file, const json& sl, SweepSpec* spec) {
  if (!sl.is_object()) bad(file, "slurm must be an object of sbatch settings");
  static const char* known[] = {"nodes", "cpus_per_task", "time", "stop_before_limit_s", "partition", "account", "mem"};
  for (auto it = sl.begin(); it != sl.end(); ++it)
    if (std::none_of(std::begin(known), std::end(known), [&](const char* k) { return it.key() == k; }))
      bad(file, "unknown field 'slurm." + it.key() +
                    "' (nodes, cpus_per_task, time, stop_before_limit_s, partition, account, mem)");
  SlurmSpec& s = spec->slurm;
  s.nodes = bounded(file, sl, "nodes", 1, 1, 4096, "slurm.nodes");
  if (spec->workers_per_run % s.nodes != 0)
    bad(file, "slurm.nodes (" + std::to_string(s.nodes) + ") must divide workers_per_run (" +
                  std::to_string(spec->workers_per_run) + "): each node runs workers_per_run / nodes workers");
  s.cpus_per_task = bounded(file, sl, "cpus_per_task", 0, 0, 4096, "slurm.cpus_per_task");
  s.stop_before_limit_s = bounded(file, sl, "stop_before_limit_s", 120, 0, 65535, "slurm.stop_before_limit_s");
  read_slurm_word(file, sl, "time", &s.time, ":-", "a Slurm time such as 04:00:00 or 1-12:00:00");
  read_slurm_word(file, sl, "partition", &s.partition, "_-.,", "a partition name");
  read_slurm_word(file, sl, "account", &s.account, "_-.", "an account name");
  read_slurm_word(file, sl, "mem", &s.mem, "", "a memory size such as 8G");
}

void read_eval(const fs::path& file, const json& e, SweepSpec* spec) {
  if (!e.is_object())
    bad(file, "eval must be an object {\"episodes\": N, \"seed\": S, \"snapshots\": false, \"policy\": \"greedy\"}");
  for (auto it = e.begin(); it != e.end(); ++it)
    if (it.key() != "episodes" && it.key() != "seed" && it.key() != "snapshots" && it.key() != "policy")
      bad(file, "unknown field 'eval." + printable(it.key()) + "' (episodes, seed, snapshots, policy)");
  if (e.contains("policy")) {
    const json& p = e.at("policy");
    if (!p.is_string() || (p != "greedy" && p != "sample"))
      bad(file, "eval.policy must be \"greedy\" or \"sample\", got " + printable(p.dump()));
    spec->eval_sample = p == "sample";
  }
  if (e.contains("snapshots")) {
    if (!e.at("snapshots").is_boolean()) bad(file, "eval.snapshots must be true or false");
    spec->eval_snapshots = e.at("snapshots").get<bool>();
  }
  spec->eval_episodes = static_cast<decltype(spec->eval_episodes)>(
      bounded_int(file, e, "episodes", spec->eval_episodes, 1, 10'000'000, "eval.episodes"));
  spec->eval_seed = static_cast<decltype(spec->eval_seed)>(
      bounded_int(file, e, "seed", spec->eval_seed, 0, (1ll << 31) - 1, "eval.seed"));
}

// models and seeds: non-empty lists without repeats (two equal entries would
// be one run folder trained twice).
void check_lists(const fs::path& file, const json& j) {
  if (!j.contains("models") || !j.at("models").is_array() || j.at("models").empty())
    bad(file, "models must be a non-empty list of model names");
  if (!j.contains("seeds") || !j.at("seeds").is_array() || j.at("seeds").empty())
    bad(file, "seeds must be a non-empty list of run seeds");
  for (const char* list : {"models", "seeds"}) {
    const json& items = j.at(list);
    for (size_t a = 0; a < items.size(); ++a)
      for (size_t b = a + 1; b < items.size(); ++b)
        if (items[a] == items[b]) bad(file, std::string(list) + ": " + items[a].dump() + " is listed twice");
  }
}

// One run of the grid: its config is common, then its setting's keys, then
// its model's per_model keys, then its seed and threads; checked as
// `relnav train` would check it.
SweepRun make_run(const fs::path& file, const json& j, const SweepSpec& spec, const std::string& setting,
                  const json& setting_keys, const std::string& model, uint64_t seed, const json& per_model) {
  SweepRun r;
  r.setting = setting;
  r.model = model;
  if (const std::string why = folder_name_problem("model", r.model); !why.empty()) bad(file, why);
  r.seed = seed;
  r.id = r.setting + "/" + r.model + "/seed" + std::to_string(r.seed);
  r.dir = spec.out / r.setting / r.model / ("seed" + std::to_string(r.seed));
  json cfg = json::object();
  merge_into(&cfg, j.value("common", json::object()), file, "common");
  merge_into(&cfg, setting_keys, file, "settings." + setting);
  // A name in models is a model, or a variant: a per_model entry whose
  // "model" says which model it configures ("rgbd_gru": {"model": "rgbd",
  // "memory": "gru"}).
  cfg["model"] = r.model;
  if (per_model.contains(r.model)) merge_into(&cfg, per_model.at(r.model), file, "per_model." + r.model);
  if (!cfg.at("model").is_string()) bad(file, "per_model." + r.model + ".model must be a model name");
  cfg["seed"] = r.seed;
  cfg["threads"] = spec.threads_per_run;
  TrainConfig tc;
  try {
    tc = config_from_json(cfg);
    tc.validate();
  } catch (const std::invalid_argument& e) {
    bad(file, "run " + r.id + ": " + e.what());
  }
  if (spec.eval_snapshots && tc.snapshot_every <= 0)
    bad(file, "run " + r.id + ": eval.snapshots is true, but the run keeps no snapshots (set snapshot_every)");
  r.config = config_to_json(tc);
  r.steps = tc.steps;
  r.eval_snapshots = spec.eval_snapshots;
  return r;
}

// Every setting x model x seed, in the file's order.
void add_runs(const fs::path& file, const json& j, SweepSpec* spec) {
  const json settings = j.value("settings", json::object({{"default", json::object()}}));
  if (!settings.is_object() || settings.empty()) bad(file, "settings must be an object of named setting objects");
  const json per_model = j.value("per_model", json::object());
  if (!per_model.is_object()) bad(file, "per_model must be an object keyed by model name");
  for (auto s = settings.begin(); s != settings.end(); ++s) {
    if (const std::string why = folder_name_problem("setting", s.key()); !why.empty()) bad(file, why);
    for (const json& m : j.at("models")) {
      if (!m.is_string()) bad(file, "models must be strings");
      for (const json& sd : j.at("seeds")) {
        if (!sd.is_number_unsigned()) bad(file, "seeds must be non-negative integers");
        spec->runs.push_back(
            make_run(file, j, *spec, s.key(), s.value(), m.get<std::string>(), sd.get<uint64_t>(), per_model));
      }
    }
  }
}

// Seed by seed: a sweep stopped part way has every model with its first
// seeds rather than the first models with all of theirs.
void order_seed_by_seed(const json& seeds, SweepSpec* spec) {
  auto seed_rank = [&](uint64_t seed) {
    for (size_t k = 0; k < seeds.size(); ++k)
      if (seeds[k].get<uint64_t>() == seed) return k;
    return seeds.size();
  };
  std::stable_sort(spec->runs.begin(), spec->runs.end(),
                   [&](const SweepRun& x, const SweepRun& y) { return seed_rank(x.seed) < seed_rank(y.seed); });
}

}  // namespace

SweepSpec load_sweep(const fs::path& file, const fs::path& out_override) {
  const json j = read_sweep_json(file);
  SweepSpec spec;
  try {
    read_sizes(file, j, out_override, &spec);
    if (j.contains("slurm")) read_slurm(file, j.at("slurm"), &spec);
    if (j.contains("eval")) read_eval(file, j.at("eval"), &spec);
    check_lists(file, j);
    add_runs(file, j, &spec);
  } catch (const json::exception& e) {
    bad(file, std::string("wrong type of field (") + e.what() + ")");
  }
  order_seed_by_seed(j.at("seeds"), &spec);
  return spec;
}

double run_memory_estimate(const SweepRun& r) { return config_from_json(r.config).memory_estimate().total(); }

int64_t last_logged_steps(const fs::path& dir) {
  std::ifstream in(dir / "metrics.csv");
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  const size_t a = last.find(',');
  if (a == std::string::npos) return 0;
  const size_t b = last.find(',', a + 1);
  try {
    return std::stoll(last.substr(a + 1, b - a - 1));
  } catch (const std::exception&) {
    return 0;  // the header, or a row being written
  }
}

std::string recorded_config(const SweepRun& r) {
  try {
    return read_file(r.dir / "run.json");
  } catch (const std::runtime_error&) {
    return "";
  }
}

bool records_run(const SweepRun& r, const std::string& recorded) {
  if (recorded.empty()) return false;
  if (recorded == r.config.dump(2) + "\n") return true;
  try {
    return config_to_json(config_from_json(json::parse(recorded))) == config_to_json(config_from_json(r.config));
  } catch (const std::exception&) {  // not JSON, or a key relnav no longer has
    return false;
  }
}

bool finished_with(const SweepRun& r, const std::string& recorded) {
  return records_run(r, recorded) && fs::exists(r.dir / "eval.json") && unevaluated_snapshots(r).empty();
}

std::vector<fs::path> unevaluated_snapshots(const SweepRun& r) {
  std::vector<std::pair<int64_t, fs::path>> found;
  std::error_code ec;
  if (!r.eval_snapshots || !fs::is_directory(r.dir / "snapshots", ec)) return {};
  const int64_t last = last_logged_steps(r.dir);
  for (const fs::directory_entry& e : fs::directory_iterator(r.dir / "snapshots", ec)) {
    const std::string stem = e.path().stem().string();
    if (e.path().extension() != ".pt" || stem.rfind("step_", 0) != 0) continue;
    int64_t steps = -1;
    try {
      steps = std::stoll(stem.substr(5));
    } catch (const std::exception&) {
      continue;  // not one the trainer wrote
    }
    if (steps != last && !fs::exists(r.dir / "evals" / (stem + ".json"))) found.emplace_back(steps, e.path());
  }
  std::sort(found.begin(), found.end());
  std::vector<fs::path> paths;
  for (auto& [steps, p] : found) paths.push_back(std::move(p));
  return paths;
}

bool run_finished(const SweepRun& r) { return finished_with(r, recorded_config(r)); }

SweepSpec only_run(const SweepSpec& spec, const std::string& id) {
  SweepSpec one = spec;
  one.runs.clear();
  for (const SweepRun& r : spec.runs)
    if (r.id == id) one.runs.push_back(r);
  if (one.runs.empty()) throw std::invalid_argument("--only: sweep " + spec.name + " has no run '" + printable(id) + "'");
  one.jobs = 1;
  return one;
}

}  // namespace relnav::experiments
