// estimate_pivots_mm against the synthetic hand's known joints.

#include "exporter/estimate_pivots.h"

#include <gtest/gtest.h>

#include "tests/exporter/synthetic_hand.h"

namespace glovebake {
namespace {

using testing::make_synthetic_hand;
using testing::TempDir;

Eigen::Vector3d marker_centroid(const HandRig& rig, std::size_t s) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int m : rig.segments[s].markers) c += rig.reference_mm[static_cast<std::size_t>(m)];
  return c / static_cast<double>(rig.segments[s].markers.size());
}

TEST(EstimatePivots, FindsABallJointAndTheAxisOfAHinge) {
  TempDir dir("exporter-pivots");
  const auto hand = make_synthetic_hand(dir.path());
  const auto pivots = estimate_pivots_mm(hand.rig, hand.takes);
  ASSERT_EQ(pivots.size(), 5u);
  // Root: its marker centroid.
  EXPECT_LE((pivots[0] - marker_centroid(hand.rig, 0)).norm(), 1e-12);
  // index_1 turns about a wandering axis through its joint: the joint itself.
  EXPECT_LE((pivots[1] - hand.joints_mm[1]).norm(), 0.01);
  // index_2 is a hinge about x through J: a point on that axis, at the markers' x.
  const Eigen::Vector3d j2 = hand.joints_mm[2];
  EXPECT_LE(Eigen::Vector2d(pivots[2].y() - j2.y(), pivots[2].z() - j2.z()).norm(), 0.01);
  EXPECT_NEAR(pivots[2].x(), marker_centroid(hand.rig, 2).x(), 0.01);
}

TEST(EstimatePivots, WithoutMotionEverySegmentGetsItsMarkerCentroid) {
  TempDir dir("exporter-pivots-still");
  const auto hand = make_synthetic_hand(dir.path());
  const auto pivots = estimate_pivots_mm(hand.rig, std::span<const PoseTrack>{});
  for (std::size_t s = 0; s < pivots.size(); ++s) {
    EXPECT_LE((pivots[s] - marker_centroid(hand.rig, s)).norm(), 1e-12) << s;
  }
}

TEST(EstimatePivots, FarAwayEstimatesFallBackToTheCentroid) {
  TempDir dir("exporter-pivots-far");
  const auto hand = make_synthetic_hand(dir.path());
  // index_1's joint is about 16 mm from its markers' centroid: a 1 mm limit rejects it.
  const auto pivots = estimate_pivots_mm(hand.rig, hand.takes, 1.0);
  EXPECT_LE((pivots[1] - marker_centroid(hand.rig, 1)).norm(), 1e-12);
}

}  // namespace
}  // namespace glovebake
