#include "animation/repair.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "core/errors.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// 64 Hz: every time stamp k / 64 and every hole length is exact in binary, so interpolated
// values and the "at most max_gap_s" boundary can be compared exactly.
constexpr double kRateHz = 64.0;

// One sensor per column, times k / kRateHz.
GloveTake make_take(std::vector<std::vector<double>> columns,
                    std::vector<std::string> sensors = {}) {
  GloveTake take;
  take.name = "take";
  const std::size_t n = columns.front().size();
  for (std::size_t s = 0; s < columns.size(); ++s) {
    take.sensors.push_back(s < sensors.size() ? sensors[s] : "s" + std::to_string(s));
    take.values.insert(take.values.end(), columns[s].begin(), columns[s].end());
  }
  for (std::size_t k = 0; k < n; ++k) take.times_s.push_back(double(k) / kRateHz);
  return take;
}

std::vector<double> ramp(std::size_t n, double start = 5.0, double step = 2.0) {
  std::vector<double> v;
  for (std::size_t k = 0; k < n; ++k) v.push_back(start + step * double(k));
  return v;
}

void expect_issue(const StreamIssue& issue, StreamIssueKind kind, std::size_t first_frame,
                  std::size_t count) {
  EXPECT_EQ(issue.kind, kind) << issue_name(issue.kind);
  EXPECT_EQ(issue.first_frame, first_frame);
  EXPECT_EQ(issue.count, count);
  EXPECT_EQ(issue.t0_s, double(first_frame) / kRateHz);
  EXPECT_EQ(issue.t1_s, double(first_frame + count - 1) / kRateHz);
}

TEST(Repair, ShortDropoutInARampIsFilledWithTheRampValues) {
  const std::vector<double> truth = ramp(20);
  std::vector<double> holed = truth;
  holed[7] = holed[8] = holed[9] = kNaN;  // hole: t6 .. t10 = 4 / 64 s <= 0.1 s
  GloveTake take = make_take({holed, truth}, {"index_mcp", "thumb_roll"});
  const StreamReport report = repair(take);
  EXPECT_EQ(report.take, "take");
  ASSERT_EQ(report.sensors.size(), 2u);
  EXPECT_EQ(report.sensors[0].sensor, "index_mcp");
  EXPECT_EQ(report.sensors[1].sensor, "thumb_roll");
  for (std::size_t k = 0; k < truth.size(); ++k) EXPECT_EQ(take.at(k, 0), truth[k]) << k;
  ASSERT_EQ(report.sensors[0].issues.size(), 1u);
  expect_issue(report.sensors[0].issues[0], StreamIssueKind::dropout_filled, 7, 3);
  EXPECT_TRUE(report.sensors[1].issues.empty());
  EXPECT_EQ(report.count(StreamIssueKind::dropout_filled), 1u);
  EXPECT_EQ(report.samples(StreamIssueKind::dropout_filled), 3u);
  EXPECT_EQ(report.count(StreamIssueKind::dropout), 0u);
  EXPECT_FALSE(report.has_errors());
}

TEST(Repair, HoleOfExactlyMaxGapIsFilledOneSampleLongerIsNot) {
  RepairOptions options;
  options.max_gap_s = 4.0 / kRateHz;  // the hole of a 3-sample run
  std::vector<double> v = ramp(30);
  v[5] = v[6] = v[7] = kNaN;             // hole t4 .. t8: exactly max_gap_s
  v[15] = v[16] = v[17] = v[18] = kNaN;  // hole t14 .. t19: 5 / 64 s
  GloveTake take = make_take({v});
  const StreamReport report = repair(take, options);
  EXPECT_EQ(take.at(6, 0), ramp(30)[6]);
  for (std::size_t k = 15; k <= 18; ++k) EXPECT_TRUE(std::isnan(take.at(k, 0))) << k;
  ASSERT_EQ(report.sensors[0].issues.size(), 2u);
  expect_issue(report.sensors[0].issues[0], StreamIssueKind::dropout_filled, 5, 3);
  expect_issue(report.sensors[0].issues[1], StreamIssueKind::dropout, 15, 4);
  EXPECT_TRUE(report.has_errors());
}

TEST(Repair, LongDropoutStaysNaNAndIsAnError) {
  std::vector<double> v = ramp(40);
  for (std::size_t k = 10; k < 20; ++k) v[k] = kNaN;  // hole 11 / 64 s > 0.1 s
  GloveTake take = make_take({v});
  const StreamReport report = repair(take);
  for (std::size_t k = 10; k < 20; ++k) EXPECT_TRUE(std::isnan(take.at(k, 0))) << k;
  EXPECT_EQ(take.at(9, 0), v[9]);
  EXPECT_EQ(take.at(20, 0), v[20]);
  ASSERT_EQ(report.sensors[0].issues.size(), 1u);
  expect_issue(report.sensors[0].issues[0], StreamIssueKind::dropout, 10, 10);
  EXPECT_EQ(report.count(StreamIssueKind::dropout), 1u);
  EXPECT_EQ(report.samples(StreamIssueKind::dropout), 10u);
  EXPECT_TRUE(report.has_errors());
}

TEST(Repair, DropoutsAtTheStartAndEndAreNotFilled) {
  std::vector<double> v = ramp(12);
  v[0] = kNaN;  // one sample, but nothing before it
  v[11] = kNaN;
  GloveTake take = make_take({v});
  const StreamReport report = repair(take);
  EXPECT_TRUE(std::isnan(take.at(0, 0)));
  EXPECT_TRUE(std::isnan(take.at(11, 0)));
  ASSERT_EQ(report.sensors[0].issues.size(), 2u);
  expect_issue(report.sensors[0].issues[0], StreamIssueKind::dropout, 0, 1);
  expect_issue(report.sensors[0].issues[1], StreamIssueKind::dropout, 11, 1);
  EXPECT_TRUE(report.has_errors());
}

TEST(Repair, MaxGapZeroFillsNothingEvenBetweenRepeatedTimeStamps) {
  // A hole between two samples with the same time stamp has length 0; 0 still fills nothing.
  GloveTake take = make_take({{0, 10, kNaN, 30, 40}});
  take.times_s = {0.0, 0.25, 0.25, 0.25, 0.5};
  RepairOptions options;
  options.max_gap_s = 0.0;
  GloveTake copy = take;
  const StreamReport report = repair(copy, options);
  EXPECT_TRUE(std::isnan(copy.at(2, 0)));
  ASSERT_EQ(report.sensors[0].issues.size(), 1u);
  EXPECT_EQ(report.sensors[0].issues[0].kind, StreamIssueKind::dropout);
  // With the default gap, repeated stamps around the hole interpolate by sample index.
  const StreamReport filled = repair(take);
  EXPECT_EQ(take.at(2, 0), 20.0);
  EXPECT_EQ(take.times_s, (std::vector<double>{0.0, 0.25, 0.25, 0.25, 0.5}));  // times unchanged
  EXPECT_EQ(filled.count(StreamIssueKind::dropout_filled), 1u);
  EXPECT_FALSE(filled.has_errors());
}

std::vector<double> sine(std::size_t n) {
  // 1 Hz, 100 counts around 128: up to ~10 counts per sample at 64 Hz.
  std::vector<double> v;
  for (std::size_t k = 0; k < n; ++k)
    v.push_back(128.0 + 100.0 * std::sin(2.0 * std::numbers::pi * double(k) / kRateHz));
  return v;
}

TEST(Repair, SingleSampleSpikeOnASineIsReplacedByTheMedianOf3) {
  const std::vector<double> clean = sine(128);
  std::vector<double> v = clean;
  const std::size_t f = 40;
  v[f] += 120.0;
  GloveTake take = make_take({v});
  const StreamReport report = repair(take);
  EXPECT_EQ(take.at(f, 0), std::max(clean[f - 1], clean[f + 1]));  // median of (a, spike, b)
  for (std::size_t k = 0; k < clean.size(); ++k) {
    if (k != f) {
      EXPECT_EQ(take.at(k, 0), clean[k]) << k;
    }
  }
  ASSERT_EQ(report.sensors[0].issues.size(), 1u);
  expect_issue(report.sensors[0].issues[0], StreamIssueKind::spike, f, 1);
  EXPECT_FALSE(report.has_errors());
}

TEST(Repair, CleanSineAndGenuineStepsAreNotSpikes) {
  // The sine's peaks, and an edge of 150 counts within one sample (with a little jitter on
  // both sides), are real motion: nothing flagged, nothing changed.
  std::vector<double> v = sine(128);
  for (std::size_t k = 0; k < 40; ++k) v.push_back((k < 20 ? 50.0 : 200.0) + double((k * 7) % 3));
  GloveTake take = make_take({v});
  const StreamReport report = repair(take);
  EXPECT_TRUE(report.sensors[0].issues.empty());
  for (std::size_t k = 0; k < v.size(); ++k) EXPECT_EQ(take.at(k, 0), v[k]) << k;
}

TEST(Repair, QuantisationStepsAreNotSpikesButAGlitchBeyondTheFloorIs) {
  // At rest the local variation is 0 or 1 count: spike_min_counts (4) is the floor.
  std::vector<double> v(60, 100.0);
  v[10] = 101.0;  // one-count flicker
  v[20] = 99.0;
  v[30] = 104.0;  // 4 counts: not more than the floor
  v[45] = 105.0;  // 5 counts: a spike
  GloveTake take = make_take({v});
  const StreamReport report = repair(take);
  ASSERT_EQ(report.sensors[0].issues.size(), 1u);
  expect_issue(report.sensors[0].issues[0], StreamIssueKind::spike, 45, 1);
  EXPECT_EQ(take.at(10, 0), 101.0);
  EXPECT_EQ(take.at(30, 0), 104.0);
  EXPECT_EQ(take.at(45, 0), 100.0);

  RepairOptions off;
  off.spike_threshold = 0.0;
  GloveTake untouched = make_take({v});
  EXPECT_EQ(repair(untouched, off).count(StreamIssueKind::spike), 0u);
  EXPECT_EQ(untouched.at(45, 0), 105.0);
}

TEST(Repair, SpikesAreJudgedOnFiniteRawTriplesBeforeDropoutsAreFilled) {
  // Frame 11 is a glitch but its left neighbour is a dropout: not judged, and the fill of
  // frame 10 interpolates towards the glitch value (spikes first, then filling).
  std::vector<double> v(30, 100.0);
  for (std::size_t k = 0; k < v.size(); ++k) v[k] += double(k % 2);  // keep it from being stuck
  v[10] = kNaN;
  v[11] = 180.0;
  GloveTake take = make_take({v});
  const StreamReport report = repair(take);
  EXPECT_EQ(report.count(StreamIssueKind::spike), 0u);
  EXPECT_EQ(take.at(11, 0), 180.0);
  EXPECT_EQ(take.at(10, 0), 0.5 * (v[9] + 180.0));
}

TEST(Repair, StuckRunLongerThanStuckSIsReportedShorterIsNot) {
  // A ramp with three flat stretches: 3 s (reported), exactly 2 s and 1.5 s (not: "longer").
  std::vector<double> v;
  double level = 0.0;
  const auto add_ramp = [&](std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) v.push_back(level += 1.0);
  };
  // With the ramp sample before it (same value), the identical run spans `seconds`.
  const auto add_flat = [&](double seconds) {
    for (std::size_t k = 0; k < std::size_t(seconds * kRateHz); ++k) v.push_back(level);
  };
  add_ramp(64);
  const std::size_t long_first = v.size();
  add_flat(3.0);
  add_ramp(10);
  add_flat(2.0);
  add_ramp(10);
  add_flat(1.5);
  add_ramp(10);
  GloveTake take = make_take({v});
  const std::vector<double> before = take.values;
  const StreamReport report = repair(take);
  ASSERT_EQ(report.sensors[0].issues.size(), 1u);
  // The run starts at the last ramp sample: frames 63 .. 255, t = 63/64 .. 255/64 s.
  expect_issue(report.sensors[0].issues[0], StreamIssueKind::stuck, long_first - 1, 3 * 64 + 1);
  EXPECT_EQ(take.values, before);  // reported, not changed
  EXPECT_FALSE(report.has_errors());

  RepairOptions off;
  off.stuck_s = 0.0;
  GloveTake again = make_take({v});
  EXPECT_EQ(repair(again, off).count(StreamIssueKind::stuck), 0u);
}

TEST(Repair, SaturationAtTheAdcLimitsIsReportedPerRun) {
  std::vector<double> v = ramp(20, 40.0, 10.0);
  v[0] = v[1] = 0.0;              // at adc_min
  v[10] = v[11] = v[12] = 255.0;  // at adc_max
  v[19] = 300.0;                  // beyond it
  GloveTake take = make_take({v});
  RepairOptions options;
  options.adc_min = 0.0;
  options.adc_max = 255.0;
  const StreamReport report = repair(take, options);
  const auto& issues = report.sensors[0].issues;
  ASSERT_EQ(issues.size(), 3u);
  // v[13..18] = 170 .. 220 stay below the limit.
  expect_issue(issues[0], StreamIssueKind::saturated_low, 0, 2);
  expect_issue(issues[1], StreamIssueKind::saturated_high, 10, 3);
  expect_issue(issues[2], StreamIssueKind::saturated_high, 19, 1);
  EXPECT_EQ(take.values, v);  // reported, not changed
  EXPECT_EQ(report.samples(StreamIssueKind::saturated_high), 4u);
  EXPECT_FALSE(report.has_errors());
  // Off by default (NaN limits).
  GloveTake again = make_take({v});
  EXPECT_TRUE(repair(again).sensors[0].issues.empty());
}

TEST(Repair, IssuesAreSortedByKindThenFrameAndCountedOverSensors) {
  std::vector<double> a = ramp(64, 10.0, 1.0);
  a[50] = 255.0;  // a spike: replaced by the median before the saturation check
  a[30] = kNaN;   // filled
  a[5] = 0.0;     // spike, replaced: not saturated any more
  std::vector<double> b = ramp(64, 10.0, 1.0);
  b[60] = b[61] = b[62] = b[63] = kNaN;  // at the end: unfilled
  b[2] = kNaN;
  GloveTake take = make_take({a, b});
  RepairOptions options;
  options.adc_min = 0.0;
  options.adc_max = 255.0;
  const StreamReport report = repair(take, options);
  const auto& ia = report.sensors[0].issues;
  ASSERT_EQ(ia.size(), 3u);
  expect_issue(ia[0], StreamIssueKind::dropout_filled, 30, 1);
  expect_issue(ia[1], StreamIssueKind::spike, 5, 1);
  expect_issue(ia[2], StreamIssueKind::spike, 50, 1);
  EXPECT_EQ(take.at(5, 0), 14.0);
  EXPECT_EQ(take.at(50, 0), 61.0);
  const auto& ib = report.sensors[1].issues;
  ASSERT_EQ(ib.size(), 2u);
  expect_issue(ib[0], StreamIssueKind::dropout_filled, 2, 1);
  expect_issue(ib[1], StreamIssueKind::dropout, 60, 4);
  EXPECT_EQ(report.count(StreamIssueKind::dropout_filled), 2u);
  EXPECT_EQ(report.count(StreamIssueKind::spike), 2u);
  EXPECT_EQ(report.count(StreamIssueKind::saturated_high), 0u);
  EXPECT_EQ(report.samples(StreamIssueKind::dropout), 4u);
  EXPECT_TRUE(report.has_errors());
}

TEST(Repair, IssueNames) {
  EXPECT_STREQ(issue_name(StreamIssueKind::dropout_filled), "dropout (filled)");
  EXPECT_STREQ(issue_name(StreamIssueKind::dropout), "dropout");
  EXPECT_STREQ(issue_name(StreamIssueKind::spike), "spike");
  EXPECT_STREQ(issue_name(StreamIssueKind::stuck), "stuck");
  EXPECT_STREQ(issue_name(StreamIssueKind::saturated_low), "saturated (min)");
  EXPECT_STREQ(issue_name(StreamIssueKind::saturated_high), "saturated (max)");
}

TEST(Repair, DecreasingOrNonFiniteTimeIsAnInputErrorNamingTheFrame) {
  GloveTake take = make_take({{1, 2, 3, 4}});
  take.times_s = {0.0, 0.1, 0.1, 0.05};  // the repeat is fine, going back is not
  EXPECT_INPUT_ERROR(repair(take), "take:frame 3:", "time goes back", "must not decrease");
  take.times_s = {0.0, kNaN, 0.2, 0.3};
  EXPECT_INPUT_ERROR(repair(take), "take:frame 1:", "not finite");
  take.times_s = {0.0, 0.1, 0.2, std::numeric_limits<double>::infinity()};
  EXPECT_INPUT_ERROR(repair(take), "take:frame 3:", "not finite");
  take.times_s = {0.0, 0.1, 0.1, 0.2};
  EXPECT_NO_THROW(repair(take));
}

TEST(Repair, EmptyAndTinyTakes) {
  GloveTake empty;
  empty.name = "empty";
  empty.sensors = {"a"};
  const StreamReport report = repair(empty);
  ASSERT_EQ(report.sensors.size(), 1u);
  EXPECT_TRUE(report.sensors[0].issues.empty());
  GloveTake two = make_take({{kNaN, 3.0}});
  const StreamReport r2 = repair(two);
  ASSERT_EQ(r2.sensors[0].issues.size(), 1u);
  expect_issue(r2.sensors[0].issues[0], StreamIssueKind::dropout, 0, 1);
}

}  // namespace
}  // namespace glovebake
