// A take's own rate as a key rate: the median step snapped to a common rate within 0.1 %, else
// 4 significant digits, with the steps' jitter (issue 14: "DataRate 120.00000000000043", a
// 90 Hz file written with 5 decimals measured as 90.009 Hz).

#include "animation/take_rate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "animation/resample.h"

namespace glovebake {
namespace {

TEST(TakeRate, SnapsWithinATenthOfAPercentElseFourDigits) {
  bool snapped = false;
  EXPECT_EQ(snap_rate_hz(120.00000000000043, &snapped), 120.0);
  EXPECT_TRUE(snapped);
  EXPECT_EQ(snap_rate_hz(90.0009, &snapped), 90.0);
  EXPECT_EQ(snap_rate_hz(90.009, &snapped), 90.0);  // 0.01 %
  EXPECT_EQ(snap_rate_hz(59.95, &snapped), 60.0);   // 0.083 %
  EXPECT_TRUE(snapped);
  EXPECT_EQ(snap_rate_hz(59.9, &snapped), 59.9);  // 0.17 %: not 60
  EXPECT_FALSE(snapped);
  EXPECT_EQ(snap_rate_hz(73.3425, &snapped), 73.34);
  EXPECT_FALSE(snapped);
  EXPECT_EQ(snap_rate_hz(1234.56), 1235.0);
  EXPECT_EQ(snap_rate_hz(0.123456), 0.1235);
  EXPECT_EQ(snap_rate_hz(999.4, &snapped), 1000.0);
  EXPECT_TRUE(snapped);
  EXPECT_EQ(snap_rate_hz(0.0, &snapped), 0.0);
  EXPECT_FALSE(snapped);
}

// Row k at k / 90 s written with 5 decimals, as a spreadsheet export gives it.
std::vector<double> ninety_hz_five_decimals(int rows) {
  std::vector<double> times;
  char text[32];
  for (int k = 0; k < rows; ++k) {
    std::snprintf(text, sizeof text, "%.5f", k / 90.0);
    times.push_back(std::strtod(text, nullptr));
  }
  return times;
}

TEST(TakeRate, NinetyHertzWithFiveDecimalsIsNinetyWithItsJitter) {
  const std::vector<double> times = ninety_hz_five_decimals(900);
  EXPECT_EQ(times[1], 0.01111);
  EXPECT_EQ(times[2], 0.02222);
  const TakeRate rate = measure_rate(times);
  EXPECT_NEAR(rate.median_hz, 1.0 / 0.01111, 1e-6);  // 90.009: the old key rate
  EXPECT_EQ(rate.rate_hz, 90.0);
  EXPECT_TRUE(rate.snapped);
  // Each stamp is within 5e-6 s of k / 90, so every step is within 1e-5 s of 1 / 90.
  EXPECT_GT(rate.jitter_ms, 0.0);
  EXPECT_LT(rate.jitter_ms, 0.01);
  EXPECT_NEAR(rate.max_step_ms, 11.12, 1e-9);
}

TEST(TakeRate, JitterAndLongestStepShowTheClock) {
  // 100 Hz with every other step 2 ms late and early, and one dropped frame.
  std::vector<double> times = {0.0};
  for (int k = 1; k < 200; ++k) times.push_back(times.back() + (k % 2 ? 0.012 : 0.008));
  times.push_back(times.back() + 0.020);
  const TakeRate rate = measure_rate(times);
  EXPECT_EQ(rate.rate_hz, snap_rate_hz(rate.median_hz));
  EXPECT_GT(rate.jitter_ms, 1.9);  // the ±2 ms steps
  EXPECT_NEAR(rate.max_step_ms, 20.0, 1e-9);
  // An exact clock has none.
  std::vector<double> exact;
  for (int k = 0; k < 50; ++k) exact.push_back(k * 0.25);
  const TakeRate four = measure_rate(exact);
  EXPECT_EQ(four.rate_hz, 4.0);
  EXPECT_EQ(four.jitter_ms, 0.0);
  EXPECT_EQ(measure_rate(std::vector<double>{1.0, 1.0}).rate_hz, 0.0);
}

}  // namespace
}  // namespace glovebake
