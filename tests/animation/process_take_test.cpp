#include "animation/process_take.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "animation/resample.h"
#include "animation/smooth.h"
#include "animation/trim.h"
#include "core/errors.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRateHz = 64.0;  // time stamps k / 64 are exact

// Sensors "a" and "b" at k / 64 s for 2 s: a = 10 + k, b = 200 − k.
GloveTake make_take(std::size_t frames = 129) {
  GloveTake take;
  take.name = "fist.glove.csv";
  take.sensors = {"a", "b"};
  for (std::size_t k = 0; k < frames; ++k) take.times_s.push_back(double(k) / kRateHz);
  for (std::size_t k = 0; k < frames; ++k) take.values.push_back(10.0 + double(k));
  for (std::size_t k = 0; k < frames; ++k) take.values.push_back(200.0 - double(k));
  return take;
}

double& at(GloveTake& take, std::size_t frame, std::size_t sensor) {
  return take.values[sensor * take.frame_count() + frame];
}

void expect_uniform(const ProcessedTake& out) {
  ASSERT_GT(out.fps, 0.0);
  for (std::size_t k = 0; k < out.uniform.frame_count(); ++k) {
    EXPECT_EQ(out.uniform.times_s[k], double(k) / out.fps) << k;
  }
  for (double v : out.uniform.values) ASSERT_FALSE(std::isnan(v));
}

TEST(ProcessTake, CleanUniformTakePassesThroughAtItsOwnRate) {
  const GloveTake take = make_take();
  const ProcessedTake out = process_take(take, {});
  EXPECT_EQ(out.fps, kRateHz);
  EXPECT_EQ(out.uniform.name, take.name);
  EXPECT_EQ(out.uniform.sensors, take.sensors);
  EXPECT_EQ(out.uniform.times_s, take.times_s);
  EXPECT_EQ(out.uniform.values, take.values);
  EXPECT_TRUE(out.rezero_offsets.empty());
  EXPECT_EQ(out.report.take, take.name);
  ASSERT_EQ(out.report.sensors.size(), 2u);
  EXPECT_TRUE(out.report.sensors[0].issues.empty());
  EXPECT_TRUE(out.report.sensors[1].issues.empty());
}

TEST(ProcessTake, FpsDefaultsToTheMedianRateOfTheTrimmedTake) {
  // 0 .. 1 s at 50 Hz, then 1 .. 3 s at 100 Hz: the whole take's median rate is 100 Hz, the
  // first second's 50 Hz.
  GloveTake take;
  take.name = "mixed";
  take.sensors = {"a"};
  for (int k = 0; k < 50; ++k) take.times_s.push_back(k * 0.02);
  for (int k = 0; k <= 200; ++k) take.times_s.push_back(1.0 + k * 0.01);
  for (double t : take.times_s) take.values.push_back(30.0 * t);
  const ProcessedTake whole = process_take(take, {});
  EXPECT_NEAR(whole.fps, 100.0, 1e-6);
  EXPECT_EQ(whole.uniform.frame_count(), 301u);
  expect_uniform(whole);
  StreamOptions first_second;
  first_second.trim = TimeWindow{0.0, 1.0};
  const ProcessedTake head = process_take(take, first_second);
  EXPECT_NEAR(head.fps, 50.0, 1e-6);
  EXPECT_EQ(head.uniform.frame_count(), 51u);
  expect_uniform(head);
  for (std::size_t k = 0; k < head.uniform.frame_count(); ++k) {
    EXPECT_NEAR(head.uniform.at(k, 0), 30.0 * double(k) / head.fps, 1e-9) << k;  // linear: exact
  }
  StreamOptions given;
  given.fps = 30.0;
  EXPECT_EQ(process_take(take, given).fps, 30.0);
}

TEST(ProcessTake, JitteredTakeWithRepeatsAndAFilledDropoutComesOutUniformWithoutNaN) {
  GloveTake take;
  take.name = "jitter";
  take.sensors = {"a"};
  for (int k = 0; k <= 120; ++k) take.times_s.push_back(k / 120.0 + (k % 4 == 1 ? 0.002 : 0.0));
  take.times_s[60] = take.times_s[59];  // a repeated stamp
  for (double t : take.times_s) take.values.push_back(100.0 + 50.0 * t);
  take.values[30] = take.values[31] = kNaN;
  StreamOptions options;
  options.fps = 60.0;
  const ProcessedTake out = process_take(take, options);
  EXPECT_EQ(out.uniform.frame_count(), 61u);
  expect_uniform(out);
  EXPECT_EQ(out.report.count(StreamIssueKind::dropout_filled), 1u);
  // A line in time: resampling, merging the repeat and filling the hole keep it a line.
  for (std::size_t k = 0; k < out.uniform.frame_count(); ++k) {
    EXPECT_NEAR(out.uniform.at(k, 0), 100.0 + 50.0 * double(k) / 60.0, 1e-9) << k;
  }
}

TEST(ProcessTake, RezeroWindowMayLieOutsideTheTrimWindow) {
  // Re-zero on the first 0.5 s (raw times), keep 1 .. 2 s: re-zeroing comes before the trim.
  GloveTake take = make_take();
  StreamOptions options;
  options.rezero = TimeWindow{0.0, 0.5};  // frames 0 .. 32: a median 26, b median 184
  options.trim = TimeWindow{1.0, 2.0};    // frames 64 .. 128
  const std::vector<double> reference = {100.0, 150.0};
  const ProcessedTake out = process_take(take, options, reference);
  ASSERT_EQ(out.rezero_offsets.size(), 2u);
  EXPECT_EQ(out.rezero_offsets[0], 100.0 - 26.0);
  EXPECT_EQ(out.rezero_offsets[1], 150.0 - 184.0);
  ASSERT_EQ(out.uniform.frame_count(), 65u);
  expect_uniform(out);
  for (std::size_t k = 0; k < 65; ++k) {
    EXPECT_EQ(out.uniform.at(k, 0), 10.0 + double(64 + k) + 74.0) << k;
    EXPECT_EQ(out.uniform.at(k, 1), 200.0 - double(64 + k) - 34.0) << k;
  }
}

TEST(ProcessTake, RezeroSeesTheRepairedValues) {
  // a = 10 + 10 k with frame 1 a dropout. Window frames 0 .. 3: repaired first, 10 20 30 40,
  // median 25 (re-zeroing the raw values would give the median of 10 30 40 = 30).
  GloveTake take = make_take();
  for (std::size_t k = 0; k < take.frame_count(); ++k) at(take, k, 0) = 10.0 + 10.0 * double(k);
  at(take, 1, 0) = kNaN;
  StreamOptions options;
  options.rezero = TimeWindow{0.0, 3.0 / kRateHz};
  const ProcessedTake out = process_take(take, options, std::vector<double>{0.0, 0.0});
  EXPECT_EQ(out.rezero_offsets[0], -25.0);
  EXPECT_EQ(out.uniform.at(1, 0), -5.0);
}

TEST(ProcessTake, SmoothingRunsOnTheUniformTakeAfterTrimAndResample) {
  GloveTake take = make_take();
  for (std::size_t k = 0; k < take.frame_count(); ++k)
    at(take, k, 0) += double((k * 7) % 3);  // jitter
  StreamOptions options;
  options.trim = TimeWindow{0.25, 1.75};
  options.fps = 48.0;
  options.smooth = OneEuroOptions{4.0, 0.01, 1.0};
  const ProcessedTake out = process_take(take, options);
  const GloveTake expected = smooth(resample(trim(take, 0.25, 1.75), 48.0), 48.0, *options.smooth);
  EXPECT_EQ(out.uniform.times_s, expected.times_s);
  EXPECT_EQ(out.uniform.values, expected.values);
  expect_uniform(out);
}

TEST(ProcessTake, UnfillableDropoutIsAnInputErrorNamingTakeFrameAndSensor) {
  GloveTake take = make_take();
  for (std::size_t k = 40; k < 60; ++k) at(take, k, 1) = kNaN;  // 21 / 64 s hole
  EXPECT_INPUT_ERROR(process_take(take, {}),
                     "fist.glove.csv:frame 40, sensor 'b':", "dropout of 20 samples",
                     "from 0.625 to 0.921875 s", "--max-gap");
  StreamOptions wider;
  wider.repair_options.max_gap_s = 0.5;
  const ProcessedTake out = process_take(take, wider);
  EXPECT_EQ(out.report.count(StreamIssueKind::dropout_filled), 1u);
  for (std::size_t k = 40; k < 60; ++k)
    EXPECT_NEAR(out.uniform.at(k, 1), 200.0 - double(k), 1e-9) << k;  // a line

  GloveTake start = make_take();
  at(start, 0, 0) = at(start, 1, 0) = kNaN;
  EXPECT_INPUT_ERROR(process_take(start, {}), "fist.glove.csv:frame 0, sensor 'a':", "at the start",
                     "--trim");
  GloveTake end = make_take();
  at(end, 128, 1) = kNaN;
  EXPECT_INPUT_ERROR(process_take(end, {}), "fist.glove.csv:frame 128, sensor 'b':", "at the end",
                     "--trim");
}

TEST(ProcessTake, TrimmingOffAnUnfillableDropoutLetsTheTakeThrough) {
  // The error's own advice ("cut it off with --trim") has to work.
  GloveTake take = make_take();
  at(take, 0, 0) = at(take, 1, 0) = kNaN;                         // at the start
  for (std::size_t k = 100; k < 129; ++k) at(take, k, 1) = kNaN;  // at the end
  StreamOptions options;
  options.trim = TimeWindow{0.25, 1.5};  // frames 16 .. 96
  const ProcessedTake out = process_take(take, options);
  EXPECT_EQ(out.uniform.frame_count(), 81u);
  expect_uniform(out);
  EXPECT_EQ(out.uniform.at(0, 0), 26.0);
  EXPECT_EQ(out.report.count(StreamIssueKind::dropout), 2u);  // still reported, in raw frames
  // A window that keeps part of a dropout still fails.
  options.trim = TimeWindow{0.0, 1.0};
  EXPECT_INPUT_ERROR(process_take(take, options), "frame 0, sensor 'a'", "at the start");
  options.trim = TimeWindow{0.5, 2.0};
  EXPECT_INPUT_ERROR(process_take(take, options), "frame 100, sensor 'b'", "at the end");
}

TEST(ProcessTake, WithoutRepairANaNOrDecreasingTimeIsAnInputError) {
  StreamOptions off;
  off.repair = false;
  GloveTake take = make_take();
  at(take, 5, 1) = kNaN;  // repair would fill this one
  EXPECT_NO_THROW(process_take(take, {}));
  EXPECT_INPUT_ERROR(process_take(take, off), "fist.glove.csv:frame 5, sensor 'b':", "--no-repair");
  GloveTake back = make_take();
  back.times_s[7] = back.times_s[5];
  EXPECT_INPUT_ERROR(process_take(back, off), "fist.glove.csv:frame 7:", "time goes back");
  EXPECT_INPUT_ERROR(process_take(back, {}), "fist.glove.csv:frame 7:", "time goes back");
  // Without repair a glitch stays in.
  GloveTake spiky = make_take();
  at(spiky, 50, 0) = 250.0;
  const ProcessedTake raw = process_take(spiky, off);
  EXPECT_EQ(raw.uniform.at(50, 0), 250.0);
  ASSERT_EQ(raw.report.sensors.size(), 2u);
  EXPECT_TRUE(raw.report.sensors[0].issues.empty());
  EXPECT_EQ(process_take(spiky, {}).uniform.at(50, 0), 61.0);
}

TEST(ProcessTake, NoRateOrEmptyWindowsAreInputErrors) {
  GloveTake still = make_take(3);
  still.times_s = {0.5, 0.5, 0.5};
  EXPECT_INPUT_ERROR(process_take(still, {}), "fist.glove.csv:time:", "--fps");
  StreamOptions given;
  given.fps = 60.0;
  const ProcessedTake one = process_take(still, given);
  EXPECT_EQ(one.uniform.frame_count(), 1u);
  EXPECT_EQ(one.uniform.at(0, 0), 11.0);  // the repeats' mean

  StreamOptions late;
  late.trim = TimeWindow{5.0, 6.0};
  EXPECT_INPUT_ERROR(process_take(make_take(), late), "fist.glove.csv:time:", "trim window");
  StreamOptions nowhere;
  nowhere.rezero = TimeWindow{5.0, 6.0};
  EXPECT_INPUT_ERROR(process_take(make_take(), nowhere, std::vector<double>{0.0, 0.0}),
                     "fist.glove.csv:time:", "re-zero window");
}

}  // namespace
}  // namespace glovebake
