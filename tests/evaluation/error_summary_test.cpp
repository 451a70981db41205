#include "evaluation/error_summary.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

namespace glovebake {
namespace {

TEST(ErrorSummary, OddCountKnownAnswers) {
  const std::vector<double> e = {3.0, 1.0, 2.0};
  const ErrorSummary s = summarise(e);
  EXPECT_EQ(s.count, 3u);
  EXPECT_DOUBLE_EQ(s.mean_mm, 2.0);
  EXPECT_DOUBLE_EQ(s.median_mm, 2.0);  // the middle value
  EXPECT_DOUBLE_EQ(s.p95_mm, 3.0);     // rank ⌈2.85⌉ = 3
  EXPECT_DOUBLE_EQ(s.max_mm, 3.0);
}

TEST(ErrorSummary, EvenCountMedianIsTheMeanOfTheMiddleTwo) {
  const std::vector<double> e = {4.0, 1.0, 3.0, 2.0};
  const ErrorSummary s = summarise(e);
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.mean_mm, 2.5);
  EXPECT_DOUBLE_EQ(s.median_mm, 2.5);
  EXPECT_DOUBLE_EQ(s.p95_mm, 4.0);  // rank ⌈3.8⌉ = 4
  EXPECT_DOUBLE_EQ(s.max_mm, 4.0);
}

// Nearest rank: the value at rank ⌈0.95 N⌉ of the sorted errors, never an interpolation.
TEST(ErrorSummary, P95IsTheNearestRank) {
  const auto one_to = [](int n) {
    std::vector<double> e(static_cast<std::size_t>(n));
    std::iota(e.begin(), e.end(), 1.0);
    std::reverse(e.begin(), e.end());  // any order
    return e;
  };
  EXPECT_DOUBLE_EQ(summarise(one_to(20)).p95_mm, 19.0);   // ⌈19⌉ = 19 (interpolated: 19.05)
  EXPECT_DOUBLE_EQ(summarise(one_to(21)).p95_mm, 20.0);   // ⌈19.95⌉ = 20
  EXPECT_DOUBLE_EQ(summarise(one_to(100)).p95_mm, 95.0);  // ⌈95⌉ = 95
  EXPECT_DOUBLE_EQ(summarise(one_to(101)).p95_mm, 96.0);  // ⌈95.95⌉ = 96
  EXPECT_DOUBLE_EQ(summarise(one_to(10)).p95_mm, 10.0);   // ⌈9.5⌉ = 10: the max
  EXPECT_DOUBLE_EQ(summarise(one_to(20)).median_mm, 10.5);
  EXPECT_DOUBLE_EQ(summarise(one_to(20)).mean_mm, 10.5);
}

TEST(ErrorSummary, OneValueIsEveryStatistic) {
  const std::vector<double> e = {7.25};
  const ErrorSummary s = summarise(e);
  EXPECT_EQ(s.count, 1u);
  for (double v : {s.mean_mm, s.median_mm, s.p95_mm, s.max_mm}) EXPECT_EQ(v, 7.25);
}

TEST(ErrorSummary, NoErrorsGiveNaN) {
  const ErrorSummary s = summarise({});
  EXPECT_EQ(s.count, 0u);
  for (double v : {s.mean_mm, s.median_mm, s.p95_mm, s.max_mm}) EXPECT_TRUE(std::isnan(v));
}

TEST(ErrorSummary, OrderDoesNotChangeTheRankStatistics) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(0.0, 10.0);
  std::vector<double> e(257);
  for (double& v : e) v = uniform(rng);
  const ErrorSummary a = summarise(e);
  std::shuffle(e.begin(), e.end(), rng);
  const ErrorSummary b = summarise(e);
  EXPECT_EQ(a.median_mm, b.median_mm);
  EXPECT_EQ(a.p95_mm, b.p95_mm);
  EXPECT_EQ(a.max_mm, b.max_mm);
  EXPECT_NEAR(a.mean_mm, b.mean_mm, 1e-12);
  std::sort(e.begin(), e.end());
  EXPECT_EQ(a.median_mm, e[128]);
  EXPECT_EQ(a.p95_mm, e[244]);  // rank ⌈244.15⌉ = 245
  EXPECT_EQ(a.max_mm, e.back());
  EXPECT_LE(a.median_mm, a.p95_mm);
}

}  // namespace
}  // namespace glovebake
