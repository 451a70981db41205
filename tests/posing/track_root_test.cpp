// The root segment tracked by its markers or a rigid body: known motions recovered, gaps and
// missing labels named.

#include "posing/track_root.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/errors.h"
#include "tests/posing/helpers.h"

namespace glovebake {
namespace {

RigidMotion motion(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  RigidMotion m;
  m.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized()));
  m.translation_mm = t;
  return m;
}

double distance(const RigidMotion& a, const RigidMotion& b, const Eigen::Vector3d& x) {
  return (a.apply(x) - b.apply(x)).norm();
}

// The chain rig's palm (4 markers) seen through `truth` at three times; frame 1 lacks two.
MarkerData palm_markers(const HandRig& rig, const std::vector<RigidMotion>& truth) {
  MarkerData data;
  data.labels = {"p0", "p1", "p2", "p3", "other"};
  for (std::size_t f = 0; f < truth.size(); ++f) {
    data.times_s.push_back(0.01 * double(f));
    for (int m = 0; m < 4; ++m) data.positions_mm.push_back(truth[f].apply(rig.reference_mm[m]));
    data.positions_mm.push_back(Eigen::Vector3d(1, 2, 3));
  }
  data.at(1, 0) = data.at(1, 2) = Eigen::Vector3d::Constant(kMissing);
  return data;
}

TEST(TrackRoot, MarkersRegisteredFrameByFrameGiveTheKnownMotionAndGapsWhereMarkersAreMissing) {
  const HandRig rig = test::chain_rig();
  const std::vector<RigidMotion> truth = {motion(0.3, {1, 2, 3}, {10, -5, 40}),
                                          motion(0.5, {0, 0, 1}, {0, 0, 0}),
                                          motion(-1.2, {1, 0, 1}, {-300, 20, 7})};
  const RootTrack track = track_root_markers(rig, palm_markers(rig, truth), {}, "root.trc");
  ASSERT_EQ(track.size(), 3u);
  EXPECT_EQ(track.tracked, (std::vector<char>{1, 0, 1}));  // frame 1: two of four left
  for (std::size_t f : {0u, 2u}) {
    for (int m = 0; m < 4; ++m)
      EXPECT_LT(distance(track.motions[f], truth[f], rig.reference_mm[m]), 1e-9) << f;
    EXPECT_LT(track.residual_mm[f], 1e-9);
  }
  EXPECT_TRUE(track.pivot_mm.isApprox(Eigen::Vector3d(10, 12.5, 2)));
}

TEST(TrackRoot, FileLabelsMapOntoTheRootMarkersInOrderAndMissingOnesAreNamed) {
  const HandRig rig = test::chain_rig();
  MarkerData data = palm_markers(rig, {motion(0.3, {1, 2, 3}, {10, -5, 40})});
  data.labels = {"A", "B", "C", "D", "other"};
  const std::vector<std::string> labels = {"A", "B", "C", "D"};
  const RootTrack track = track_root_markers(rig, data, labels, "root.trc");
  EXPECT_EQ(track.tracked[0], 1);
  try {
    track_root_markers(rig, data, {}, "root.trc");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "root.trc");
    EXPECT_NE(std::string(e.what()).find("no marker p0, p1, p2, p3"), std::string::npos)
        << e.what();
  }
  const std::vector<std::string> three = {"A", "B", "C"};
  EXPECT_THROW(track_root_markers(rig, data, three, "root.trc"), InputError);
}

TEST(TrackRoot, AFileWhereTheRootIsNeverTrackedIsAnError) {
  const HandRig rig = test::chain_rig();
  MarkerData data = palm_markers(rig, {motion(0.3, {1, 2, 3}, {10, -5, 40})});
  data.at(0, 1) = Eigen::Vector3d::Constant(kMissing);
  data.at(0, 3) = Eigen::Vector3d::Constant(kMissing);
  EXPECT_THROW(track_root_markers(rig, data, {}, "root.trc"), InputError);
}

TEST(TrackRoot, RigidBodyPosesRelativeToTheRestMomentAreTheRootsMotion) {
  // B(t) = M(t) ∘ B0 with M(1 s) the identity: root(t) = B(t) B(1)⁻¹ = M(t).
  const RigidMotion b0 = motion(2.0, {0, 1, 1}, {350, -20, 75});
  const std::vector<RigidMotion> m = {motion(0.2, {1, 0, 0}, {5, 5, 5}), RigidMotion{},
                                      motion(0.9, {1, 1, 0}, {-40, 0, 12})};
  RootTrack body;
  body.source = "body.csv";
  body.times_s = {0.0, 1.0, 2.0};
  for (const RigidMotion& mi : m) body.motions.push_back(mi * b0);
  body.tracked = {1, 1, 1};
  const RootTrack root = relative_to_rest(body, 1.0, Eigen::Vector3d(1, 2, 3));
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_LT(distance(root.motions[i], m[i], Eigen::Vector3d(100, -30, 20)), 1e-9) << i;
  // Between two poses: B(rest) interpolated; outside or in a gap: an error.
  EXPECT_NO_THROW(relative_to_rest(body, 0.5, Eigen::Vector3d::Zero()));
  EXPECT_THROW(relative_to_rest(body, 2.5, Eigen::Vector3d::Zero()), InputError);
  body.tracked[1] = 0;
  EXPECT_THROW(relative_to_rest(body, 0.5, Eigen::Vector3d::Zero()), InputError);
}

TEST(TrackRoot, BlendAboutThePivotMovesThePivotInAStraightLine) {
  const Eigen::Vector3d c(100, 50, 0);
  RigidMotion a;  // identity
  // b: a half turn about z through c, and c moved by (20, 0, 0).
  RigidMotion b = motion(M_PI / 2, {0, 0, 1}, Eigen::Vector3d::Zero());
  b.translation_mm = c + Eigen::Vector3d(20, 0, 0) - b.rotation * c;
  const RigidMotion half = blend_about(a, b, 0.5, c);
  EXPECT_TRUE(half.apply(c).isApprox(c + Eigen::Vector3d(10, 0, 0), 1e-12));
  EXPECT_NEAR(Eigen::AngleAxisd(half.rotation).angle(), M_PI / 4, 1e-12);
  EXPECT_LT(distance(blend_about(a, b, 0.0, c), a, {1, 2, 3}), 1e-12);
  EXPECT_LT(distance(blend_about(a, b, 1.0, c), b, {1, 2, 3}), 1e-12);
}

}  // namespace
}  // namespace glovebake
