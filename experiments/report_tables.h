// What a report's Markdown and HTML show, before either is written: its
// title, a table per setting (cells as text) and the curves of each
// setting's plots.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/report_stats.h"

namespace relnav::experiments {

// `format` (printf's, of one double) applied to `v`.
std::string number_text(const char* format, double v);

// A training curve the report plots per setting.
struct CurveMetric {
  const char* key;              // the plot's files: <key>_<setting>.png and .dat
  const char* name;             // "SR": in the plot's title and its alt text
  const char* axis;             // the y axis' label
  Curve RunRecord::*curve;      // the runs' curve of it
  bool SettingColumns::*shown;  // whether a setting has the plot
};
extern const std::vector<CurveMetric> kCurveMetrics;  // SR, SPL

// A setting's plot of one metric: each model's band curve over seeds.
struct SettingPlot {
  const CurveMetric* metric = nullptr;
  std::string png, dat;  // file names
  std::string title;     // gnuplot's title (its "\n" breaks the line)
  const char* xlabel = "environment steps";
  // x tics at a step chosen from the range, labelled 500, 1.5k, 2M
  // (step_axis_ticks); false: gnuplot's own tics, written as %g.
  bool step_ticks = true;
  std::vector<std::pair<std::string, BandCurve>> curves;  // model title, curve
  // "SR vs environment steps, <setting>": the picture's alt text.
  std::string alt;
};

struct SettingTable {
  std::string setting, title;
  // What the table measures, in a sentence: "Greedy eval SR on 1,000 held-out
  // episodes (eval seed 0) from the standard start; mean ± std over 3 seeds."
  std::string measured;
  std::string config;  // the setting's first run's run.json (else config.json), as written
  std::vector<std::string> head;
  std::vector<std::vector<std::string>> rows;  // trained models, then scripted policies
  std::vector<SettingPlot> plots;
  std::optional<std::string> note;
};

struct ReportTables {
  std::string title;
  std::optional<std::string> note;
  // What made the page, in order: the command, the relnav commit, the
  // machine, the time written, the runs and their training time.
  std::vector<std::pair<std::string, std::string>> made_by;
  std::vector<SettingTable> settings;
};

// The report's title and note from the reference (`ref`, may be empty); its
// title without one names the runs' folder and settings.
ReportTables report_head(const nlohmann::ordered_json& ref, const std::string& runs_name,
                         const std::vector<std::string>& settings);

// Settings and models in first-seen order of the reference ("settings",
// "model_titles"), then the rest in the runs' order.
std::vector<std::string> report_settings(const std::vector<RunRecord>& runs, const nlohmann::ordered_json& ref);
std::vector<std::string> report_models(const std::vector<RunRecord>& runs, const nlohmann::ordered_json& ref);

// The table and plots of `setting`: a row per model of `models` that has
// runs there (mean ± std over seeds), then its scripted policies' rows.
SettingTable setting_table(const std::vector<RunRecord>& runs, const nlohmann::ordered_json& ref,
                           const std::vector<std::string>& models, const std::string& setting, double sr_mark);

// "Time to a good policy": for each setting and model whose runs evaluated
// their snapshots (RunRecord::eval_points), the eval SR reached within
// `within_s` of training and each seed's training time to eval SR 0.90 and
// 0.95, with a plot of eval SR against training time. nullopt when no run
// evaluated snapshots. The reference's "time_to_sr" may give a "title" and a
// "note".
std::optional<SettingTable> time_to_sr_table(const std::vector<RunRecord>& runs, const nlohmann::ordered_json& ref,
                                             const std::vector<std::string>& models,
                                             const std::vector<std::string>& settings, double within_s);

}  // namespace relnav::experiments
