#include "evaluation/point_joint_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "evaluation/dense_error.h"
#include "posing/example_transforms.h"
#include "tests/posing/hinge_truth.h"

namespace glovebake {
namespace {

using test::chain_rig;

// The ridge of the centre's least squares (1e-6) pulls it by about 1e-6 of its length
// (~25 mm) off the true axis: 1e-4 mm is far above that and far below any model error.
constexpr double kToleranceMm = 1e-4;

// Every segment rotated about a known point C_n on a known axis by θ = α0 + α1 φ: a pure hinge
// (unless `slide`). Examples at five glove vectors, each captured at its own placement.
struct HingeCase {
  HandRig rig = chain_rig();
  test::HingeTruth truth;
  std::vector<PostureExample> examples;
};

HingeCase hinge_case(bool slide) {
  HingeCase c;
  std::mt19937 rng(60);
  c.truth = test::hinge_truth(c.rig, rng, /*curved_angle=*/false);
  for (std::size_t n = 0; n < c.rig.segments.size(); ++n) {
    if (!slide) c.truth.v1[n] = Eigen::Vector3d::Zero();  // else a slide linear in θ
    c.truth.v2[n] = Eigen::Vector3d::Zero();
  }
  const std::vector<std::vector<double>> phis = {
      {0.0, 80.0, 0.0}, {20.0, 45.0, 0.0}, {45.0, 20.0, 0.0}, {60.0, 60.0, 0.0}, {80.0, 0.0, 0.0}};
  for (std::size_t k = 0; k < phis.size(); ++k) {
    c.examples.push_back(test::hinge_example(c.rig, c.truth, "e" + std::to_string(k), phis[k],
                                             test::random_placement(rng)));
  }
  return c;
}

TEST(PointJointModel, RecoversAHingeAboutAKnownPoint) {
  const HingeCase c = hinge_case(/*slide=*/false);
  const std::vector<SegmentExamples> tables = example_transforms(c.rig, c.examples);
  const CompletionModel model = point_joint_model(c.rig, tables);
  EXPECT_EQ(model.method, CompletionMethod::kinematic);
  ASSERT_EQ(model.segments.size(), c.rig.segments.size());
  for (int n = 1; n < int(c.rig.segments.size()); ++n) {
    SCOPED_TRACE(c.rig.segments[n].name);
    ASSERT_EQ(model.segments[n].method(), CompletionMethod::kinematic);
    const KinematicModel& s = std::get<KinematicModel>(model.segments[n].fit);
    const Eigen::Vector3d& axis = c.truth.axis[n];
    // The axis and the centre: on the true joint axis (any point of it is the same hinge).
    EXPECT_LT(s.rot[1].normalized().cross(axis).norm(), 1e-9);
    const Eigen::Vector3d centre = c.truth.centre[n] - test::parent_centroid(c.rig, n);
    EXPECT_LT((s.centre_mm - centre).cross(axis).norm(), kToleranceMm);
    EXPECT_EQ(s.slide_mm[0], Eigen::Vector3d::Zero());
    // The motion at every glove value of the range, between the examples too.
    for (double phi : {0.0, 7.5, 33.3, 50.0, 71.0, 80.0}) {
      const LocalMotion m = complete_segment(model.segments[n], phi);
      EXPECT_LT(test::angle_between(m.rotation, c.truth.q(n, phi)), 1e-9) << phi;
      EXPECT_LT((m.translation_mm - c.truth.t(c.rig, n, phi)).norm(), kToleranceMm) << phi;
    }
  }
  // The root is as build_completion_model leaves it: the identity.
  const LocalMotion root = complete_segment(model.segments[0], 0.0);
  EXPECT_LT(test::angle_between(root.rotation, Eigen::Quaterniond::Identity()), 1e-12);
  EXPECT_LT(root.translation_mm.norm(), 1e-12);

  // Posed root to leaf, every marker of unseen postures lands on the truth.
  std::vector<DensePosture> postures;
  for (const std::vector<double>& phi :
       std::vector<std::vector<double>>{{10.0, 70.0, 0.0}, {33.0, 33.0, 0.0}, {75.0, 5.0, 0.0}}) {
    postures.push_back(
        {phi,
         test::hinge_example(c.rig, c.truth, "p", phi, Eigen::Isometry3d::Identity()).markers_mm});
  }
  EXPECT_LT(dense_error(c.rig, model, postures).all.max_mm, 3 * kToleranceMm);
}

TEST(PointJointModel, TheExamplesQuaternionSignsDoNotMatter) {
  const HingeCase c = hinge_case(/*slide=*/false);
  std::vector<SegmentExamples> tables = example_transforms(c.rig, c.examples);
  const CompletionModel a = point_joint_model(c.rig, tables);
  for (SegmentExamples& t : tables) {
    for (ExampleTransform& e : t.examples)
      e.motion.rotation.coeffs() = -e.motion.rotation.coeffs();  // same rotations
  }
  const CompletionModel b = point_joint_model(c.rig, tables);
  for (int n = 1; n < int(c.rig.segments.size()); ++n) {
    for (double phi : {5.0, 40.0, 77.0}) {
      const LocalMotion ma = complete_segment(a.segments[n], phi);
      const LocalMotion mb = complete_segment(b.segments[n], phi);
      EXPECT_LT(test::angle_between(ma.rotation, mb.rotation), 1e-9);
      EXPECT_LT((ma.translation_mm - mb.translation_mm).norm(), 1e-9);
    }
  }
}

// The baseline is a point joint: a joint that also slides is not in its family (the kinematic
// completion method fits the slide; this one must not).
TEST(PointJointModel, ASlidingJointIsNotFittedExactly) {
  const HingeCase c = hinge_case(/*slide=*/true);
  const CompletionModel model = point_joint_model(c.rig, example_transforms(c.rig, c.examples));
  double worst_mm = 0.0;
  for (int n = 1; n < int(c.rig.segments.size()); ++n) {
    for (double phi : {0.0, 40.0, 80.0}) {
      const LocalMotion m = complete_segment(model.segments[n], phi);
      worst_mm = std::max(worst_mm, (m.translation_mm - c.truth.t(c.rig, n, phi)).norm());
    }
  }
  EXPECT_GT(worst_mm, 0.05);
}

}  // namespace
}  // namespace glovebake
