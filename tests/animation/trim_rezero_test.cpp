#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "animation/rezero.h"
#include "animation/trim.h"
#include "core/errors.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Two sensors "a" and "b", frames at k / 4 s: a = 10 k, b = 100 − k.
GloveTake quarter_take(std::size_t frames) {
  GloveTake take;
  take.name = "take";
  take.sensors = {"a", "b"};
  for (std::size_t k = 0; k < frames; ++k) take.times_s.push_back(double(k) * 0.25);
  for (std::size_t k = 0; k < frames; ++k) take.values.push_back(10.0 * double(k));
  for (std::size_t k = 0; k < frames; ++k) take.values.push_back(100.0 - double(k));
  return take;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

TEST(Trim, KeepsTheFramesInsideTheWindowInclusive) {
  const GloveTake take = quarter_take(11);  // 0 .. 2.5 s
  const GloveTake out = trim(take, 0.5, 1.5);
  EXPECT_EQ(out.name, "take");
  EXPECT_EQ(out.sensors, take.sensors);
  EXPECT_EQ(out.times_s,
            (std::vector<double>{0.5, 0.75, 1.0, 1.25, 1.5}));  // times kept as they are
  ASSERT_EQ(out.values.size(), 10u);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(out.at(k, 0), 10.0 * double(k + 2));
    EXPECT_EQ(out.at(k, 1), 100.0 - double(k + 2));
  }
}

TEST(Trim, WindowBetweenSamplesAndSinglePointWindows) {
  const GloveTake take = quarter_take(11);
  EXPECT_EQ(trim(take, 0.6, 1.4).times_s, (std::vector<double>{0.75, 1.0, 1.25}));
  const GloveTake one = trim(take, 1.0, 1.0);
  ASSERT_EQ(one.frame_count(), 1u);
  EXPECT_EQ(one.at(0, 0), 40.0);
  EXPECT_EQ(one.at(0, 1), 96.0);
  EXPECT_EQ(trim(take, -5.0, 100.0).times_s, take.times_s);  // wider than the take: all of it
  EXPECT_EQ(trim(take, 2.5, 9.0).times_s, (std::vector<double>{2.5}));
}

TEST(Trim, RepeatedTimeStampsOnTheEdgesAreKeptWhole) {
  GloveTake take = quarter_take(6);
  take.times_s = {0.0, 0.5, 0.5, 1.0, 1.0, 1.5};
  const GloveTake out = trim(take, 0.5, 1.0);
  EXPECT_EQ(out.times_s, (std::vector<double>{0.5, 0.5, 1.0, 1.0}));
  EXPECT_EQ(out.at(0, 0), 10.0);
  EXPECT_EQ(out.at(3, 0), 40.0);
}

TEST(Trim, WindowWithoutAFrameIsAnInputError) {
  const GloveTake take = quarter_take(11);
  EXPECT_INPUT_ERROR(trim(take, 3.0, 4.0), "take:time:", "trim window 3 .. 4 s holds no frame",
                     "the take spans 0 .. 2.5 s");
  EXPECT_INPUT_ERROR(trim(take, 0.3, 0.4), "take:time:", "holds no frame");  // between two samples
  EXPECT_INPUT_ERROR(trim(take, -1.0, -0.5), "take:time:", "holds no frame");
  GloveTake empty;
  empty.name = "empty";
  empty.sensors = {"a"};
  EXPECT_INPUT_ERROR(trim(empty, 0.0, 1.0), "empty:time:", "holds no frame");
}

TEST(Rezero, OffsetsMakeTheWindowMedianEqualTheReference) {
  GloveTake take = quarter_take(12);
  // Window 0.5 .. 1.5 s: frames 2 .. 6. a: 20 30 40 50 60 with frame 4 a dropout -> even count.
  take.values[4] = kNaN;
  // b: make the window values unsorted and lopsided: 98 97 96 95 94 -> 98 10 96 95 200
  take.values[12 + 3] = 10.0;
  take.values[12 + 6] = 200.0;
  const GloveTake before = take;
  const std::vector<double> reference = {131.0, 42.5};
  const std::vector<double> offsets = rezero(take, 0.5, 1.5, reference);
  ASSERT_EQ(offsets.size(), 2u);
  EXPECT_EQ(offsets[0],
            131.0 - 0.5 * (30.0 + 50.0));  // median of 20 30 50 60: mean of the middle two
  EXPECT_EQ(offsets[1], 42.5 - 96.0);      // median of 98 10 96 95 200
  for (std::size_t s = 0; s < 2; ++s) {
    std::vector<double> window;
    for (std::size_t k = 2; k <= 6; ++k) {
      if (std::isfinite(take.at(k, s))) window.push_back(take.at(k, s));
    }
    EXPECT_EQ(median(window), reference[s]) << s;
    // Every sample moves by the offset, inside the window or not; NaN stays NaN.
    for (std::size_t k = 0; k < take.frame_count(); ++k) {
      if (std::isnan(before.at(k, s))) {
        EXPECT_TRUE(std::isnan(take.at(k, s)));
      } else {
        EXPECT_EQ(take.at(k, s), before.at(k, s) + offsets[s]) << s << " " << k;
      }
    }
  }
  EXPECT_EQ(take.times_s, before.times_s);
}

TEST(Rezero, ValuesAreNotClampedToTheAdcRange) {
  GloveTake take = quarter_take(5);
  const std::vector<double> offsets = rezero(take, 0.0, 0.0, std::vector<double>{250.0, 0.0});
  EXPECT_EQ(offsets[0], 250.0);
  EXPECT_EQ(take.at(4, 0), 290.0);
  EXPECT_EQ(offsets[1], -100.0);
  EXPECT_EQ(take.at(4, 1), -4.0);
}

TEST(Rezero, NaNReferenceLeavesItsSensorAsItIs) {
  // A sensor that drives no segment has no reference: offset 0, not even its window is read.
  GloveTake take = quarter_take(8);
  for (std::size_t k = 0; k < 8; ++k) take.values[k] = kNaN;  // a: no finite sample anywhere
  take.values[2] = 7.0;
  const GloveTake before = take;
  const std::vector<double> offsets = rezero(take, 0.0, 0.25, std::vector<double>{kNaN, 50.0});
  EXPECT_EQ(offsets, (std::vector<double>{0.0, 50.0 - 99.5}));
  EXPECT_EQ(take.at(2, 0), 7.0);
  for (std::size_t k = 0; k < 8; ++k) EXPECT_EQ(take.at(k, 1), before.at(k, 1) - 49.5) << k;
}

TEST(Rezero, EmptyWindowOrSensorWithoutAFiniteSampleIsAnInputError) {
  GloveTake take = quarter_take(11);
  const std::vector<double> reference = {0.0, 0.0};
  EXPECT_INPUT_ERROR(rezero(take, 5.0, 6.0, reference),
                     "take:time:", "re-zero window 5 .. 6 s holds no frame",
                     "the take spans 0 .. 2.5 s");
  for (std::size_t k = 2; k <= 4; ++k) take.values[11 + k] = kNaN;  // b over 0.5 .. 1 s
  EXPECT_INPUT_ERROR(rezero(take, 0.5, 1.0, reference),
                     "take:sensor 'b':", "no finite sample in the re-zero window 0.5 .. 1 s");
}

}  // namespace
}  // namespace glovebake
