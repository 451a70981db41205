#include "posing/joint_centres.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "tests/posing/helpers.h"

namespace glovebake {
namespace {

// Examples of the chain rig whose proximal segment turns about `centre` (rig frame) by `axes`
// (one turn per axis and angle), the distal one rigidly with it.
std::vector<PostureExample> turning_about(const HandRig& rig, const Eigen::Vector3d& centre,
                                          const std::vector<Eigen::Vector3d>& axes,
                                          std::mt19937& rng) {
  std::vector<PostureExample> out;
  const Eigen::Vector3d origin = test::parent_centroid(rig, 1);
  for (const Eigen::Vector3d& axis : axes) {
    for (double deg : {15.0, 35.0, 60.0}) {
      const Eigen::Quaterniond q(Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized()));
      // About `centre`: x ↦ R (x − C) + C = R (x − O) + [(I − R)(C − O)] + O.
      const Eigen::Vector3d t =
          (Eigen::Matrix3d::Identity() - q.toRotationMatrix()) * (centre - origin);
      const std::vector<Eigen::Quaterniond> rotations = {Eigen::Quaterniond::Identity(), q,
                                                         Eigen::Quaterniond::Identity()};
      const std::vector<Eigen::Vector3d> shifts = {Eigen::Vector3d::Zero(), t,
                                                   Eigen::Vector3d::Zero()};
      out.push_back({"e" + std::to_string(out.size()),
                     {deg, 0.0, 0.0},
                     test::posed(rig, rotations, shifts, test::random_placement(rng)),
                     {}});
    }
  }
  return out;
}

TEST(JointCentres, TwoAxesFixTheCentre) {
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(3);
  const Eigen::Vector3d centre(42.0, 3.0, -4.0);
  const auto examples = turning_about(rig, centre, {{0, 0, 1}, {1, 0, 0.2}}, rng);
  const std::vector<Eigen::Vector3d> prior(3, Eigen::Vector3d(0, 0, 0));
  const auto joints = joint_centres(rig, example_transforms(rig, examples), prior);
  EXPECT_EQ(joints[1].examples, 6);
  EXPECT_GT(joints[1].observed, kObservedJoint);
  EXPECT_LT((joints[1].centre_mm - centre).norm(), 0.05);  // the prior's pull is slight
  EXPECT_LT(joints[1].residual_mm, 0.01);
  EXPECT_TRUE(joints[1].hinge_axis.isZero());
}

TEST(JointCentres, AHingeIsPlacedAlongItsAxisWhereTheDigitRuns) {
  // One axis (z): across it the centre is exact; along it, where the axis passes closest to the
  // way from the parent's joint (the root's prior) to the segment's own markers.
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(4);
  const Eigen::Vector3d centre(42.0, 3.0, -4.0);
  const auto examples = turning_about(rig, centre, {{0, 0, 1}}, rng);
  std::vector<Eigen::Vector3d> prior = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(40, 0, 0),
                                        Eigen::Vector3d(70, 0, 0)};
  const auto joints = joint_centres(rig, example_transforms(rig, examples), prior);
  EXPECT_LT(joints[1].observed, kObservedJoint);
  EXPECT_NEAR(std::abs(joints[1].hinge_axis.z()), 1.0, 1e-9);
  EXPECT_NEAR(joints[1].centre_mm.x(), centre.x(), 1e-6);
  EXPECT_NEAR(joints[1].centre_mm.y(), centre.y(), 1e-6);
  // The way runs from the root's prior (0, 0, 0) to the proximal markers' centroid M; the axis
  // x = 42, y = 3 passes closest to it at the u where u·M is nearest (42, 3) in x and y.
  const Eigen::Vector3d m = (rig.reference_mm[4] + rig.reference_mm[5] + rig.reference_mm[6]) / 3.0;
  const double u = (42.0 * m.x() + 3.0 * m.y()) / (m.x() * m.x() + m.y() * m.y());
  EXPECT_NEAR(joints[1].centre_mm.z(), u * m.z(), 1e-6);
  // A joint no example turns stays at its prior.
  EXPECT_EQ(joints[2].examples, 0);
  EXPECT_EQ(joints[2].centre_mm, prior[2]);
}

}  // namespace
}  // namespace glovebake
