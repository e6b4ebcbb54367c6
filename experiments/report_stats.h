// The statistics a report shows: over seeds (mean, sample std, range), band
// curves of training SR or SPL, the env steps to a training SR, and what the
// runs of one model in one setting amount to.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "experiments/report_runs.h"

namespace relnav::experiments {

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
BandCurve band_curve(const std::vector<const RunRecord*>& runs, int points, Curve RunRecord::*curve = &RunRecord::curve);

// The first env step count at which the run's training-window SR reached
// `mark`; -1 if it never did.
int64_t steps_to_sr(const RunRecord& run, double mark);

// The columns and plots that only some settings have.
struct SettingColumns {
  bool reference = false;  // published numbers (set from the reference, not the runs)
  bool spl = false;        // SPL and episode length: an evaluation gave them (3D)
  bool outcomes = false;   // how episodes ended: an evaluation of a navigation setting counted them
  bool goal_room = false;  // episodes reaching the goal's room: an evaluation counted them (explore)
  bool speed = false;      // env steps/s: a metrics.csv logged steps_per_s
  bool sr_curve = true;    // the SR plot: always
  bool spl_curve = false;  // the SPL plot: logged SPL where evaluations give SPL (2D logs an SPL that is its SR)
};
SettingColumns setting_columns(const std::vector<RunRecord>& runs, const std::string& setting);

// The trained runs (not scripted) of one model in one setting, over seeds.
struct ModelStats {
  std::vector<const RunRecord*> runs;
  Stats sr;                 // evaluated runs' SR
  Stats spl, length;        // evaluated runs' SPL and episode length, where given
  std::array<Stats, kNumOutcomes> outcomes;  // evaluated runs' outcome counts (index: Outcome), where given
  Stats goal_room;          // evaluated runs' share of episodes reaching the goal's room, where given
  Stats steps, wall;        // env steps trained, wall time
  Stats speed;              // env steps/s, where logged
  Stats reach;              // env steps to training SR `sr_mark`, of the runs that reached it
};
ModelStats model_stats(const std::vector<RunRecord>& runs, const std::string& setting, const std::string& model,
                       double sr_mark);

}  // namespace relnav::experiments
