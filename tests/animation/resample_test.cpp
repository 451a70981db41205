#include "animation/resample.h"

#include <gtest/gtest.h>

#include <cmath>

namespace glovebake {
namespace {

GloveTake make_take(std::vector<double> times, std::vector<double> values) {
  GloveTake take;
  take.name = "t";
  take.sensors = {"s"};
  take.times_s = std::move(times);
  take.values = std::move(values);
  return take;
}

TEST(Resample, UniformTakeAtItsOwnRateIsUnchanged) {
  std::vector<double> times, values;
  for (int k = 0; k < 50; ++k)
    times.push_back(k / 120.0), values.push_back(std::sin(k * 0.1) * 100);
  const GloveTake take = make_take(times, values);
  EXPECT_NEAR(median_rate_hz(take), 120.0, 1e-9);
  const GloveTake out = resample(take, 120.0);
  ASSERT_EQ(out.frame_count(), 50u);
  for (int k = 0; k < 50; ++k) {
    EXPECT_EQ(out.times_s[k], k / 120.0);
    EXPECT_NEAR(out.at(k, 0), values[k], 1e-9);
  }
}

TEST(Resample, JitteredLinearSignalIsInterpolatedExactly) {
  // A linear signal sampled at jittered times comes back exact on the uniform grid.
  std::vector<double> times, values;
  for (int k = 0; k <= 100; ++k) {
    const double t = 5.0 + k * 0.01 + (k % 3 == 1 ? 0.003 : 0.0) * (k < 100);
    times.push_back(t);
    values.push_back(3.0 * t - 2.0);
  }
  const GloveTake out = resample(make_take(times, values), 100.0);
  ASSERT_EQ(out.frame_count(), 101u);
  EXPECT_EQ(out.times_s.front(), 0.0);  // starts at zero
  for (std::size_t k = 0; k < out.frame_count(); ++k) {
    EXPECT_NEAR(out.at(k, 0), 3.0 * (5.0 + k / 100.0) - 2.0, 1e-9) << k;
  }
}

TEST(Resample, RepeatedTimestampsAreMergedAndDropoutsStayLocal) {
  const double nan = std::nan("");
  const GloveTake take = make_take({0.0, 0.1, 0.1, 0.2, 0.3, 0.4}, {0, 10, 20, nan, 30, 40});
  EXPECT_NEAR(median_rate_hz(take), 10.0, 1e-9);
  const GloveTake out = resample(take, 20.0);
  ASSERT_EQ(out.frame_count(), 9u);
  EXPECT_NEAR(out.at(1, 0), 7.5, 1e-12);  // between 0 and the merged 15
  EXPECT_NEAR(out.at(2, 0), 15.0, 1e-12);
  EXPECT_TRUE(std::isnan(out.at(3, 0)));  // next to the dropout
  EXPECT_TRUE(std::isnan(out.at(4, 0)));  // on it
  EXPECT_TRUE(std::isnan(out.at(5, 0)));
  EXPECT_NEAR(out.at(6, 0), 30.0, 1e-12);
  EXPECT_NEAR(out.at(7, 0), 35.0, 1e-12);
  EXPECT_NEAR(out.at(8, 0), 40.0, 1e-12);
}

TEST(Resample, SingleSampleGivesOneFrame) {
  const GloveTake out = resample(make_take({2.0}, {7.0}), 60.0);
  ASSERT_EQ(out.frame_count(), 1u);
  EXPECT_EQ(out.at(0, 0), 7.0);
  EXPECT_EQ(median_rate_hz(make_take({2.0}, {7.0})), 0.0);
}

}  // namespace
}  // namespace glovebake
