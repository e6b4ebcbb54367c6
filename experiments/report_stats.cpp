#include "experiments/report_stats.h"

#include <algorithm>
#include <cmath>

namespace relnav::experiments {

Stats stats_of(const std::vector<double>& xs) {
  Stats s;
  s.n = static_cast<int>(xs.size());
  if (xs.empty()) return s;
  s.min = *std::min_element(xs.begin(), xs.end());
  s.max = *std::max_element(xs.begin(), xs.end());
  for (double x : xs) s.mean += x;
  s.mean /= s.n;
  if (s.n > 1) {
    double ss = 0;
    for (double x : xs) ss += (x - s.mean) * (x - s.mean);
    s.std = std::sqrt(ss / (s.n - 1));
  }
  return s;
}

int64_t steps_to_sr(const RunRecord& run, double mark) {
  for (const auto& [steps, sr] : run.curve)
    if (sr >= mark) return steps;
  return -1;
}

BandCurve band_curve(const std::vector<const RunRecord*>& runs, int points, Curve RunRecord::*curve) {
  BandCurve c;
  int64_t end = -1;
  for (const RunRecord* r : runs) {
    const auto& cv = r->*curve;
    if (!cv.empty()) end = end < 0 ? cv.back().first : std::min(end, cv.back().first);
  }
  if (end <= 0 || points < 1) return c;
  for (int k = 1; k <= points; ++k) {
    const int64_t mark = end * k / points;
    std::vector<double> v;
    for (const RunRecord* r : runs) {
      double last = std::nan("");
      for (const auto& [s, sr] : r->*curve) {
        if (s > mark) break;
        last = sr;
      }
      if (!std::isnan(last)) v.push_back(last);
    }
    if (v.empty()) continue;
    const Stats st = stats_of(v);
    c.steps.push_back(mark);
    c.mean.push_back(st.mean);
    c.lo.push_back(std::max(0.0, st.mean - st.std));
    c.hi.push_back(std::min(1.0, st.mean + st.std));
  }
  return c;
}

SettingColumns setting_columns(const std::vector<RunRecord>& runs, const std::string& setting) {
  SettingColumns c;
  for (const RunRecord& r : runs) {
    if (r.setting != setting) continue;
    c.spl |= r.has_spl;
    c.speed |= r.steps_per_s > 0;
    c.spl_curve |= !r.spl_curve.empty();
    c.outcomes |= r.has_outcomes;
    c.goal_room |= r.has_goal_room;
  }
  c.spl_curve &= c.spl;
  // A one-step choice (2D) cannot end out of reach or at a step limit.
  c.outcomes &= c.spl;
  return c;
}

ModelStats model_stats(const std::vector<RunRecord>& runs, const std::string& setting, const std::string& model,
                       double sr_mark) {
  ModelStats m;
  std::vector<double> srs, spls, lengths, steps, walls, speeds, reach, goal_room;
  std::array<std::vector<double>, kNumOutcomes> outcomes;
  for (const RunRecord& r : runs) {
    if (r.setting != setting || r.model != model || r.scripted) continue;
    m.runs.push_back(&r);
    if (r.evaluated) srs.push_back(r.eval_sr);
    if (r.evaluated && r.has_spl) {
      spls.push_back(r.eval_spl);
      lengths.push_back(r.eval_length);
    }
    if (r.evaluated && r.has_outcomes)
      for (size_t o = 0; o < outcomes.size(); ++o) outcomes[o].push_back(static_cast<double>(r.outcomes[o]));
    if (r.evaluated && r.has_goal_room) goal_room.push_back(r.goal_room_rate);
    steps.push_back(static_cast<double>(r.env_steps));
    walls.push_back(r.wall_s);
    if (r.steps_per_s > 0) speeds.push_back(r.steps_per_s);
    if (const int64_t k = steps_to_sr(r, sr_mark); k >= 0) reach.push_back(static_cast<double>(k));
  }
  m.sr = stats_of(srs);
  m.spl = stats_of(spls);
  m.length = stats_of(lengths);
  m.steps = stats_of(steps);
  m.wall = stats_of(walls);
  m.speed = stats_of(speeds);
  m.reach = stats_of(reach);
  m.goal_room = stats_of(goal_room);
  for (size_t o = 0; o < outcomes.size(); ++o) m.outcomes[o] = stats_of(outcomes[o]);
  return m;
}

}  // namespace relnav::experiments
