// A tracked root sampled at a take's key times: offset, interpolation, gaps and span.

#include "animation/sample_root.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "core/errors.h"

namespace glovebake {
namespace {

// A root turning about z through the origin at 1 rad/s and moving along x at 100 mm/s, at
// 100 Hz from 0 to 2 s.
RigidMotion truth(double t) {
  RigidMotion m;
  m.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()));
  m.translation_mm = Eigen::Vector3d(100.0 * t, 0, 0);
  return m;
}

RootTrack track() {
  RootTrack r;
  r.source = "root.trc";
  for (int f = 0; f <= 200; ++f) {
    r.times_s.push_back(0.01 * f);
    r.motions.push_back(truth(0.01 * f));
    r.tracked.push_back(1);
    r.residual_mm.push_back(0.1);
  }
  return r;
}

double error_mm(const RigidMotion& a, const RigidMotion& b) {
  return (a.apply({50, 0, 0}) - b.apply({50, 0, 0})).norm();
}

TEST(SampleRoot, KeyTimesShiftedByTheOffsetAreInterpolatedBySlerpAboutThePivot) {
  const std::vector<double> times = {0.0, 0.1, 0.125, 0.5};  // take time
  const RootSamples s = sample_root(track(), times, {0.25, 0.1, false}, "take");
  ASSERT_EQ(s.motions.size(), 4u);
  for (std::size_t k = 0; k < times.size(); ++k)
    EXPECT_LT(error_mm(s.motions[k], truth(times[k] + 0.25)), 1e-9) << k;
  EXPECT_TRUE(s.gaps.empty());
}

TEST(SampleRoot, ShortGapsAreInterpolatedAndReportedLongOnesFailOrAreHeld) {
  RootTrack r = track();
  for (int f = 50; f <= 54; ++f) r.tracked[f] = 0;  // 0.49 .. 0.55 s between tracked poses
  const std::vector<double> times = {0.45, 0.5, 0.52, 0.6};
  const RootSamples s = sample_root(r, times, {}, "take");
  ASSERT_EQ(s.gaps.size(), 1u);
  EXPECT_EQ(s.gaps[0].first, 50u);
  EXPECT_EQ(s.gaps[0].last, 54u);
  EXPECT_EQ(s.gaps[0].keys, 2u);
  EXPECT_FALSE(s.gaps[0].held);
  EXPECT_LT(error_mm(s.motions[1], truth(0.5)), 1e-9);  // the motion is uniform: exact

  try {
    sample_root(r, times, {0.0, 0.05, false}, "take");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "root.trc");
    EXPECT_NE(std::string(e.what()).find("frames 50..54"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("take 'take' frame 1"), std::string::npos) << e.what();
  }
  const RootSamples held = sample_root(r, times, {0.0, 0.05, true}, "take");
  ASSERT_EQ(held.gaps.size(), 1u);
  EXPECT_TRUE(held.gaps[0].held);
  EXPECT_LT(error_mm(held.motions[1], truth(0.49)), 1e-9);
}

TEST(SampleRoot, MissingRowsAreAGapToo) {
  RootTrack r = track();
  r.times_s.erase(r.times_s.begin() + 50, r.times_s.begin() + 60);  // 0.49 .. 0.60 s
  r.motions.erase(r.motions.begin() + 50, r.motions.begin() + 60);
  r.tracked.erase(r.tracked.begin() + 50, r.tracked.begin() + 60);
  r.residual_mm.erase(r.residual_mm.begin() + 50, r.residual_mm.begin() + 60);
  const std::vector<double> times = {0.5};
  EXPECT_THROW(sample_root(r, times, {0.0, 0.1, false}, "take"), InputError);
  EXPECT_EQ(sample_root(r, times, {0.0, 0.2, false}, "take").gaps.size(), 1u);
}

TEST(SampleRoot, KeyTimesOutsideTheTrackedSpanAreAnErrorThatSaysWhatToDo) {
  RootTrack r = track();
  r.tracked[200] = 0;  // tracked up to 1.99 s
  const std::vector<double> times = {0.0, 1.0, 1.995};
  try {
    sample_root(r, times, {}, "take");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tracked only from 0.000 s to 1.990 s"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("--root-offset"), std::string::npos) << e.what();
  }
  const std::vector<double> inside = {0.0, 1.99};
  EXPECT_NO_THROW(sample_root(r, inside, {}, "take"));
}

}  // namespace
}  // namespace glovebake
