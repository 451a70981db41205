#include "posing/detect_negatives.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "posing/calibrate.h"
#include "tests/posing/hinge_truth.h"

namespace glovebake {
namespace {

std::vector<PostureExample> examples_with_outlier(const HandRig& rig, const test::HingeTruth& h,
                                                  std::mt19937& rng, int outlier,
                                                  double extra_rad) {
  std::normal_distribution<double> noise(0.0, 0.3), reproduction(0.0, 0.035);
  std::vector<PostureExample> out;
  for (int k = 0; k < 14; ++k) {
    const double phi = 200.0 * k / 13.0;
    const double extra = k == outlier ? extra_rad : reproduction(rng);
    PostureExample e = test::hinge_example(rig, h, "e" + std::to_string(k), {phi, 200.0 - phi, 0.0},
                                           test::random_placement(rng), 1, extra);
    for (Eigen::Vector3d& p : e.markers_mm)
      p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    out.push_back(e);
  }
  return out;
}

TEST(DetectNegatives, AnInjectedOutlierIsFlaggedOnItsSegmentOnly) {
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(23);
  const test::HingeTruth h = test::hinge_truth(rig, rng, true);
  const std::vector<PostureExample> examples = examples_with_outlier(rig, h, rng, 6, 0.45);  // 26°
  const std::vector<NegativeFinding> found =
      detect_negatives(rig, example_transforms(rig, examples));
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].example, 6u);
  EXPECT_EQ(found[0].example_name, "e6");
  EXPECT_EQ(found[0].segment, 1);  // the distal's motion relative to it is fine
  EXPECT_NEAR(found[0].rotation_deg, 26.0, 3.0);
  EXPECT_GT(found[0].loo_error_mm, found[0].threshold_mm);
}

TEST(DetectNegatives, CleanExamplesAreNotFlagged) {
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(24);
  const test::HingeTruth h = test::hinge_truth(rig, rng, true);
  const std::vector<PostureExample> examples = examples_with_outlier(rig, h, rng, -1, 0.0);
  EXPECT_TRUE(detect_negatives(rig, example_transforms(rig, examples)).empty());
}

TEST(DetectNegatives, CalibrateRejectAutoDropsThePairAndRestoresTheFit) {
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(25);
  const test::HingeTruth h = test::hinge_truth(rig, rng, true);
  const std::vector<PostureExample> examples = examples_with_outlier(rig, h, rng, 9, -0.5);
  CalibrateOptions options;
  options.method = CompletionMethod::kinematic;
  const HandModel plain = calibrate(rig, examples, options);
  options.reject = RejectMode::automatic;
  const HandModel cleaned = calibrate(rig, examples, options);
  ASSERT_EQ(cleaned.rejected.size(), 1u);
  EXPECT_EQ(cleaned.tables[1].examples[9].weight, 0.0);
  EXPECT_EQ(cleaned.tables[2].examples[9].weight, 1.0);
  EXPECT_EQ(plain.tables[1].examples[9].weight, 1.0);
  // At the outlier's own φ the cleaned model is close to the truth, the plain one pulled off.
  const double phi = 200.0 * 9 / 13.0;
  const auto error = [&](const HandModel& m) {
    const LocalMotion c = complete_segment(m.completion.segments[1], phi);
    return c.rotation.angularDistance(h.q(1, phi));
  };
  EXPECT_LT(error(cleaned), 0.5 * error(plain));
}

}  // namespace
}  // namespace glovebake
