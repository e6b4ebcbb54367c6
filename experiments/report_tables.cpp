#include "experiments/report_tables.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <set>

#include "sim/base/file_io.h"
#include "sim/base/json_strict.h"
#include "sim/task/task_config.h"

namespace relnav::experiments {

using ordered = nlohmann::ordered_json;

const std::vector<CurveMetric> kCurveMetrics = {
    {"sr", "SR", "success rate (last 500 training episodes)", &RunRecord::curve, &SettingColumns::sr_curve},
    {"spl", "SPL", "SPL (last 500 training episodes)", &RunRecord::spl_curve, &SettingColumns::spl_curve},
};

namespace {

// The evaluation's columns only 3D settings have, in the table's order.
struct EvalColumn {
  const char* head;
  Stats ModelStats::*stats;  // over seeds
  double RunRecord::*value;  // a scripted policy's
  const char* format;
};
const EvalColumn kSplColumns[] = {
    {"SPL", &ModelStats::spl, &RunRecord::eval_spl, "%.3f"},
    {"episode length", &ModelStats::length, &RunRecord::eval_length, "%.1f"},
};

// How the evaluation episodes ended, as counts per run in Outcome's order.
const char* const kOutcomesHead = "episodes ending at target / twin / nothing in reach / step limit";
const char* const kGoalRoomHead = "share of episodes reaching the goal's room";

std::string outcomes_text(const std::array<double, kNumOutcomes>& counts) {
  std::string text;
  for (double n : counts) text += (text.empty() ? "" : " / ") + number_text("%.0f", n);
  return text;
}

std::string steps_text(double s) {
  if (s >= 1e6) return number_text("%.2fM", s / 1e6);
  if (s >= 1e3) return number_text("%.1fk", s / 1e3);
  return number_text("%.0f", s);
}

std::string mean_std(const Stats& st, const char* f) { return number_text(f, st.mean) + " ± " + number_text(f, st.std); }

void add_unique(std::vector<std::string>* v, const std::string& s) {
  if (std::find(v->begin(), v->end(), s) == v->end()) v->push_back(s);
}

std::string model_title(const ordered& ref, const std::string& model) {
  return ref.value("model_titles", ordered::object()).value(model, model);
}

std::vector<std::string> head_cells(const SettingColumns& c, double sr_mark) {
  std::vector<std::string> head = {"model", "SR (ours)", "seeds"};
  if (c.reference) head.push_back("SR (report)");
  if (c.spl)
    for (const EvalColumn& e : kSplColumns) head.push_back(e.head);
  if (c.outcomes) head.push_back(kOutcomesHead);
  if (c.goal_room) head.push_back(kGoalRoomHead);
  head.insert(head.end(), {"env steps to training SR " + number_text("%g", sr_mark), "env steps per run",
                           "train time per run"});
  if (c.speed) head.push_back("env steps/s");
  return head;
}

std::string reach_cell(const ModelStats& m) {
  const size_t runs = m.runs.size(), reached = static_cast<size_t>(m.reach.n);
  if (reached == 0) return "not reached";
  return steps_text(m.reach.mean) +
         (reached < runs ? " (" + std::to_string(reached) + "/" + std::to_string(runs) + " seeds)" : "");
}

std::vector<std::string> model_cells(const ModelStats& m, const std::string& title, const std::string& reference,
                                     const SettingColumns& c) {
  std::vector<std::string> cells = {title, m.sr.n ? mean_std(m.sr, "%.3f") : "not evaluated",
                                    std::to_string(m.sr.n) + "/" + std::to_string(m.runs.size())};
  if (c.reference) cells.push_back(reference);
  if (c.spl)
    for (const EvalColumn& e : kSplColumns) {
      const Stats& st = m.*e.stats;
      cells.push_back(st.n == 0 ? "—" : mean_std(st, e.format));
    }
  if (c.outcomes) {
    std::array<double, kNumOutcomes> means{};
    for (size_t o = 0; o < means.size(); ++o) means[o] = m.outcomes[o].mean;
    cells.push_back(m.outcomes[0].n == 0 ? "—" : outcomes_text(means));
  }
  if (c.goal_room) cells.push_back(m.goal_room.n == 0 ? "—" : mean_std(m.goal_room, "%.3f"));
  cells.push_back(reach_cell(m));
  cells.push_back(steps_text(m.steps.mean));
  cells.push_back(number_text("%.0f s", m.wall.mean));
  if (c.speed) cells.push_back(m.speed.n == 0 ? "—" : number_text("%.0f", m.speed.mean));
  return cells;
}

// A scripted policy: one evaluation, its standard error in place of a spread over seeds.
std::vector<std::string> scripted_cells(const RunRecord& r, const std::string& title, const SettingColumns& c) {
  std::vector<std::string> cells = {
      title, number_text("%.3f", r.eval_sr) + " (s.e. " + number_text("%.3f", r.eval_se) + ")", "—"};
  if (c.reference) cells.push_back("—");
  if (c.spl)
    for (const EvalColumn& e : kSplColumns) cells.push_back(r.has_spl ? number_text(e.format, r.*e.value) : "—");
  if (c.outcomes) {
    std::array<double, kNumOutcomes> counts{};
    for (size_t o = 0; o < counts.size(); ++o) counts[o] = static_cast<double>(r.outcomes[o]);
    cells.push_back(r.has_outcomes ? outcomes_text(counts) : "—");
  }
  if (c.goal_room) cells.push_back(r.has_goal_room ? number_text("%.3f", r.goal_room_rate) : "—");
  cells.insert(cells.end(), {"no training", "—", "—"});
  if (c.speed) cells.push_back("—");
  return cells;
}

// The runs a model's curves are drawn from: the evaluated ones, as a run
// that failed or is still training would cut every seed's band short at its
// last row; all that logged a row when none is evaluated yet.
std::vector<const RunRecord*> plotted_runs(const std::vector<const RunRecord*>& runs) {
  std::vector<const RunRecord*> evaluated, logged;
  for (const RunRecord* r : runs) {
    if (r->evaluated && !r->curve.empty()) evaluated.push_back(r);
    if (!r->curve.empty()) logged.push_back(r);
  }
  return evaluated.empty() ? logged : evaluated;
}

// The setting's plots, without curves yet: the metrics it has.
std::vector<SettingPlot> setting_plots(const std::string& setting, const std::string& title, const SettingColumns& c) {
  std::vector<SettingPlot> plots;
  for (const CurveMetric& m : kCurveMetrics) {
    if (!(c.*m.shown)) continue;
    SettingPlot p;
    p.metric = &m;
    p.png = std::string(m.key) + "_" + setting + ".png";
    p.dat = std::string(m.key) + "_" + setting + ".dat";
    p.title = title + "\\n" + m.name + " vs environment steps (mean, band ±1 std over seeds)";
    p.alt = std::string(m.name) + " vs environment steps, " + setting;
    plots.push_back(std::move(p));
  }
  return plots;
}

// "1,000": a count with thousands separators.
std::string count_text(int64_t n) {
  std::string digits = std::to_string(n), out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

// The sentence under a setting's table: what its SR is, over which episodes
// and seeds.
std::string measured_text(const std::vector<RunRecord>& runs, const std::string& setting) {
  std::set<int64_t> episodes;
  std::set<uint64_t> eval_seeds, seeds;
  std::set<bool> sampled;
  for (const RunRecord& r : runs) {
    if (r.setting != setting || !r.evaluated) continue;
    episodes.insert(r.eval_episodes);
    if (r.eval_seed) eval_seeds.insert(*r.eval_seed);
    if (r.scripted) continue;
    seeds.insert(r.seed);
    sampled.insert(r.eval_sampled);
  }
  if (episodes.empty()) return "No run of this setting has been evaluated yet: SR is the training window's.";
  std::string n = count_text(*episodes.begin());
  if (episodes.size() > 1) n += "-" + count_text(*episodes.rbegin());
  const char* actions = sampled.size() > 1   ? "greedy or sampled-action"
                        : sampled.count(true) ? "sampled-action"
                                              : "greedy";
  std::string text = std::string("Eval SR: ") + actions + " success rate on " + n + " held-out episodes";
  if (eval_seeds.size() == 1) text += " (eval seed " + std::to_string(*eval_seeds.begin()) + ")";
  text += ", never seen in training, each from the task's standard start; mean ± sample std over " +
          std::to_string(seeds.size()) + (seeds.size() == 1 ? " seed." : " seeds.");
  return text;
}

// A run's config text without the task keys its task does not read (a 2D
// run's holds the 3D keys too); the text as it is when it cannot tell.
std::string keys_of_its_task(const std::string& text) {
  try {
    nlohmann::json j = parse_json_strict(text);
    const TaskKind kind = parse_task_kind(j.at("task").get<std::string>());
    for (auto it = j.begin(); it != j.end();) it = task_key_applies(kind, it.key()) ? std::next(it) : j.erase(it);
    return j.dump(2) + "\n";
  } catch (const std::exception&) {
    return text;
  }
}

// The setting's first trained run's settings: its run.json (a sweep's),
// else its config.json, less the task keys its task does not read.
std::string first_run_config(const std::vector<RunRecord>& runs, const std::string& setting) {
  for (const RunRecord& r : runs) {
    if (r.setting != setting || r.scripted) continue;
    for (const char* file : {"run.json", "config.json"}) {
      try {
        return keys_of_its_task(read_file_capped(r.dir / file, kMaxJsonFileBytes));
      } catch (const std::runtime_error&) {
      }
    }
  }
  return "";
}

}  // namespace

std::string number_text(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

ReportTables report_head(const ordered& ref, const std::string& runs_name, const std::vector<std::string>& settings) {
  ReportTables t;
  std::string listed;
  for (const std::string& s : settings) listed += (listed.empty() ? "" : ", ") + s;
  t.title = ref.value("title", "Runs of " + runs_name + ": " + listed);
  if (ref.contains("note")) t.note = ref.at("note").get<std::string>();
  return t;
}

std::vector<std::string> report_settings(const std::vector<RunRecord>& runs, const ordered& ref) {
  std::vector<std::string> settings;
  const ordered ref_settings = ref.value("settings", ordered::object());
  for (auto it = ref_settings.begin(); it != ref_settings.end(); ++it)
    for (const RunRecord& r : runs)
      if (r.setting == it.key()) add_unique(&settings, it.key());
  for (const RunRecord& r : runs) add_unique(&settings, r.setting);
  return settings;
}

std::vector<std::string> report_models(const std::vector<RunRecord>& runs, const ordered& ref) {
  std::vector<std::string> models;
  const ordered model_titles = ref.value("model_titles", ordered::object());
  for (auto it = model_titles.begin(); it != model_titles.end(); ++it)
    for (const RunRecord& r : runs)
      if (r.model == it.key()) add_unique(&models, it.key());
  for (const RunRecord& r : runs) add_unique(&models, r.model);
  return models;
}

SettingTable setting_table(const std::vector<RunRecord>& runs, const ordered& ref,
                           const std::vector<std::string>& models, const std::string& setting, double sr_mark) {
  const ordered rs = ref.value("settings", ordered::object()).value(setting, ordered::object());
  const ordered ref_models = rs.value("models", ordered::object());
  SettingTable t;
  t.setting = setting;
  t.title = rs.value("title", setting);
  SettingColumns c = setting_columns(runs, setting);
  c.reference = !ref_models.empty();
  t.head = head_cells(c, sr_mark);
  t.plots = setting_plots(setting, t.title, c);
  for (const std::string& m : models) {
    const ModelStats st = model_stats(runs, setting, m, sr_mark);
    if (st.runs.empty()) continue;
    const std::string published = c.reference ? ref_models.value(m, std::string("—")) : std::string();
    t.rows.push_back(model_cells(st, model_title(ref, m), published, c));
    const std::vector<const RunRecord*> drawn = plotted_runs(st.runs);
    std::string title = model_title(ref, m);
    if (drawn.size() < st.runs.size())
      title += " (" + std::to_string(drawn.size()) + " of " + std::to_string(st.runs.size()) + " seeds)";
    for (SettingPlot& p : t.plots) {
      BandCurve band = band_curve(drawn, 100, p.metric->curve);
      if (!band.steps.empty()) p.curves.emplace_back(title, std::move(band));
    }
  }
  // A plot with no curve (every run failed before its first row) is left out.
  t.plots.erase(std::remove_if(t.plots.begin(), t.plots.end(), [](const SettingPlot& p) { return p.curves.empty(); }),
                t.plots.end());
  for (const RunRecord& r : runs)
    if (r.setting == setting && r.scripted) t.rows.push_back(scripted_cells(r, model_title(ref, r.model + " policy"), c));
  if (rs.contains("note")) t.note = rs.at("note").get<std::string>();
  t.measured = measured_text(runs, setting);
  t.config = first_run_config(runs, setting);
  return t;
}

}  // namespace relnav::experiments
