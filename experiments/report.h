// relnav report: aggregates the runs of a sweep folder into summary.csv, a
// Markdown table (mean +- std over seeds) and SR-vs-env-steps plots.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace relnav::experiments {

struct RunRecord {
  std::string setting, model;  // from the folder layout <setting>/<model>/seed<k>
  uint64_t seed = 0;
  std::filesystem::path dir;
  // A scripted policy's evaluation (<setting>/<policy>/eval.json from
  // `relnav eval --policy`): no training, no seed.
  bool scripted = false;
  bool evaluated = false;
  double eval_sr = 0, eval_se = 0;
  int64_t eval_episodes = 0;
  bool has_spl = false;  // the evaluation gave SPL and episode length (3D)
  double eval_spl = 0, eval_length = 0;
  int64_t env_steps = 0;  // trained, from the last metrics row
  double wall_s = 0;
  double steps_per_s = 0;  // the last metrics row's; 0 where metrics.csv has no such column
  std::vector<std::pair<int64_t, double>> curve;      // env steps, training-window SR
  std::vector<std::pair<int64_t, double>> spl_curve;  // env steps, training-window SPL, where logged
};

// Every run folder (one holding config.json and metrics.csv) under `dir`, and
// every scripted policy's folder (an eval.json whose "policy" is random or
// oracle, without config.json), sorted by setting, model and seed. Throws
// std::runtime_error for an unreadable or malformed file, naming it.
std::vector<RunRecord> collect_runs(const std::filesystem::path& dir);

struct Stats {
  int n = 0;
  double mean = 0, std = 0;  // sample standard deviation (n - 1); 0 for n = 1
  double min = 0, max = 0;
};
Stats stats_of(const std::vector<double>& xs);

// Curves of several seeds on `points` evenly spaced env-step marks up to the
// shortest run: at each mark, each seed's last logged SR at or before it.
struct BandCurve {
  std::vector<int64_t> steps;
  std::vector<double> mean, lo, hi;  // lo/hi: mean -+ std, clipped to [0, 1]
};
BandCurve band_curve(const std::vector<const RunRecord*>& runs, int points,
                     std::vector<std::pair<int64_t, double>> RunRecord::*curve = &RunRecord::curve);

// The first env step count at which the run's training-window SR reached
// `mark`; -1 if it never did.
int64_t steps_to_sr(const RunRecord& run, double mark);

struct ReportOptions {
  std::filesystem::path out;          // folder for the files
  std::string name = "summary";       // <name>.md
  std::filesystem::path reference;    // optional JSON of published numbers (README)
  bool plots = true;
  std::filesystem::path videos_from;  // where to look for .mp4 and attention pictures; empty = out
  double sr_mark = 0.9;               // the "env steps to training SR" column's level
};

struct ReportFiles {
  std::filesystem::path csv, markdown, html;
  std::vector<std::filesystem::path> plots;
};

// Writes summary.csv, <name>.md, sr_<setting>.png (gnuplot) and <name>.html
// (one self-contained page: the tables, the plots, and the episode videos and
// attention figure found under videos_from, embedded), all or nothing: staged
// in a hidden folder in `out`, moved in once all are written and synced.
// Throws std::runtime_error (no runs, unreadable reference, gnuplot missing).
ReportFiles write_report(const std::vector<RunRecord>& runs, const ReportOptions& opts);

}  // namespace relnav::experiments
