#include "experiments/report_runs.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "sim/base/file_io.h"
#include "sim/base/json_strict.h"
#include "sim/env/evaluation.h"

namespace relnav::experiments {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

template <typename Json>
Json read_json(const fs::path& p) {
  try {
    return Json::parse(read_file_capped(p, kMaxJsonFileBytes));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(p.string() + ": not valid JSON (" + e.what() + ")");
  }
}

std::vector<std::string> csv_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string c;
  while (std::getline(ss, c, ',')) cells.push_back(c);
  return cells;
}

// The folders from `dir` down to `run_dir`, one entry each.
std::vector<fs::path> folders_below(const fs::path& dir, const fs::path& run_dir) {
  const fs::path rel = fs::relative(run_dir, dir);
  return std::vector<fs::path>(rel.begin(), rel.end());
}

// A trained run's folder: config.json's model and seed, metrics and eval.
RunRecord trained_run(const fs::path& dir, const fs::path& config) {
  const fs::path run_dir = config.parent_path();
  RunRecord r;
  r.dir = run_dir;
  const json cfg = read_json_file(config);
  try {
    r.model = cfg.at("model").get<std::string>();
    r.seed = cfg.at("seed").get<uint64_t>();
  } catch (const json::exception&) {
    throw std::runtime_error(config.string() + ": no model or seed");
  }
  // <setting>/<model>/seed<k> as relnav sweep lays runs out; else the folder above.
  const std::vector<fs::path> parts = folders_below(dir, run_dir);
  r.setting = parts.size() >= 3 ? parts[parts.size() - 3].string() : "runs";
  if (parts.size() >= 3) r.model = parts[parts.size() - 2].string();  // a sweep variant's name, not its model's
  read_metrics(run_dir / "metrics.csv", &r);
  if (fs::exists(run_dir / "eval.json")) read_eval(run_dir / "eval.json", &r);
  read_snapshot_evals(run_dir, &r);
  return r;
}

void add_trained_runs(const fs::path& dir, std::vector<RunRecord>* runs) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().filename() != "config.json") continue;
    if (!fs::exists(e.path().parent_path() / "metrics.csv")) continue;
    runs->push_back(trained_run(dir, e.path()));
  }
}

// <setting>/<policy>/eval.json of `relnav eval --policy random|oracle`.
void add_scripted_runs(const fs::path& dir, std::vector<RunRecord>* runs) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const fs::path run_dir = e.path().parent_path();
    if (!e.is_regular_file() || e.path().filename() != "eval.json" || fs::exists(run_dir / "config.json")) continue;
    const json ev = read_json_file(e.path());
    const std::string policy = ev.is_object() ? ev.value("policy", std::string()) : std::string();
    if (policy != "random" && policy != "oracle") continue;
    RunRecord r;
    r.dir = run_dir;
    r.scripted = true;
    r.model = policy;
    const std::vector<fs::path> parts = folders_below(dir, run_dir);
    r.setting = parts.size() >= 2 ? parts[parts.size() - 2].string() : "runs";
    read_eval(e.path(), &r);
    runs->push_back(std::move(r));
  }
}

}  // namespace

json read_json_file(const fs::path& p) { return read_json<json>(p); }

nlohmann::ordered_json read_ordered_json_file(const fs::path& p) { return read_json<nlohmann::ordered_json>(p); }

void read_metrics(const fs::path& p, RunRecord* r) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> head = csv_cells(line);
  auto find = [&](const char* name) { return static_cast<size_t>(std::find(head.begin(), head.end(), name) - head.begin()); };
  auto col = [&](const char* name) {
    const size_t c = find(name);
    if (c == head.size()) throw std::runtime_error(p.string() + ": no column '" + name + "'");
    return c;
  };
  const size_t c_steps = col("env_steps"), c_sr = col("success_rate"), c_wall = col("wall_s");
  const size_t c_spl = find("spl"), c_sps = find("steps_per_s");  // head.size() where absent
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    const std::vector<std::string> cells = csv_cells(line);
    if (cells.size() != head.size()) {
      if (in.peek() == EOF) break;  // a row cut short by a run that was stopped
      throw std::runtime_error(p.string() + ": row " + std::to_string(row) + " has " + std::to_string(cells.size()) +
                               " cells, the header " + std::to_string(head.size()));
    }
    try {
      r->env_steps = std::stoll(cells[c_steps]);
      r->wall_s = std::stod(cells[c_wall]);
      r->curve.emplace_back(r->env_steps, std::stod(cells[c_sr]));
      r->wall_curve.emplace_back(r->env_steps, r->wall_s);
      if (c_spl < head.size()) r->spl_curve.emplace_back(r->env_steps, std::stod(cells[c_spl]));
      if (c_sps < head.size()) r->steps_per_s = std::stod(cells[c_sps]);
    } catch (const std::exception&) {
      throw std::runtime_error(p.string() + ": row " + std::to_string(row) + " is not numeric");
    }
  }
}

void read_eval(const fs::path& p, RunRecord* r) {
  const json ev = read_json_file(p);
  try {
    r->eval_sr = ev.at("success_rate").get<double>();
    r->eval_se = ev.at("std_error").get<double>();
    r->eval_episodes = ev.at("episodes").get<int64_t>();
    if (ev.contains("seed") && ev.at("seed").is_number_unsigned()) r->eval_seed = ev.at("seed").get<uint64_t>();
    r->eval_sampled = ev.value("policy", std::string()) == "sample";
    r->evaluated = true;
    if (ev.contains("spl") && ev.contains("episode_length")) {
      r->eval_spl = ev.at("spl").get<double>();
      r->eval_length = ev.at("episode_length").get<double>();
      r->has_spl = true;
    }
  } catch (const json::exception&) {
    throw std::runtime_error(p.string() + ": no success_rate/std_error/episodes");
  }
  if (ev.contains("goal_room_entered")) {
    const json& n = ev.at("goal_room_entered");
    if (!n.is_number_unsigned() || n.get<int64_t>() > r->eval_episodes || r->eval_episodes < 1)
      throw std::runtime_error(p.string() + ": goal_room_entered must be a count of at most its episodes");
    r->goal_room_rate = static_cast<double>(n.get<int64_t>()) / static_cast<double>(r->eval_episodes);
    r->has_goal_room = true;
  }
  if (!ev.contains("outcomes")) return;
  try {
    for (int o = 0; o < kNumOutcomes; ++o)
      r->outcomes[static_cast<size_t>(o)] = ev.at("outcomes").at(outcome_name(static_cast<Outcome>(o))).get<int64_t>();
    r->has_outcomes = true;
  } catch (const json::exception&) {
    throw std::runtime_error(p.string() + ": outcomes needs the counts target, twin, nothing_in_reach and step_limit");
  }
}

void read_snapshot_evals(const fs::path& run_dir, RunRecord* r) {
  const fs::path evals = run_dir / "evals";
  if (!fs::is_directory(evals)) return;
  for (const auto& e : fs::directory_iterator(evals)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file() || e.path().extension() != ".json" || name.rfind("step_", 0) != 0) continue;
    const json ev = read_json_file(e.path());
    EvalPoint p;
    try {
      p.env_steps = ev.at("trained_env_steps").get<int64_t>();
      p.sr = ev.at("success_rate").get<double>();
    } catch (const json::exception&) {
      throw std::runtime_error(e.path().string() + ": no success_rate/trained_env_steps");
    }
    // The snapshot is saved after its update's metrics row: that row's time.
    const auto row = std::find_if(r->wall_curve.begin(), r->wall_curve.end(),
                                  [&](const auto& sw) { return sw.first >= p.env_steps; });
    p.wall_s = row != r->wall_curve.end() ? row->second : r->wall_s;
    r->eval_points.push_back(p);
  }
  if (r->eval_points.empty()) return;
  std::sort(r->eval_points.begin(), r->eval_points.end(),
            [](const EvalPoint& a, const EvalPoint& b) { return a.env_steps < b.env_steps; });
  if (r->evaluated) r->eval_points.push_back({r->env_steps, r->wall_s, r->eval_sr});
}

std::vector<RunRecord> collect_runs(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw std::runtime_error("no such folder: " + dir.string());
  std::vector<RunRecord> runs;
  add_trained_runs(dir, &runs);
  add_scripted_runs(dir, &runs);
  std::sort(runs.begin(), runs.end(), [](const RunRecord& a, const RunRecord& b) {
    return std::tie(a.setting, a.model, a.seed) < std::tie(b.setting, b.model, b.seed);
  });
  return runs;
}

}  // namespace relnav::experiments
