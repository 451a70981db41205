// The sample generator's design variables (HandDesign): each does what it says, and the
// default design stays the sample hand every other test and document was measured on.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>

#include "importers/check_mesh.h"
#include "samples/sample_hand.h"
#include "tests/samples/motion_checks.h"

namespace glovebake {
namespace {

using Eigen::Vector3d;

SampleHand hand_of(const HandDesign& design, std::uint64_t seed = 5) {
  SampleOptions options;
  options.seed = seed;
  options.design = design;
  return SampleHand(options);
}

// The relative motions of `segment` as `dof` sweeps from_deg..to_deg (everything else 0).
std::vector<Eigen::Isometry3d> sweep(const SampleHand& hand, const char* segment, int dof,
                                     double from_deg, double to_deg) {
  const int s = hand.rig().find_segment(segment);
  const int parent = hand.rig().segments[std::size_t(s)].parent;
  std::vector<Eigen::Isometry3d> relative;
  for (int i = 0; i <= 10; ++i) {
    HandPosture p;
    p.angles_deg[dof] = from_deg + (to_deg - from_deg) * i / 10.0;
    const auto motions = hand.segment_motions(p);
    relative.push_back(isometry(motions[std::size_t(parent)]).inverse() *
                       isometry(motions[std::size_t(s)]));
  }
  return relative;
}

TEST(HandDesign, TheDefaultDesignIsStillTheSampleHand) {
  // Known answers of seed 1 (docs/fidelity.md's sample rows, the baseline comparison and the
  // bundled sample were all made with them): a change here changes every published figure.
  const SampleHand hand{SampleOptions{}};
  const std::vector<double> phi = {164, 163, 122, 167, 202, 173, 177, 196, 203,
                                   199, 184, 115, 88,  154, 103, 161, 124, 146};
  EXPECT_EQ(hand.examples()[0].example.phi, phi);
  EXPECT_NEAR(hand.rig().reference_mm[0].x(), -17.868196085407, 1e-6);
  EXPECT_NEAR(hand.rig().reference_mm[0].y(), -79.361407391537, 1e-6);
  EXPECT_NEAR(hand.rig().reference_mm[0].z(), 20.225831433782, 1e-6);
  const auto markers = hand.true_markers_mm(hand.examples()[3].glove_posture);
  EXPECT_NEAR(markers[40].x(), 7.758909164467, 1e-6);
  EXPECT_NEAR(markers[40].y(), 83.573699006170, 1e-6);
  EXPECT_NEAR(markers[40].z(), -99.762035680610, 1e-6);
  EXPECT_EQ(hand.rig().name, "sample_right_hand");
}

TEST(HandDesign, TheLeftHandIsTheRightOneMirrored) {
  HandDesign design;
  const SampleHand right = hand_of(design);
  design.left = true;
  const SampleHand left = hand_of(design);
  EXPECT_EQ(left.rig().name, "sample_left_hand");
  const Eigen::Matrix3d mirror = Vector3d(-1, 1, 1).asDiagonal();
  std::mt19937_64 rng(11);
  for (int i = 0; i < 20; ++i) {
    const HandPosture p = right.free_posture(rng);
    const auto r = right.true_markers_mm(p), l = left.true_markers_mm(p);
    ASSERT_EQ(r.size(), l.size());
    for (std::size_t m = 0; m < r.size(); ++m) EXPECT_LT((l[m] - mirror * r[m]).norm(), 1e-9);
    EXPECT_EQ(left.true_phi(p), right.true_phi(p));  // the same glove, worn on the other hand
    for (const RigidMotion& motion : left.segment_motions(p))
      EXPECT_NEAR(motion.rotation.norm(), 1.0, 1e-12);  // proper rotations, not reflections
  }
  for (std::size_t s = 0; s < left.meshes().size(); ++s) {
    const MeshReport report = check_mesh(left.meshes()[s]);
    EXPECT_TRUE(report.closed) << s;
    EXPECT_TRUE(report.outward) << s;  // the winding was turned with the mirror
    EXPECT_NEAR(report.volume_mm3, check_mesh(right.meshes()[s]).volume_mm3,
                1e-3 * report.volume_mm3);
    EXPECT_NEAR(left.meshes()[s].positions_mm[7].x(), -right.meshes()[s].positions_mm[7].x(), 1e-4);
  }
}

TEST(HandDesign, SizeScalesEveryLengthAndNoReading) {
  HandDesign design;
  const SampleHand medium = hand_of(design);
  design.size_scale = 1.12;
  const SampleHand large = hand_of(design);
  std::mt19937_64 rng(12);
  for (int i = 0; i < 10; ++i) {
    const HandPosture p = medium.free_posture(rng);
    const auto a = medium.true_markers_mm(p), b = large.true_markers_mm(p);
    for (std::size_t m = 0; m < a.size(); ++m) EXPECT_LT((b[m] - 1.12 * a[m]).norm(), 1e-9);
    EXPECT_EQ(large.true_phi(p), medium.true_phi(p));
  }
}

TEST(HandDesign, DigitLengthsChangeOnlyTheirDigit) {
  HandDesign design;
  const SampleHand base = hand_of(design);
  design.digit_length_scale[2] = 1.1;  // the middle finger
  const SampleHand longer = hand_of(design);
  const auto& rig = base.rig();
  for (std::size_t s = 0; s < rig.segments.size(); ++s) {
    const bool middle = rig.segments[s].name.starts_with("middle_");
    for (int m : rig.segments[s].markers) {
      const double moved =
          (longer.true_markers_mm({})[std::size_t(m)] - base.true_markers_mm({})[std::size_t(m)])
              .norm();
      if (!middle) {
        EXPECT_EQ(moved, 0.0) << m;
      } else if (rig.segments[s].name != "middle_prox") {
        EXPECT_GT(moved, 2.0) << m;
      }
    }
  }
}

TEST(HandDesign, HingeJointsTurnAboutAFixedPointAndRollingOnesAboutATurningAxis) {
  HandDesign design;
  design.joints = JointDesign::hinge;
  const SampleHand hinge = hand_of(design);
  design.joints = JointDesign::rolling;
  const SampleHand rolling = hand_of(design);
  const SampleHand sliding = hand_of(HandDesign{});
  struct Case {
    const char* segment;
    int dof;
    double to_deg;
  };
  for (const Case& c : {Case{"palm", kWristFlex, 60}, Case{"thumb_prox", kThumbMcp, 60},
                        Case{"index_mid", kIndexPip, 100}, Case{"little_prox", kLittleMcp, 90}}) {
    SCOPED_TRACE(c.segment);
    EXPECT_LT(fixed_point_residual_mm(sweep(hinge, c.segment, c.dof, 0, c.to_deg)), 1e-9);
    EXPECT_GT(fixed_point_residual_mm(sweep(sliding, c.segment, c.dof, 0, c.to_deg)), 0.5);
    EXPECT_GT(fixed_point_residual_mm(sweep(rolling, c.segment, c.dof, 0, c.to_deg)), 0.5);
  }
  // The axis of a joint without twist (the PIP): fixed when sliding, turning when rolling.
  const auto axis_turn_deg = [](const SampleHand& hand) {
    const auto motions = sweep(hand, "index_mid", kIndexPip, 10, 100);
    const Eigen::AngleAxisd first(motions[1].linear()), last(motions.back().linear());
    return std::acos(std::clamp(first.axis().dot(last.axis()), -1.0, 1.0)) * 180.0 / M_PI;
  };
  EXPECT_LT(axis_turn_deg(sliding), 1e-4);
  EXPECT_GT(axis_turn_deg(rolling), 5.0);
}

TEST(HandDesign, SensorResponsesAreStraightCurvedOrSaturating) {
  const auto reading = [](const SampleHand& hand, double deg) {
    HandPosture p;
    p.angles_deg[kIndexPip] = deg;
    return hand.true_phi(p)[std::size_t(hand.rig().find_sensor("index_pip"))];
  };
  HandDesign design;
  design.sensors = SensorDesign::linear;
  const SampleHand linear = hand_of(design);
  design.sensors = SensorDesign::saturating;
  const SampleHand saturating = hand_of(design);
  const SampleHand curved = hand_of(HandDesign{});
  const auto bend = [&](const SampleHand& h) {  // second difference over 0, 50, 100°
    return reading(h, 100) - 2 * reading(h, 50) + reading(h, 0);
  };
  EXPECT_LT(std::abs(bend(linear)), 1e-6);
  EXPECT_GT(std::abs(bend(curved)), 1.0);
  // Saturating: the last 20° of the working range give well under half the first 20°'s counts.
  EXPECT_LT(std::abs(reading(saturating, 115) - reading(saturating, 95)),
            0.5 * std::abs(reading(saturating, 20) - reading(saturating, 0)));
}

TEST(HandDesign, CrossCouplingScalesTheNeighboursShare) {
  const auto pickup = [](double coupling) {
    HandDesign design;
    design.sensors = SensorDesign::linear;  // so a share shows as exactly proportional counts
    design.cross_coupling = coupling;
    const SampleHand hand = hand_of(design);
    HandPosture bent;
    bent.angles_deg[kIndexMcp] = 60;
    const std::size_t pip = std::size_t(hand.rig().find_sensor("index_pip"));
    return hand.true_phi(bent)[pip] - hand.true_phi(HandPosture{})[pip];
  };
  EXPECT_NEAR(pickup(0.0), 0.0, 1e-9);
  EXPECT_GT(std::abs(pickup(1.0)), 2.0);
  EXPECT_NEAR(pickup(2.0), 2.0 * pickup(1.0), 1e-6);
}

TEST(HandDesign, HysteresisOffsetsByTheSideAReadingIsApproachedFrom) {
  HandDesign design;
  std::mt19937_64 rng(4);
  EXPECT_TRUE(hand_of(design).random_approach(rng).empty());  // no hysteresis: no draw
  design.hysteresis_counts = 4.0;
  SampleOptions options;
  options.design = design;
  options.glove_noise_counts = 0.0;
  const SampleHand hand(options);
  const HandPosture p = hand.examples()[2].glove_posture;
  const std::vector<double> flexing(18, 1.0), extending(18, -1.0);
  const auto a = hand.glove_counts(p, rng, flexing), b = hand.glove_counts(p, rng, extending);
  for (std::size_t s = 0; s < a.size(); ++s) {
    EXPECT_GE(std::abs(a[s] - b[s]), 3.0) << s;
    EXPECT_LE(std::abs(a[s] - b[s]), 5.0) << s;
    // Approached by flexing, a sensor reads less bent: lower on one that counts up.
    EXPECT_EQ(a[s]<b[s], hand.sensor_curves()[s].gain> 0) << s;
  }
  const auto approach = hand.random_approach(rng);
  ASSERT_EQ(approach.size(), 18u);
  EXPECT_EQ(std::set<double>(approach.begin(), approach.end()).size(), 2u);
}

TEST(HandDesign, LessOfTheByteRangeMeansCoarserReadings) {
  HandDesign design;
  design.range_use_min = design.range_use_max = 0.8;
  const SampleHand wide = hand_of(design);
  design.range_use_min = design.range_use_max = 0.4;
  const SampleHand narrow = hand_of(design);
  for (std::size_t s = 0; s < 18; ++s)
    EXPECT_NEAR(narrow.sensor_curves()[s].gain, 0.5 * wide.sensor_curves()[s].gain, 1e-12) << s;
}

TEST(HandDesign, NegativeExamplesCanBeOnTheThumb) {
  SampleOptions options;
  options.seed = 2;  // (seed 1 happens to draw none of its 16 on the thumb)
  options.design.thumb_negatives = true;
  options.negative_examples = 16;
  const SampleHand hand(options);
  int thumbs = 0;
  for (const SampleExample& e : hand.examples()) {
    ASSERT_TRUE(e.negative);
    if (e.negative_finger != "thumb") continue;
    ++thumbs;
    const auto& g = e.glove_posture.angles_deg;
    const auto& m = e.marker_posture.angles_deg;
    EXPECT_GE(std::abs(m[kThumbMcp] - g[kThumbMcp]), 20.0 - 3 * 2.5);  // offset less re-grasp
    EXPECT_GE(std::abs(m[kThumbIp] - g[kThumbIp]), 20.0 - 3 * 2.5);
    for (int dip : {kIndexDip, kMiddleDip, kRingDip, kLittleDip})
      EXPECT_LE(std::abs(m[dip] - g[dip]), 2.5 * 2.5 + 1e-9);
  }
  EXPECT_GE(thumbs, 1);
}

TEST(HandDesign, ThePerformersOwnGraspsDifferFromTheTaughtOnes) {
  SampleOptions options;
  const SampleHand taught(options);
  options.design.grasp_variation_deg = 5.0;
  const SampleHand own(options);
  double largest = 0;
  for (std::size_t k = 0; k < 16; ++k) {
    for (int d = 0; d < kDofCount; ++d) {
      largest = std::max(largest, std::abs(own.examples()[k].glove_posture.angles_deg[d] -
                                           taught.examples()[k].glove_posture.angles_deg[d]));
    }
  }
  EXPECT_GT(largest, 5.0);
  EXPECT_NE(own.evaluation().glove_posture.angles_deg,
            taught.evaluation().glove_posture.angles_deg);
}

TEST(HandDesign, FreePosturesLeaveTheExamplesRangeButNotTheJoints) {
  const SampleHand hand{SampleOptions{}};
  std::array<double, kDofCount> lo, hi;
  lo.fill(INFINITY);
  hi.fill(-INFINITY);
  for (const SampleExample& e : hand.examples()) {
    for (int d = 0; d < kDofCount; ++d) {
      lo[d] = std::min(lo[d], e.glove_posture.angles_deg[d]);
      hi[d] = std::max(hi[d], e.glove_posture.angles_deg[d]);
    }
  }
  std::mt19937_64 rng(8);
  int outside = 0;
  for (int i = 0; i < 300; ++i) {
    const HandPosture p = hand.free_posture(rng);
    bool any = false;
    for (int d = 0; d < kDofCount; ++d) {
      any = any || p.angles_deg[d] < lo[d] - 1e-9 || p.angles_deg[d] > hi[d] + 1e-9;
      EXPECT_GE(p.angles_deg[d], -70.0);
      EXPECT_LE(p.angles_deg[d], 110.0);
    }
    outside += any;
  }
  EXPECT_GT(outside, 120);  // most leave the examples' range somewhere ...
  EXPECT_LT(outside, 300);  // ... but not all
}

}  // namespace
}  // namespace glovebake
