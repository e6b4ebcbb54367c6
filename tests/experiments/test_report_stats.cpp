// The report's statistics (experiments/report_stats.h) and its plots' axis
// tics (report_writers.h), in process.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "experiments/report_stats.h"
#include "experiments/report_writers.h"

namespace relnav::experiments {
namespace {

RunRecord trained(const std::string& setting, const std::string& model, uint64_t seed, Curve curve) {
  RunRecord r;
  r.setting = setting;
  r.model = model;
  r.seed = seed;
  r.curve = std::move(curve);
  if (!r.curve.empty()) r.env_steps = r.curve.back().first;
  return r;
}

TEST(ReportStats, StatsOfKnownValues) {
  const Stats s = stats_of({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_EQ(s.n, 8);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.std, std::sqrt(32.0 / 7.0), 1e-12);  // sample std: n - 1
  EXPECT_DOUBLE_EQ(s.min, 2.0);
  EXPECT_DOUBLE_EQ(s.max, 9.0);

  const Stats three = stats_of({0.9, 0.8, 1.0});
  EXPECT_NEAR(three.mean, 0.9, 1e-12);
  EXPECT_NEAR(three.std, 0.1, 1e-12);
}

TEST(ReportStats, StatsOfOneValueHasNoSpreadAndOfNoneIsEmpty) {
  const Stats one = stats_of({3.5});
  EXPECT_EQ(one.n, 1);
  EXPECT_DOUBLE_EQ(one.mean, 3.5);
  EXPECT_DOUBLE_EQ(one.std, 0.0);
  EXPECT_DOUBLE_EQ(one.min, 3.5);
  EXPECT_DOUBLE_EQ(one.max, 3.5);
  const Stats none = stats_of({});
  EXPECT_EQ(none.n, 0);
  EXPECT_DOUBLE_EQ(none.mean, 0.0);
  EXPECT_DOUBLE_EQ(none.std, 0.0);
}

TEST(ReportStats, StepsToSrIsTheFirstCrossingOrMinusOne) {
  const RunRecord r = trained("s", "m", 1, {{100, 0.5}, {200, 0.9}, {300, 0.95}, {400, 0.7}});
  EXPECT_EQ(steps_to_sr(r, 0.9), 200);  // reaching the mark counts
  EXPECT_EQ(steps_to_sr(r, 0.5), 100);
  EXPECT_EQ(steps_to_sr(r, 0.91), 300);
  EXPECT_EQ(steps_to_sr(r, 0.99), -1);  // never reached
  EXPECT_EQ(steps_to_sr(trained("s", "m", 1, {}), 0.1), -1);
}

// Two seeds, the second shorter: marks up to the shortest run's end.
TEST(ReportStats, BandCurveIsMeanAndStdOverSeedsAtEvenMarks) {
  const RunRecord a = trained("s", "m", 1, {{100, 0.2}, {200, 0.4}, {300, 0.6}, {400, 0.8}});
  const RunRecord b = trained("s", "m", 2, {{100, 0.4}, {200, 0.6}});
  const BandCurve c = band_curve({&a, &b}, 2);
  ASSERT_EQ(c.steps, (std::vector<int64_t>{100, 200}));
  const double sd = std::sqrt(0.02);  // two values 0.2 apart: sample std 0.1414
  EXPECT_NEAR(c.mean[0], 0.3, 1e-12);
  EXPECT_NEAR(c.lo[0], 0.3 - sd, 1e-12);
  EXPECT_NEAR(c.hi[0], 0.3 + sd, 1e-12);
  EXPECT_NEAR(c.mean[1], 0.5, 1e-12);
  EXPECT_NEAR(c.lo[1], 0.5 - sd, 1e-12);
  EXPECT_NEAR(c.hi[1], 0.5 + sd, 1e-12);
}

TEST(ReportStats, BandCurveTakesEachSeedsLastValueAndClipsTheBand) {
  // At 100 only a has logged; at 200 a's value is still its 100's.
  const RunRecord a = trained("s", "m", 1, {{100, 1.0}, {400, 0.9}});
  const RunRecord b = trained("s", "m", 2, {{300, 0.6}, {400, 0.7}});
  const RunRecord empty = trained("s", "m", 3, {});  // no curve: no say in the end
  const BandCurve c = band_curve({&a, &b, &empty}, 4);
  ASSERT_EQ(c.steps, (std::vector<int64_t>{100, 200, 300, 400}));
  EXPECT_DOUBLE_EQ(c.mean[0], 1.0);
  EXPECT_DOUBLE_EQ(c.lo[0], 1.0);
  EXPECT_DOUBLE_EQ(c.hi[0], 1.0);
  EXPECT_DOUBLE_EQ(c.mean[1], 1.0);
  EXPECT_NEAR(c.mean[2], 0.8, 1e-12);
  EXPECT_DOUBLE_EQ(c.hi[2], 1.0);  // 0.8 + 0.283, clipped
  EXPECT_NEAR(c.lo[2], 0.8 - std::sqrt(0.08), 1e-12);
  EXPECT_NEAR(c.mean[3], 0.8, 1e-12);
  EXPECT_NEAR(c.hi[3], 0.8 + std::sqrt(0.02), 1e-12);
}

TEST(ReportStats, BandCurveOfTheSplCurveAndOfNothing) {
  RunRecord a = trained("s", "m", 1, {{100, 0.9}, {200, 0.9}});
  a.spl_curve = {{100, 0.1}, {200, 0.3}};
  const BandCurve spl = band_curve({&a}, 2, &RunRecord::spl_curve);
  EXPECT_EQ(spl.steps, (std::vector<int64_t>{100, 200}));
  EXPECT_EQ(spl.mean, (std::vector<double>{0.1, 0.3}));
  EXPECT_TRUE(band_curve({&a}, 0).steps.empty());
  const RunRecord none = trained("s", "m", 2, {});
  EXPECT_TRUE(band_curve({&none}, 10).steps.empty());
  EXPECT_TRUE(band_curve({}, 10).steps.empty());
}

TEST(ReportStats, ModelStatsGroupsOneModelsTrainedRunsOfOneSetting) {
  std::vector<RunRecord> runs;
  for (int s = 1; s <= 3; ++s) {
    RunRecord r = trained("nav", "rgbd", s, {{100, 0.5}, {200, s == 2 ? 0.8 : 0.95}});
    r.wall_s = 10.0 * s;
    r.evaluated = s != 3;
    r.eval_sr = 0.5 + 0.1 * s;
    r.has_spl = s == 1;
    r.eval_spl = 0.4;
    r.eval_length = 12;
    r.steps_per_s = s == 1 ? 0 : 100.0 * s;
    runs.push_back(r);
  }
  runs.push_back(trained("other", "rgbd", 1, {{100, 1.0}}));
  runs.push_back(trained("nav", "sg", 1, {{100, 1.0}}));
  RunRecord oracle = trained("nav", "rgbd", 0, {});
  oracle.scripted = true;
  oracle.evaluated = true;
  oracle.eval_sr = 1.0;
  runs.push_back(oracle);

  const ModelStats m = model_stats(runs, "nav", "rgbd", 0.9);
  ASSERT_EQ(m.runs.size(), 3u);
  EXPECT_EQ(m.sr.n, 2);  // seed 3 was not evaluated
  EXPECT_NEAR(m.sr.mean, 0.65, 1e-12);
  EXPECT_EQ(m.spl.n, 1);
  EXPECT_DOUBLE_EQ(m.length.mean, 12.0);
  EXPECT_DOUBLE_EQ(m.steps.mean, 200.0);
  EXPECT_DOUBLE_EQ(m.wall.mean, 20.0);
  EXPECT_EQ(m.speed.n, 2);  // seed 1 logged no speed
  EXPECT_DOUBLE_EQ(m.speed.mean, 250.0);
  EXPECT_EQ(m.reach.n, 2);  // seed 2 never reached 0.9
  EXPECT_DOUBLE_EQ(m.reach.mean, 200.0);
  EXPECT_TRUE(model_stats(runs, "nav", "none", 0.9).runs.empty());

  const SettingColumns nav = setting_columns(runs, "nav");
  EXPECT_TRUE(nav.spl);
  EXPECT_TRUE(nav.speed);
  EXPECT_TRUE(nav.sr_curve);
  EXPECT_FALSE(nav.spl_curve);  // no run logged an SPL curve
  EXPECT_FALSE(nav.reference);
  const SettingColumns other = setting_columns(runs, "other");
  EXPECT_FALSE(other.spl || other.speed || other.spl_curve);
}

}  // namespace
}  // namespace relnav::experiments

namespace relnav::experiments {
namespace {

// Every axis from a few steps to billions: 4 to 10 tics from 0, evenly
// spaced, none beyond the range, and no two with the same label.
TEST(StepAxisTicks, DistinctReadableLabelsAtEveryScale) {
  for (double max : {7.0, 64.0, 150.0, 999.0, 1000.0, 2000.0, 3500.0, 4096.0, 7300.0, 10000.0, 12345.0, 200000.0,
                     300032.0, 600032.0, 1e6, 2.5e6, 1.23e9}) {
    const auto tics = step_axis_ticks(max);
    ASSERT_GE(tics.size(), 4u) << max;
    EXPECT_LE(tics.size(), 11u) << max;  // 0 and 10 steps
    EXPECT_EQ(tics.front().first, 0.0);
    EXPECT_EQ(tics.front().second, "0");
    std::set<std::string> labels;
    for (size_t i = 0; i < tics.size(); ++i) {
      EXPECT_LE(tics[i].first, max * (1 + 1e-9)) << max;
      if (i > 1) {
        EXPECT_NEAR(tics[i].first - tics[i - 1].first, tics[1].first, 1e-9 * max) << max;
      }
      EXPECT_TRUE(labels.insert(tics[i].second).second) << max << ": '" << tics[i].second << "' twice";
      EXPECT_LE(tics[i].second.size(), 6u) << tics[i].second;
    }
  }
  EXPECT_EQ(step_axis_ticks(3500)[3].second, "1.5k");
  EXPECT_EQ(step_axis_ticks(300032).back().second, "300k");
  EXPECT_EQ(step_axis_ticks(2.5e6)[1].second, "0.25M");
  EXPECT_EQ(step_axis_ticks(64)[1].second, "10");
  EXPECT_EQ(step_axis_ticks(0).size(), 1u);
}

}  // namespace
}  // namespace relnav::experiments
