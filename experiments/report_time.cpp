#include <algorithm>
#include <cmath>

#include "experiments/report_tables.h"

namespace relnav::experiments {

using ordered = nlohmann::ordered_json;

namespace {

const CurveMetric kEvalSrByTime = {"eval_sr_time", "eval SR", "eval success rate (held-out episodes)", nullptr,
                                   nullptr};
const double kMarks[] = {0.90, 0.95};

// The trained runs of `model` in `setting` that evaluated snapshots, by seed.
std::vector<const RunRecord*> timed_runs(const std::vector<RunRecord>& runs, const std::string& setting,
                                         const std::string& model) {
  std::vector<const RunRecord*> out;
  for (const RunRecord& r : runs)
    if (!r.scripted && r.setting == setting && r.model == model && !r.eval_points.empty()) out.push_back(&r);
  return out;  // collect_runs sorts by seed
}

// "268 s, 301 s, not reached": each seed's training time to eval SR `mark`.
std::string time_to_mark_cell(const std::vector<const RunRecord*>& seeds, double mark) {
  std::string cell;
  for (const RunRecord* r : seeds) {
    const auto hit = std::find_if(r->eval_points.begin(), r->eval_points.end(),
                                  [&](const EvalPoint& p) { return p.sr >= mark; });
    cell += (cell.empty() ? "" : ", ") +
            (hit == r->eval_points.end() ? std::string("not reached") : number_text("%.0f s", hit->wall_s));
  }
  return cell;
}

// Mean ± std over seeds of the last evaluated SR within `within_s`, "—" when
// a seed has no evaluation that early.
std::string sr_within_cell(const std::vector<const RunRecord*>& seeds, double within_s) {
  std::vector<double> srs;
  for (const RunRecord* r : seeds) {
    const EvalPoint* last = nullptr;
    for (const EvalPoint& p : r->eval_points)
      if (p.wall_s <= within_s) last = &p;
    if (!last) return "—";
    srs.push_back(last->sr);
  }
  const Stats st = stats_of(srs);
  return number_text("%.3f", st.mean) + " ± " + number_text("%.3f", st.std);
}

// "0.902 (268 s)": the mean over seeds of the last evaluation and its time.
std::string last_eval_cell(const std::vector<const RunRecord*>& seeds) {
  std::vector<double> srs, walls;
  for (const RunRecord* r : seeds) {
    srs.push_back(r->eval_points.back().sr);
    walls.push_back(r->eval_points.back().wall_s);
  }
  return number_text("%.3f", stats_of(srs).mean) + " (" + number_text("%.0f s", stats_of(walls).mean) + ")";
}

// Eval SR over seeds at each evaluation all seeds have, against their mean
// training time (whole seconds in BandCurve::steps).
BandCurve time_band(const std::vector<const RunRecord*>& seeds) {
  size_t n = seeds.front()->eval_points.size();
  for (const RunRecord* r : seeds) n = std::min(n, r->eval_points.size());
  BandCurve c;
  for (size_t k = 0; k < n; ++k) {
    std::vector<double> srs, walls;
    for (const RunRecord* r : seeds) {
      srs.push_back(r->eval_points[k].sr);
      walls.push_back(r->eval_points[k].wall_s);
    }
    const Stats sr = stats_of(srs);
    c.steps.push_back(std::llround(stats_of(walls).mean));
    c.mean.push_back(sr.mean);
    c.lo.push_back(std::max(0.0, sr.mean - sr.std));
    c.hi.push_back(std::min(1.0, sr.mean + sr.std));
  }
  return c;
}

std::string seeds_text(const std::vector<const RunRecord*>& seeds) {
  std::string t;
  for (const RunRecord* r : seeds) t += (t.empty() ? "" : ", ") + std::to_string(r->seed);
  return t;
}

}  // namespace

std::optional<SettingTable> time_to_sr_table(const std::vector<RunRecord>& runs, const ordered& ref,
                                             const std::vector<std::string>& models,
                                             const std::vector<std::string>& settings, double within_s) {
  const ordered spec = ref.value("time_to_sr", ordered::object());
  const ordered titles = ref.value("model_titles", ordered::object());
  SettingTable t;
  t.setting = "time_to_sr";
  t.title = spec.value("title", std::string("Time to a good policy"));
  t.head = {"setting", "model", "seeds", "eval SR within " + number_text("%.0f s", within_s) + " of training"};
  for (double m : kMarks) t.head.push_back("train time to eval SR " + number_text("%.2f", m) + ", per seed");
  t.head.push_back("last eval SR (train time), mean");
  SettingPlot plot;
  plot.metric = &kEvalSrByTime;
  plot.png = "eval_sr_by_time.png";
  plot.dat = "eval_sr_by_time.dat";
  plot.title = t.title + "\\neval SR vs training wall time (mean, band ±1 std over seeds)";
  plot.alt = "eval SR vs training wall time";
  plot.xlabel = "training wall time (s)";
  plot.step_ticks = false;
  for (const std::string& s : settings)
    for (const std::string& m : models) {
      const std::vector<const RunRecord*> seeds = timed_runs(runs, s, m);
      if (seeds.empty()) continue;
      const std::string title = titles.value(m, m);
      std::vector<std::string> row = {s, title, seeds_text(seeds), sr_within_cell(seeds, within_s)};
      for (double mark : kMarks) row.push_back(time_to_mark_cell(seeds, mark));
      row.push_back(last_eval_cell(seeds));
      t.rows.push_back(std::move(row));
      plot.curves.emplace_back(title + ", " + s, time_band(seeds));
    }
  if (t.rows.empty()) return std::nullopt;
  t.plots.push_back(std::move(plot));
  t.note =
      "Each kept snapshot (a sweep's eval.snapshots) evaluated greedily on the setting's held-out episodes, against "
      "its run's training wall time (metrics.csv wall_s; evaluation not included). A seed's time to an SR is its "
      "first evaluation at or above it; \"not reached\" within its run.";
  if (spec.contains("note")) *t.note += " " + spec.at("note").get<std::string>();
  return t;
}

}  // namespace relnav::experiments
