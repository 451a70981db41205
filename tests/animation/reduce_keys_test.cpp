#include "animation/reduce_keys.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <vector>

#include "animation/smooth.h"
#include "core/errors.h"
#include "posing/calibrate.h"
#include "posing/pose.h"
#include "samples/sample_hand.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

// Pivots as the exporter falls back to for the root: the reference-marker centroid per segment.
// (Farther from the joints than estimate_pivots_mm's, so the translation channels move more.)
std::vector<Eigen::Vector3d> centroid_pivots(const HandRig& rig) {
  std::vector<Eigen::Vector3d> pivots;
  for (const Segment& segment : rig.segments) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int m : segment.markers) sum += rig.reference_mm[std::size_t(m)];
    pivots.push_back(sum / double(segment.markers.size()));
  }
  return pivots;
}

struct Sample {
  SampleHand hand;
  HandModel model;
  PoseTrack track;  // fist_to_open at 120 Hz
  Sample() : hand(), model(calibrate(hand.rig(), examples(hand))) {
    track =
        pose_take(model.rig, model.completion, hand.fist_to_open().glove, SampleHand::kTakeRateHz);
  }
  static std::vector<PostureExample> examples(const SampleHand& hand) {
    std::vector<PostureExample> out;
    for (const SampleExample& e : hand.examples()) out.push_back(e.example);
    return out;
  }
};

const Sample& sample() {
  static const Sample s;
  return s;
}

// An independent reconstruction (4x4 matrices, Eigen's slerp, its own key lookup) of the
// reduced animation: the max distance over every frame of every given point per segment.
double independent_error(const PoseTrack& track, const HandRig& rig,
                         const std::vector<Eigen::Vector3d>& pivots,
                         const std::vector<KeySelection>& selection,
                         const std::vector<std::vector<Eigen::Vector3d>>& points) {
  const std::size_t n = track.frame_count(), segments = rig.segments.size();
  const auto world = [&](std::size_t k, std::size_t s) {
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    m.linear() = track.at(k, s).rotation.toRotationMatrix();
    m.translation() = track.at(k, s).translation_mm;
    return m * Eigen::Translation3d(pivots[s]);
  };
  // Full local TRS per frame, rotation signs continuous.
  std::vector<std::vector<Eigen::Quaterniond>> q(segments);
  std::vector<std::vector<Eigen::Vector3d>> t(segments);
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t s = 0; s < segments; ++s) {
      const int p = rig.segments[s].parent;
      const Eigen::Isometry3d local =
          p < 0 ? world(k, s) : world(k, std::size_t(p)).inverse() * world(k, s);
      Eigen::Quaterniond r(local.rotation());
      if (k > 0 && r.dot(q[s].back()) < 0) r.coeffs() *= -1;
      q[s].push_back(r);
      t[s].push_back(local.translation());
    }
  }
  // The keys around frame k: indices i, j into the channel's frames and the parameter u, from
  // the key times as a file stores them (float seconds), as a viewer interpolates.
  const auto time_s = [&](std::size_t k) {
    return double(static_cast<float>(double(k) / track.fps));
  };
  const auto bracket = [&](const std::vector<std::uint32_t>& keys, std::size_t k, double& u) {
    const auto after = std::upper_bound(keys.begin(), keys.end(), std::uint32_t(k));
    const std::size_t i = after == keys.begin() ? 0 : std::size_t(after - keys.begin()) - 1;
    if (i + 1 == keys.size() || k <= keys[i]) {
      u = 0;
      return std::pair<std::size_t, std::size_t>{i, i};
    }
    u = (time_s(k) - time_s(keys[i])) / (time_s(keys[i + 1]) - time_s(keys[i]));
    return std::pair<std::size_t, std::size_t>{i, i + 1};
  };
  // A key's value: the selection's (as stored: renormalised, as a viewer does), else the frame's.
  const auto rotation = [&](std::size_t s, std::size_t i) {
    const KeySelection& keys = selection[s];
    return keys.rotations.empty() ? q[s][keys.rotation_frames[i]] : keys.rotations[i].normalized();
  };
  const auto translation = [&](std::size_t s, std::size_t i) {
    const KeySelection& keys = selection[s];
    return keys.translations_mm.empty() ? t[s][keys.translation_frames[i]]
                                        : keys.translations_mm[i];
  };
  double worst = 0;
  std::vector<Eigen::Isometry3d> reduced(segments);
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t s = 0; s < segments; ++s) {
      double u = 0;
      const auto [ra, rb] = bracket(selection[s].rotation_frames, k, u);
      const Eigen::Quaterniond r = rotation(s, ra).slerp(u, rotation(s, rb));
      const auto [ta, tb] = bracket(selection[s].translation_frames, k, u);
      const Eigen::Vector3d tr = (1 - u) * translation(s, ta) + u * translation(s, tb);
      Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
      local.linear() = r.toRotationMatrix();
      local.translation() = tr;
      const int p = rig.segments[s].parent;
      reduced[s] = p < 0 ? local : reduced[std::size_t(p)] * local;
      const Eigen::Isometry3d full = world(k, s);
      for (const Eigen::Vector3d& x : points[s]) {
        worst = std::max(worst, (reduced[s] * (x - pivots[s]) - full * (x - pivots[s])).norm());
      }
    }
  }
  return worst;
}

std::vector<std::vector<Eigen::Vector3d>> marker_points(const HandRig& rig) {
  std::vector<std::vector<Eigen::Vector3d>> points(rig.segments.size());
  for (std::size_t s = 0; s < rig.segments.size(); ++s) {
    for (int m : rig.segments[s].markers) points[s].push_back(rig.reference_mm[std::size_t(m)]);
  }
  return points;
}

void expect_well_formed(const KeyReduction& r, std::size_t frames) {
  std::size_t total = 0;
  for (const KeySelection& s : r.segments) {
    for (const auto* keys : {&s.rotation_frames, &s.translation_frames}) {
      ASSERT_FALSE(keys->empty());
      total += keys->size();
      if (keys->size() == 1) {
        EXPECT_EQ(keys->front(), 0u);
        continue;
      }
      EXPECT_EQ(keys->front(), 0u);
      EXPECT_EQ(keys->back(), frames - 1);
      for (std::size_t i = 1; i < keys->size(); ++i) EXPECT_LT((*keys)[i - 1], (*keys)[i]);
    }
  }
  EXPECT_EQ(total, r.keys_after);
}

// The raw take is 8-bit glove counts with noise: the bound follows every quantisation step of
// the unreduced animation, so the raw take reduces less than a smoothed one (next test).
TEST(ReduceKeys, RawFistToOpenAtHalfMillimetreStaysWithinTheBound) {
  const Sample& s = sample();
  const HandRig& rig = s.model.rig;
  const std::vector<Eigen::Vector3d> pivots = centroid_pivots(rig);
  const double tolerance_mm = 0.5;
  const KeyReduction r = reduce_keys(s.track, rig, pivots, tolerance_mm);
  expect_well_formed(r, s.track.frame_count());
  ASSERT_EQ(s.track.frame_count(), 480u);  // 4 s at 120 Hz
  EXPECT_GE(r.keys_before, 30u * 480u);    // almost every channel moves
  EXPECT_GE(r.keys_before, 3 * r.keys_after) << r.keys_before << " -> " << r.keys_after;
  EXPECT_LE(r.max_error_mm, tolerance_mm);
  const ReductionError check = evaluate_reduction(s.track, rig, pivots, r.segments);
  EXPECT_EQ(check.max_error_mm, r.max_error_mm);
  EXPECT_LE(independent_error(s.track, rig, pivots, r.segments, marker_points(rig)),
            tolerance_mm + 1e-9);
  // Rotation keys as normalised shorts (components c / 32767), their rounding inside the bound.
  std::size_t shorts = 0;
  for (const KeySelection& keys : r.segments) {
    ASSERT_EQ(keys.rotations.size(), keys.rotation_frames.size());
    ASSERT_EQ(keys.translations_mm.size(), keys.translation_frames.size());
    if (!keys.rotation_shorts) continue;
    ++shorts;
    for (const Eigen::Quaterniond& q : keys.rotations) {
      for (int i = 0; i < 4; ++i)
        EXPECT_EQ(q.coeffs()[i], std::round(q.coeffs()[i] * 32767) / 32767);
    }
  }
  EXPECT_GE(shorts, rig.segments.size() - 1);
  // The root (forearm) does not move: one key each.
  EXPECT_EQ(r.segments[0].rotation_frames.size(), 1u);
  EXPECT_EQ(r.segments[0].translation_frames.size(), 1u);
  // Why the raw take reduces only about 3x: its frame-to-frame jitter (8-bit glove counts with
  // noise) is larger than the tolerance, so the bound has to follow the noise.
  EXPECT_GT(r.jitter_mm, 2 * tolerance_mm);
  std::cout << "fist_to_open 0.5 mm: " << r.keys_before << " -> " << r.keys_after << " keys ("
            << double(r.keys_before) / double(r.keys_after) << "x), max error " << r.max_error_mm
            << " mm, " << r.refinement_passes << " refinement passes, jitter " << r.jitter_mm
            << " mm\n";
}

TEST(ReduceKeys, MeshBoxCornersBoundEveryMeshVertex) {
  const Sample& s = sample();
  const HandRig& rig = s.model.rig;
  const std::vector<Eigen::Vector3d> pivots = centroid_pivots(rig);
  const double tolerance_mm = 0.5;
  const std::vector<TriangleMesh>& meshes = s.hand.meshes();
  const KeyReduction with_meshes = reduce_keys(s.track, rig, pivots, tolerance_mm, meshes);
  const KeyReduction markers_only = reduce_keys(s.track, rig, pivots, tolerance_mm);
  expect_well_formed(with_meshes, s.track.frame_count());
  EXPECT_LE(with_meshes.max_error_mm, tolerance_mm);
  // Every vertex, checked independently; markers alone do not bound the (larger) meshes.
  std::vector<std::vector<Eigen::Vector3d>> vertices(rig.segments.size());
  for (std::size_t n = 0; n < meshes.size(); ++n) {
    for (const Eigen::Vector3f& v : meshes[n].positions_mm) vertices[n].push_back(v.cast<double>());
  }
  EXPECT_LE(independent_error(s.track, rig, pivots, with_meshes.segments, vertices),
            tolerance_mm + 1e-9);
  EXPECT_GT(evaluate_reduction(s.track, rig, pivots, markers_only.segments, meshes).max_error_mm,
            markers_only.max_error_mm);
  EXPECT_GE(with_meshes.keys_after, markers_only.keys_after);
}

TEST(ReduceKeys, TighterToleranceKeepsMoreKeysAndZeroKeepsEveryFrame) {
  const Sample& s = sample();
  const HandRig& rig = s.model.rig;
  const std::vector<Eigen::Vector3d> pivots = centroid_pivots(rig);
  const KeyReduction coarse = reduce_keys(s.track, rig, pivots, 2.0);
  const KeyReduction fine = reduce_keys(s.track, rig, pivots, 0.05);
  EXPECT_LE(coarse.max_error_mm, 2.0);
  EXPECT_LE(fine.max_error_mm, 0.05);
  EXPECT_LT(coarse.keys_after, fine.keys_after);
  const KeyReduction all = reduce_keys(s.track, rig, pivots, 0.0);
  expect_well_formed(all, s.track.frame_count());
  EXPECT_EQ(all.keys_after, all.keys_before);
  EXPECT_LT(all.max_error_mm, 1e-4);  // the frames' own values, stored as floats
}

TEST(ReduceKeys, EvaluateReductionSeesADroppedKey) {
  // The check can fail: first and last frame only is far off for fist -> open.
  const Sample& s = sample();
  const HandRig& rig = s.model.rig;
  const std::vector<Eigen::Vector3d> pivots = centroid_pivots(rig);
  const std::uint32_t last = std::uint32_t(s.track.frame_count() - 1);
  KeySelection first_and_last;  // the frames' own values
  first_and_last.rotation_frames = first_and_last.translation_frames = {0, last};
  std::vector<KeySelection> ends(rig.segments.size(), first_and_last);
  const ReductionError e = evaluate_reduction(s.track, rig, pivots, ends);
  EXPECT_GT(e.max_error_mm, 5.0);
  EXPECT_GT(e.frame, 0u);
  EXPECT_LT(e.frame, last);
  // Without values the check sees the frames' values as floats; the independent one in double.
  EXPECT_NEAR(e.max_error_mm, independent_error(s.track, rig, pivots, ends, marker_points(rig)),
              1e-4);
}

// A two-segment rig: root at rest, a child turning about the z axis through its pivot.
HandRig hinge_rig() {
  HandRig rig;
  rig.sensors = {"s"};
  rig.marker_names = {"r1", "r2", "r3", "c1", "c2", "c3"};
  rig.reference_mm = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, 20, 0}, {0, 60, 0}, {10, 40, 0}};
  rig.segments = {{"root", -1, {0, 1, 2}, -1, "", nullptr, false},
                  {"child", 0, {3, 4, 5}, 0, "", nullptr, false}};
  return rig;
}

PoseTrack hinge_track(double total_angle_rad, std::size_t frames, const Eigen::Vector3d& pivot) {
  PoseTrack track;
  track.name = "hinge";
  track.fps = 100;
  track.segment_count = 2;
  for (std::size_t k = 0; k < frames; ++k) {
    track.motions.push_back({});
    const double angle = total_angle_rad * double(k) / double(frames - 1);
    RigidMotion m;
    m.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
    m.translation_mm = pivot - m.rotation * pivot;  // turns about the pivot
    track.motions.push_back(m);
  }
  return track;
}

TEST(ReduceKeys, UniformTurnAboutThePivotNeedsOnlyItsEnds) {
  const HandRig rig = hinge_rig();
  const std::vector<Eigen::Vector3d> pivots = {{0, 0, 0}, {0, 20, 0}};
  const PoseTrack track = hinge_track(std::numbers::pi / 2, 101, pivots[1]);
  const KeyReduction r = reduce_keys(track, rig, pivots, 0.01);
  EXPECT_EQ(r.keys_before, 1u + 1u + 101u + 1u);  // only the child's rotation moves
  EXPECT_EQ(r.segments[1].rotation_frames, (std::vector<std::uint32_t>{0, 100}));  // slerp is exact
  EXPECT_EQ(r.segments[1].translation_frames, (std::vector<std::uint32_t>{0}));
  EXPECT_EQ(r.segments[0].rotation_frames, (std::vector<std::uint32_t>{0}));
  EXPECT_EQ(r.keys_after, 5u);
  EXPECT_LT(r.max_error_mm, 1e-4);  // the float storage of the two keys
  EXPECT_NEAR(independent_error(track, rig, pivots, r.segments, marker_points(rig)), r.max_error_mm,
              1e-9);
}

// Ten minutes at 120 Hz: late in the take a float key time is off by up to 3e-5 s, 0.4 % of a
// frame, so interpolating with the exact frame ratio would let a fast segment exceed the bound
// in the file. The check uses the stored times: the bound holds for them.
TEST(ReduceKeys, TheBoundHoldsAtTheFileKeyTimesLateInALongTake) {
  const HandRig rig = hinge_rig();
  const std::vector<Eigen::Vector3d> pivots = {{0, 0, 0}, {0, 20, 0}};
  PoseTrack track;
  track.name = "long";
  track.fps = 120;
  track.segment_count = 2;
  const std::size_t frames = 72000;
  for (std::size_t k = 0; k < frames; ++k) {
    track.motions.push_back({});
    const double t = double(k) / 120.0;
    const double angle = 1.2 * std::sin(2.0 * std::numbers::pi * t / 0.9) +
                         0.4 * std::sin(2.0 * std::numbers::pi * t / 0.37);
    RigidMotion m;
    m.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
    m.translation_mm = pivots[1] - m.rotation * pivots[1];
    track.motions.push_back(m);
  }
  const double tolerance_mm = 0.5;
  const KeyReduction r = reduce_keys(track, rig, pivots, tolerance_mm);
  EXPECT_LT(r.keys_after, r.keys_before / 3);
  EXPECT_LE(r.max_error_mm, tolerance_mm);
  const double exact = independent_error(track, rig, pivots, r.segments, marker_points(rig));
  EXPECT_LE(exact, tolerance_mm);
  EXPECT_NEAR(exact, r.max_error_mm, 1e-9);
}

TEST(ReduceKeys, ProgressGoesFromNoStepToAllSteps) {
  const HandRig rig = hinge_rig();
  const std::vector<Eigen::Vector3d> pivots = {{0, 0, 0}, {0, 20, 0}};
  const PoseTrack track = hinge_track(1.0, 301, pivots[1]);
  std::vector<std::pair<std::size_t, std::size_t>> calls;
  reduce_keys(track, rig, pivots, 0.01, {},
              [&](std::size_t done, std::size_t of) { calls.emplace_back(done, of); });
  ASSERT_FALSE(calls.empty());
  EXPECT_EQ(calls.front(), (std::pair<std::size_t, std::size_t>{0, 2}));  // one window, twice
  EXPECT_EQ(calls.back(), (std::pair<std::size_t, std::size_t>{2, 2}));
  for (std::size_t i = 1; i < calls.size(); ++i) EXPECT_GT(calls[i].first, calls[i - 1].first);
  // Several windows on two threads: still from no step to all, called on this thread.
  calls.clear();
  const PoseTrack longer = hinge_track(1.0, 3 * kReduceWindowFrames + 10, pivots[1]);
  reduce_keys(
      longer, rig, pivots, 0.01, {},
      [&](std::size_t done, std::size_t of) { calls.emplace_back(done, of); }, 2);
  ASSERT_FALSE(calls.empty());
  EXPECT_EQ(calls.front(), (std::pair<std::size_t, std::size_t>{0, 8}));  // 4 windows, twice
  EXPECT_EQ(calls.back(), (std::pair<std::size_t, std::size_t>{8, 8}));
  for (std::size_t i = 1; i < calls.size(); ++i) EXPECT_GT(calls[i].first, calls[i - 1].first);
}

TEST(ReduceKeys, TurnsBeyondHalfARevolutionKeepKeysLessThanHalfATurnApart) {
  // 300° in one go: slerp between the ends would take the short way (−60°). Kept neighbours
  // stay less than 180° apart, so shortest-arc and plain slerp agree on every interval.
  const HandRig rig = hinge_rig();
  const std::vector<Eigen::Vector3d> pivots = {{0, 0, 0}, {0, 20, 0}};
  const PoseTrack track = hinge_track(300.0 * std::numbers::pi / 180.0, 121, pivots[1]);
  const KeyReduction r = reduce_keys(track, rig, pivots, 1.0);
  const auto& keys = r.segments[1].rotation_frames;
  ASSERT_GE(keys.size(), 3u);
  for (std::size_t i = 1; i < keys.size(); ++i) {
    EXPECT_LE(double(keys[i] - keys[i - 1]) * 300.0 / 120.0, 180.0) << i;  // degrees apart
  }
  EXPECT_LE(r.max_error_mm, 1.0);
  const double exact = independent_error(track, rig, pivots, r.segments, marker_points(rig));
  EXPECT_NEAR(exact, r.max_error_mm, 1e-9);
}

TEST(ReduceKeys, OffPivotTurnMovesTheTranslationChannel) {
  // The child turns about (0, 20) but its node origin is at (0, 40): its local translation
  // follows a circle, which lerp approximates; the bound still holds.
  const HandRig rig = hinge_rig();
  const std::vector<Eigen::Vector3d> pivots = {{0, 0, 0}, {0, 40, 0}};
  const PoseTrack track = hinge_track(std::numbers::pi / 2, 101, Eigen::Vector3d(0, 20, 0));
  const KeyReduction r = reduce_keys(track, rig, pivots, 0.1);
  EXPECT_GT(r.segments[1].translation_frames.size(), 2u);
  EXPECT_LE(r.max_error_mm, 0.1);
  EXPECT_LE(independent_error(track, rig, pivots, r.segments, marker_points(rig)), 0.1 + 1e-9);
}

TEST(ReduceKeys, SingleFrameAndEmptyTracks) {
  const HandRig rig = hinge_rig();
  const std::vector<Eigen::Vector3d> pivots = {{0, 0, 0}, {0, 20, 0}};
  const KeyReduction one = reduce_keys(hinge_track(1.0, 2, pivots[1]), rig, pivots, 0.5);
  EXPECT_LE(one.max_error_mm, 0.5);
  PoseTrack empty;
  empty.segment_count = 2;
  const KeyReduction none = reduce_keys(empty, rig, pivots, 0.5);
  EXPECT_EQ(none.keys_after, 0u);
  EXPECT_EQ(none.segments.size(), 2u);
}

TEST(ReduceKeys, NonFiniteOrNonUnitMotionIsAnInputError) {
  const HandRig rig = hinge_rig();
  const std::vector<Eigen::Vector3d> pivots = {{0, 0, 0}, {0, 20, 0}};
  PoseTrack track = hinge_track(1.0, 10, pivots[1]);
  track.motions[2 * 7 + 1].translation_mm.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_INPUT_ERROR(reduce_keys(track, rig, pivots, 0.5), "hinge", "frame 7", "child",
                     "not finite");
  track = hinge_track(1.0, 10, pivots[1]);
  track.motions[2 * 3].rotation.coeffs() *= 1.01;
  EXPECT_INPUT_ERROR(reduce_keys(track, rig, pivots, 0.5), "hinge", "frame 3", "root",
                     "unit quaternion");
}

// A hinge that wobbles (two sines) and, when `offset` is not zero, a root held away from the
// rig frame by it: frames at 120 Hz.
PoseTrack wobble_track(std::size_t frames, const Eigen::Vector3d& pivot,
                       const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  PoseTrack track;
  track.name = "wobble";
  track.fps = 120;
  track.segment_count = 2;
  for (std::size_t k = 0; k < frames; ++k) {
    const double t = double(k) / 120.0;
    const double angle = 0.8 * std::sin(2.0 * std::numbers::pi * t / 1.3) +
                         0.3 * std::sin(2.0 * std::numbers::pi * t / 0.41);
    RigidMotion root;
    root.translation_mm = offset;
    track.motions.push_back(root);
    RigidMotion m;
    m.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
    m.translation_mm = pivot - m.rotation * pivot + offset;
    track.motions.push_back(m);
  }
  return track;
}

void expect_same_selection(const KeyReduction& a, const KeyReduction& b) {
  ASSERT_EQ(a.segments.size(), b.segments.size());
  for (std::size_t s = 0; s < a.segments.size(); ++s) {
    EXPECT_EQ(a.segments[s].rotation_frames, b.segments[s].rotation_frames) << s;
    EXPECT_EQ(a.segments[s].translation_frames, b.segments[s].translation_frames) << s;
    EXPECT_EQ(a.segments[s].rotation_shorts, b.segments[s].rotation_shorts) << s;
    ASSERT_EQ(a.segments[s].rotations.size(), b.segments[s].rotations.size());
    for (std::size_t i = 0; i < a.segments[s].rotations.size(); ++i)
      EXPECT_EQ(a.segments[s].rotations[i].coeffs(), b.segments[s].rotations[i].coeffs());
    EXPECT_EQ(a.segments[s].translations_mm, b.segments[s].translations_mm) << s;
  }
  EXPECT_EQ(a.keys_before, b.keys_before);
  EXPECT_EQ(a.keys_after, b.keys_after);
  EXPECT_EQ(a.max_error_mm, b.max_error_mm);
  EXPECT_EQ(a.jitter_mm, b.jitter_mm);
}

// Rotation keys with a positive dot product from key to key (a viewer's slerp, and Blender's
// import, never go the long way round), across window ends too.
void expect_continuous_rotations(const KeyReduction& r) {
  for (const KeySelection& keys : r.segments) {
    for (std::size_t i = 1; i < keys.rotations.size(); ++i)
      EXPECT_GT(keys.rotations[i - 1].dot(keys.rotations[i]), 0.0) << i;
  }
}

// The sample's free-motion take over several windows: the same selection on one thread and
// on two; the bound holds across the window ends (every frame, checked independently).
TEST(ReduceKeys, SeveralWindowsGiveOneResultForAnyThreadCountWithinTheBound) {
  const Sample& s = sample();
  const HandRig& rig = s.model.rig;
  const SampleTake take = s.hand.long_take(40.0);  // 4800 frames: 3 windows
  const PoseTrack track = pose_take(rig, s.model.completion, take.glove, 120.0);
  ASSERT_GT(track.frame_count(), 2 * kReduceWindowFrames);
  const std::vector<Eigen::Vector3d> pivots = centroid_pivots(rig);
  const std::vector<TriangleMesh>& meshes = s.hand.meshes();
  const double tolerance_mm = 0.5;
  const KeyReduction one = reduce_keys(track, rig, pivots, tolerance_mm, meshes, {}, 1);
  const KeyReduction two = reduce_keys(track, rig, pivots, tolerance_mm, meshes, {}, 2);
  expect_same_selection(one, two);
  expect_well_formed(one, track.frame_count());
  expect_continuous_rotations(one);
  EXPECT_LE(one.max_error_mm, tolerance_mm);
  EXPECT_LT(one.keys_after, one.keys_before);
  EXPECT_EQ(evaluate_reduction(track, rig, pivots, one.segments, meshes).max_error_mm,
            one.max_error_mm);
  std::vector<std::vector<Eigen::Vector3d>> vertices(rig.segments.size());
  for (std::size_t n = 0; n < meshes.size(); ++n) {
    for (const Eigen::Vector3f& v : meshes[n].positions_mm) vertices[n].push_back(v.cast<double>());
  }
  EXPECT_LE(independent_error(track, rig, pivots, one.segments, vertices), tolerance_mm + 1e-9);
  // Every moving channel has a key at every window end.
  for (const KeySelection& keys : one.segments) {
    for (const auto* frames : {&keys.rotation_frames, &keys.translation_frames}) {
      if (frames->size() == 1) continue;
      for (std::size_t end = kReduceWindowFrames; end < track.frame_count();
           end += kReduceWindowFrames)
        EXPECT_TRUE(std::binary_search(frames->begin(), frames->end(), std::uint32_t(end)));
    }
  }
}

// A root that never moves stays one key over the whole take (at rest: an omitted channel; held
// away from the rest: one key with that value), as does the child's translation (it turns
// about its own origin); the moving rotation has keys at the window ends.
TEST(ReduceKeys, AChannelConstantOverTheWholeTakeStaysOneKey) {
  const HandRig rig = hinge_rig();
  const std::vector<Eigen::Vector3d> pivots = {{0, 0, 0}, {0, 20, 0}};
  const std::size_t frames = 3 * kReduceWindowFrames + 7;
  for (const Eigen::Vector3d& offset : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(5, -3, 2)}) {
    const PoseTrack track = wobble_track(frames, pivots[1], offset);
    const KeyReduction r = reduce_keys(track, rig, pivots, 0.1, {}, {}, 2);
    expect_well_formed(r, frames);
    EXPECT_EQ(r.segments[0].rotation_frames, (std::vector<std::uint32_t>{0}));
    EXPECT_EQ(r.segments[0].translation_frames, (std::vector<std::uint32_t>{0}));
    EXPECT_EQ(r.segments[1].translation_frames, (std::vector<std::uint32_t>{0}));
    EXPECT_EQ(r.keys_before, 1u + 1u + frames + 1u);
    EXPECT_NEAR((r.segments[0].translations_mm[0] - offset).norm(), 0.0, 1e-4);
    const auto& keys = r.segments[1].rotation_frames;
    EXPECT_GT(keys.size(), 8u);
    for (std::size_t end = 0; end < frames; end += kReduceWindowFrames)
      EXPECT_TRUE(std::binary_search(keys.begin(), keys.end(), std::uint32_t(end))) << end;
    EXPECT_LE(r.max_error_mm, 0.1);
    EXPECT_LE(independent_error(track, rig, pivots, r.segments, marker_points(rig)), 0.1 + 1e-9);
  }
}

// Takes shorter than a window, of exactly a window and one frame more, and one frame past the
// first window's end (a second window of one interval): well formed and within the bound.
TEST(ReduceKeys, TakesAroundTheWindowLengthKeepTheBound) {
  const HandRig rig = hinge_rig();
  const std::vector<Eigen::Vector3d> pivots = {{0, 0, 0}, {0, 40, 0}};  // off pivot: both move
  const std::size_t w = kReduceWindowFrames;
  for (const std::size_t frames : {std::size_t(1), std::size_t(2), std::size_t(3), std::size_t(50),
                                   w - 1, w, w + 1, w + 2, 2 * w + 1}) {
    const PoseTrack track = wobble_track(frames, Eigen::Vector3d(0, 20, 0));
    const KeyReduction r = reduce_keys(track, rig, pivots, 0.2, {}, {}, 2);
    expect_well_formed(r, frames);
    EXPECT_LE(r.max_error_mm, 0.2) << frames;
    EXPECT_LE(independent_error(track, rig, pivots, r.segments, marker_points(rig)), 0.2 + 1e-9)
        << frames;
    expect_same_selection(r, reduce_keys(track, rig, pivots, 0.2, {}, {}, 1));
    const auto& keys = r.segments[1].rotation_frames;
    if (frames > w + 1) {
      EXPECT_TRUE(std::binary_search(keys.begin(), keys.end(), std::uint32_t(w))) << frames;
    } else if (frames > 3) {
      EXPECT_LT(keys.size(), frames / 2) << frames;  // one window: no key forced inside
    }
  }
}

// A reader that hands out a few frames at a time (as a posing reader does) gives the same
// selection as the track read in place.
class FewFramesReader final : public MotionReader {
 public:
  explicit FewFramesReader(const PoseTrack& track) : track_(track) {}
  std::span<const RigidMotion> read(std::size_t begin) override {
    EXPECT_GE(begin, last_) << "frames are read in ascending order";
    last_ = begin;
    const std::size_t n = std::min<std::size_t>(7, track_.frame_count() - begin);
    return std::span(track_.motions).subspan(begin * 2, n * 2);
  }

 private:
  const PoseTrack& track_;
  std::size_t last_ = 0;
};

TEST(ReduceKeys, AStreamReadAFewFramesAtATimeGivesTheTracksSelection) {
  const HandRig rig = hinge_rig();
  const std::vector<Eigen::Vector3d> pivots = {{0, 0, 0}, {0, 40, 0}};
  const PoseTrack track = wobble_track(2 * kReduceWindowFrames + 100, Eigen::Vector3d(0, 20, 0));
  TakeStream stream{track.name,
                    track.fps,
                    track.frame_count(),
                    [&track] { return std::make_unique<FewFramesReader>(track); },
                    {},
                    {},
                    {}};
  for (const unsigned threads : {1u, 2u}) {
    expect_same_selection(reduce_keys(stream, rig, pivots, 0.2, {}, {}, threads),
                          reduce_keys(track, rig, pivots, 0.2));
  }
}

// A bad motion in a later window is named by its take frame; of two, the first, on any number
// of threads.
TEST(ReduceKeys, ABadMotionInALaterWindowIsNamedByItsFrame) {
  const HandRig rig = hinge_rig();
  const std::vector<Eigen::Vector3d> pivots = {{0, 0, 0}, {0, 20, 0}};
  PoseTrack track = wobble_track(4 * kReduceWindowFrames, pivots[1]);
  const std::size_t first = 2 * kReduceWindowFrames + 5, second = 3 * kReduceWindowFrames + 1;
  track.motions[2 * second + 1].rotation.coeffs() *= 1.01;
  track.motions[2 * first + 1].translation_mm.y() = std::numeric_limits<double>::infinity();
  const std::string where = "frame " + std::to_string(first) + ":";
  for (const unsigned threads : {1u, 2u}) {
    EXPECT_INPUT_ERROR(reduce_keys(track, rig, pivots, 0.5, {}, {}, threads), "wobble",
                       where.c_str(), "child", "not finite");
  }
}

// What `bake --smooth 4,0.01 --tolerance-mm 0.5` does to the take: a light One Euro filter
// (4 Hz at rest) before posing, then the reduction. The target: >= 5x fewer keys.
TEST(ReduceKeys, SmoothedFistToOpenAtHalfMillimetreHasFiveTimesFewerKeysWithinTheBound) {
  const Sample& s = sample();
  const HandRig& rig = s.model.rig;
  const GloveTake glove =
      smooth(s.hand.fist_to_open().glove, SampleHand::kTakeRateHz, {4.0, 0.01, 1.0});
  const PoseTrack track = pose_take(rig, s.model.completion, glove, SampleHand::kTakeRateHz);
  const std::vector<Eigen::Vector3d> pivots = centroid_pivots(rig);
  const double tolerance_mm = 0.5;
  const KeyReduction r = reduce_keys(track, rig, pivots, tolerance_mm);
  expect_well_formed(r, track.frame_count());
  EXPECT_GE(r.keys_before, 30u * 480u);
  EXPECT_GE(r.keys_before, 5 * r.keys_after) << r.keys_before << " -> " << r.keys_after;
  EXPECT_LE(r.max_error_mm, tolerance_mm);
  EXPECT_LE(independent_error(track, rig, pivots, r.segments, marker_points(rig)),
            tolerance_mm + 1e-9);
  EXPECT_LT(r.jitter_mm, tolerance_mm);  // smoothed: the jitter is inside the tolerance
  std::cout << "smoothed fist_to_open 0.5 mm: " << r.keys_before << " -> " << r.keys_after
            << " keys (" << double(r.keys_before) / double(r.keys_after) << "x), max error "
            << r.max_error_mm << " mm, jitter " << r.jitter_mm << " mm\n";
}

}  // namespace
}  // namespace glovebake
