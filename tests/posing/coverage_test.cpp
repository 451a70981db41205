// The completion spread (posing/coverage.h): zero where every refit agrees, growing beyond the
// examples' range, summed along the chain.

#include "posing/coverage.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "tests/posing/hinge_truth.h"

namespace glovebake {
namespace {

std::vector<PostureExample> chain_examples(const HandRig& rig, const test::HingeTruth& h,
                                           std::mt19937& rng, double noise_mm) {
  std::normal_distribution<double> noise(0.0, std::max(noise_mm, 1e-300));  // sd must be > 0
  std::vector<PostureExample> out;
  for (int k = 0; k < 12; ++k) {
    const double phi = 20.0 + 160.0 * k / 11.0;
    PostureExample e = test::hinge_example(rig, h, "e" + std::to_string(k), {phi, 200.0 - phi, 0.0},
                                           test::random_placement(rng));
    if (noise_mm > 0.0) {
      for (Eigen::Vector3d& p : e.markers_mm)
        p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    }
    out.push_back(e);
  }
  return out;
}

std::vector<double> spread_at(const SpreadModel& spread, const HandModel& model, double phi1) {
  std::vector<double> out(model.rig.segments.size());
  const std::vector<double> phi = {phi1, 200.0 - phi1, 0.0};
  completion_spread_mm(spread, model, phi, out);
  return out;
}

TEST(CompletionSpread, ExactExamplesOfAHingeAgreeWhereEveryRefitInterpolates) {
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(5);
  const test::HingeTruth h = test::hinge_truth(rig, rng, false);
  CalibrateOptions options;
  options.method = CompletionMethod::kinematic;
  const HandModel model = calibrate(rig, chain_examples(rig, h, rng, 0.0), options);
  const SpreadModel spread = spread_model(model);
  ASSERT_EQ(spread.segments.size(), rig.segments.size());
  EXPECT_TRUE(spread.segments[0].without.empty());    // the root
  EXPECT_EQ(spread.segments[1].without.size(), 12u);  // one refit per used example
  // Between the second and the second-to-last example (34.5 .. 165.5) every refit is exact.
  for (double phi : {40.0, 77.0, 160.0}) {
    const std::vector<double> s = spread_at(spread, model, phi);
    EXPECT_EQ(s[0], 0.0);
    EXPECT_LT(s[1], 1e-3) << phi;
    EXPECT_LT(s[2], 1e-3) << phi;
  }
  // Beyond, the refit without the end example has extrapolated from the next one in: they
  // part (the slide held, the rate the mean), which is what the spread is for.
  EXPECT_GT(spread_at(spread, model, 260.0)[1], 0.1);
}

TEST(CompletionSpread, GrowsBeyondTheExamplesAndAlongTheChain) {
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(6);
  const test::HingeTruth h = test::hinge_truth(rig, rng, true);
  const HandModel model = calibrate(rig, chain_examples(rig, h, rng, 0.4), CalibrateOptions{});
  const SpreadModel spread = spread_model(model);
  const std::vector<double> inside = spread_at(spread, model, 100.0);
  const std::vector<double> edge = spread_at(spread, model, 180.0);
  const std::vector<double> near = spread_at(spread, model, 200.0);
  const std::vector<double> far = spread_at(spread, model, 260.0);
  EXPECT_GT(inside[1], 0.0);  // noisy examples: the refits differ a little
  EXPECT_GT(far[1], near[1]);
  EXPECT_GT(near[1], edge[1]);
  EXPECT_GT(far[1], 3.0 * inside[1]);
  // The distal segment's markers carry its parent's spread as well as its own.
  for (const auto* s : {&inside, &edge, &far}) EXPECT_GE((*s)[2], (*s)[1]);
  // Examples of weight 0 get no refit.
  HandModel fewer = model;
  fewer.tables[1].examples[3].weight = 0.0;
  EXPECT_EQ(spread_model(fewer).segments[1].without.size(), 11u);
}

}  // namespace
}  // namespace glovebake
