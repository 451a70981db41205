#include "animation/smooth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <vector>

namespace glovebake {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

GloveTake make_take(std::vector<std::vector<double>> columns, double fps) {
  GloveTake take;
  take.name = "take";
  for (std::size_t s = 0; s < columns.size(); ++s) {
    take.sensors.push_back("s" + std::to_string(s));
    take.values.insert(take.values.end(), columns[s].begin(), columns[s].end());
  }
  for (std::size_t k = 0; k < columns.front().size(); ++k) take.times_s.push_back(double(k) / fps);
  return take;
}

// A glove-like test signal: a slow bend with 1-count quantisation noise.
std::vector<double> noisy_bend(std::size_t n, double fps) {
  std::vector<double> v;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = double(k) / fps;
    v.push_back(std::round(120.0 + 60.0 * std::sin(2.0 * std::numbers::pi * 0.7 * t) +
                           double((k * 13) % 5) - 2.0));
  }
  return v;
}

TEST(Smooth, FirstSamplesFollowTheFormulaByHand) {
  // r = 10 Hz, min_cutoff 1 Hz, beta 0.5, d_cutoff 2 Hz; x = 0, 10, 30.
  //   alpha_d = 1 / (1 + 10 / (4π)) = 0.5568627241441778
  //   i = 1: d = 100, dy = 55.68627241441778, fc = 1 + 0.5 · dy = 28.84313620720889,
  //          alpha = 1 / (1 + 10 / (2π fc)) = 0.9477060663664258, y = 0 + alpha · 10
  //   i = 2: d = 200, dy = 55.686… + alpha_d (200 − 55.686…) = 136.04920788912588,
  //          fc = 69.02460394456294, alpha = 0.9774619636606893, y = y1 + alpha (30 − y1)
  const GloveTake out = smooth(make_take({{0.0, 10.0, 30.0}}, 10.0), 10.0, {1.0, 0.5, 2.0});
  ASSERT_EQ(out.frame_count(), 3u);
  EXPECT_EQ(out.at(0, 0), 0.0);
  EXPECT_NEAR(out.at(1, 0), 9.477060663664258, 1e-12);
  EXPECT_NEAR(out.at(2, 0), 29.537453247448195, 1e-12);
}

TEST(Smooth, KeepsNameSensorsAndTimes) {
  const GloveTake take = make_take({noisy_bend(50, 120.0), noisy_bend(50, 120.0)}, 120.0);
  const GloveTake out = smooth(take, 120.0, {});
  EXPECT_EQ(out.name, take.name);
  EXPECT_EQ(out.sensors, take.sensors);
  EXPECT_EQ(out.times_s, take.times_s);
  EXPECT_EQ(out.values.size(), take.values.size());
}

TEST(Smooth, ConstantInputStaysConstant) {
  const GloveTake take = make_take({std::vector<double>(200, 131.0)}, 120.0);
  const GloveTake out = smooth(take, 120.0, {0.5, 2.0, 1.0});
  for (std::size_t k = 0; k < out.frame_count(); ++k) EXPECT_EQ(out.at(k, 0), 131.0) << k;
}

TEST(Smooth, BetaZeroIsAFirstOrderLowPassAtMinCutoff) {
  const double fps = 120.0, fc = 3.0;
  const double a = 1.0 / (1.0 + fps / (2.0 * std::numbers::pi * fc));
  // Unit step after the first sample: y_i = 1 − (1 − a)^i.
  std::vector<double> step(60, 1.0);
  step[0] = 0.0;
  const GloveTake out = smooth(make_take({step}, fps), fps, {fc, 0.0, 1.0});
  for (std::size_t i = 0; i < step.size(); ++i) {
    EXPECT_NEAR(out.at(i, 0), 1.0 - std::pow(1.0 - a, double(i)), 1e-12) << i;
  }
  // Any input: the same recursion with the fixed alpha, whatever d_cutoff is.
  const std::vector<double> x = noisy_bend(240, fps);
  const GloveTake filtered = smooth(make_take({x}, fps), fps, {fc, 0.0, 7.0});
  double y = x[0];
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (i > 0) y += a * (x[i] - y);
    EXPECT_NEAR(filtered.at(i, 0), y, 1e-9) << i;
  }
}

TEST(Smooth, BetaCutsTheLagOnFastMotion) {
  // A ramp of 500 units / s: the fixed low-pass lags by about r / (2π fc) samples' worth of
  // slope; with beta the cutoff rises with the speed and the lag shrinks.
  const double fps = 100.0;
  std::vector<double> x;
  for (int k = 0; k < 100; ++k) x.push_back(5.0 * k);
  const GloveTake slow = smooth(make_take({x}, fps), fps, {1.0, 0.0, 1.0});
  const GloveTake fast = smooth(make_take({x}, fps), fps, {1.0, 0.05, 1.0});
  const double lag_slow = x.back() - slow.at(99, 0), lag_fast = x.back() - fast.at(99, 0);
  EXPECT_GT(lag_slow, 50.0);
  EXPECT_GT(lag_fast, 0.0);
  EXPECT_LT(lag_fast, 0.2 * lag_slow) << lag_fast << " vs " << lag_slow;
}

TEST(Smooth, NaNStaysAndRestartsTheFilter) {
  const double fps = 60.0;
  const OneEuroOptions options{2.0, 0.1, 1.0};
  const std::vector<double> x = {0, 10, 10, kNaN, kNaN, 50, 60, 60, 61};
  const GloveTake out = smooth(make_take({x}, fps), fps, options);
  const GloveTake head = smooth(make_take({{0, 10, 10}}, fps), fps, options);
  const GloveTake tail = smooth(make_take({{50, 60, 60, 61}}, fps), fps, options);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(out.at(k, 0), head.at(k, 0)) << k;
  EXPECT_TRUE(std::isnan(out.at(3, 0)));
  EXPECT_TRUE(std::isnan(out.at(4, 0)));
  EXPECT_EQ(out.at(5, 0), 50.0);  // restarts at the sample, derivative 0
  for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(out.at(5 + k, 0), tail.at(k, 0)) << k;
  // A NaN in the first sample: the filter starts at the first finite one.
  const GloveTake late = smooth(make_take({{kNaN, 50, 60, 60, 61}}, fps), fps, options);
  EXPECT_TRUE(std::isnan(late.at(0, 0)));
  for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(late.at(1 + k, 0), tail.at(k, 0)) << k;
}

TEST(Smooth, DeterministicAndSensorsIndependent) {
  const double fps = 120.0;
  const OneEuroOptions options{4.0, 0.01, 1.0};
  const std::vector<double> a = noisy_bend(480, fps);
  std::vector<double> b = noisy_bend(480, fps);
  for (double& v : b) v = 255.0 - v;
  const GloveTake take = make_take({a, b}, fps);
  const GloveTake first = smooth(take, fps, options);
  const GloveTake second = smooth(take, fps, options);
  ASSERT_EQ(first.values.size(), second.values.size());
  EXPECT_EQ(
      std::memcmp(first.values.data(), second.values.data(), first.values.size() * sizeof(double)),
      0);
  const GloveTake only_b = smooth(make_take({b}, fps), fps, options);
  for (std::size_t k = 0; k < b.size(); ++k) EXPECT_EQ(first.at(k, 1), only_b.at(k, 0)) << k;
  // And it does smooth: the sample-to-sample jitter drops.
  double rough_in = 0, rough_out = 0;
  for (std::size_t k = 2; k < a.size(); ++k) {
    rough_in += std::abs(a[k] - 2 * a[k - 1] + a[k - 2]);
    rough_out += std::abs(first.at(k, 0) - 2 * first.at(k - 1, 0) + first.at(k - 2, 0));
  }
  EXPECT_LT(rough_out, 0.5 * rough_in);
}

}  // namespace
}  // namespace glovebake
