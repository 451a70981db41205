#pragma once
// Rigid motions of segments: what posing produces and the exporter bakes.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace glovebake {

/// x ↦ rotation · x + translation_mm, millimetres: the one rigid-transform value of the scalar
/// code. For a posed segment: its motion from reference pose 0 to the pose, in world
/// coordinates (markers_posed = motion(p_0)); for a segment relative to its parent (the paper's
/// eq. 5, p' = R (p_0 − O) + t + O about the origin O): about(R, t, O). The SIMD kernel keeps
/// its structure-of-arrays form (posing/block_motion.h).
struct RigidMotion {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();

  /// x ↦ q (x − origin) + t + origin: a rotation about `origin`, then t.
  static RigidMotion about(const Eigen::Quaterniond& q, const Eigen::Vector3d& t_mm,
                           const Eigen::Vector3d& origin_mm) {
    return {q, t_mm + origin_mm - q * origin_mm};
  }

  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return rotation * x + translation_mm; }

  /// (this ∘ b)(x) = this(b(x)): b first. The product's rotation is renormalised, so chains
  /// stay unit.
  RigidMotion operator*(const RigidMotion& b) const {
    return {(rotation * b.rotation).normalized(), rotation * b.translation_mm + translation_mm};
  }

  /// x ↦ rotation⁻¹ (x − translation_mm).
  RigidMotion inverse() const {
    const Eigen::Quaterniond back = rotation.conjugate();
    return {back, -(back * translation_mm)};
  }
};

/// A baked take: per frame, per segment world motion from pose 0. Frame f is at time f / fps.
struct PoseTrack {
  std::string name;
  double fps = 0.0;
  std::size_t segment_count = 0;
  std::vector<RigidMotion> motions;  // frame-major: [frame * segment_count + segment]

  std::size_t frame_count() const { return segment_count ? motions.size() / segment_count : 0; }
  const RigidMotion& at(std::size_t frame, std::size_t segment) const {
    return motions[frame * segment_count + segment];
  }
};

/// A posed motion's rotation may be this far from unit length (|q| within 1 ± this) before
/// baking it is an error; within it, it is normalised.
inline constexpr double kUnitRotationTolerance = 1e-6;

/// Whether a posed motion can be baked: finite, its rotation unit within kUnitRotationTolerance.
inline bool bakeable(const RigidMotion& m) {
  constexpr double lo = (1.0 - kUnitRotationTolerance) * (1.0 - kUnitRotationTolerance);
  constexpr double hi = (1.0 + kUnitRotationTolerance) * (1.0 + kUnitRotationTolerance);
  const double n2 = m.rotation.coeffs().squaredNorm();  // NaN fails the range
  return n2 >= lo && n2 <= hi && m.translation_mm.allFinite();
}

/// What is wrong with segment `segment`'s posed motion, for the error that names its frame
/// (the exporter's and the reducer's one text); empty when it is bakeable.
std::string motion_problem(const RigidMotion& m, std::string_view segment);

/// The keys of one segment (node) as the exporter writes them: ascending frame indices into the
/// track and, per key, its value. A channel with several keys always has the first and the
/// last frame; a channel that the tolerance lets hold one value has the single key {0}, held
/// over the whole take.
///
/// Values (node-local TRS in the rig frame: rotation, translation in mm) are exactly what the
/// file stores, already rounded to its storage (key_translation_mm / key_rotation below), so
/// that a check of the selection sees what a viewer sees. They need not be the track's own
/// values at those frames: the reduction fits them. Empty = the track's values at the frames.
/// A single key equal to the rest value (identity rotation; translation pivot − parent pivot,
/// unrounded) stands for "no channel": the exporter omits it and the node's rest TRS applies.
struct KeySelection {
  std::vector<std::uint32_t> rotation_frames;
  std::vector<std::uint32_t> translation_frames;
  std::vector<Eigen::Quaterniond>
      rotations;  // one per rotation frame, as stored (not renormalised)
  std::vector<Eigen::Vector3d> translations_mm;  // one per translation frame
  /// Rotations stored as normalised signed shorts (glTF componentType 5122, normalized: every
  /// component of `rotations` is c / 32767 for an integer c), else as floats.
  bool rotation_shorts = false;
};

/// A translation key as glTF stores it: float metres, back in mm (exact: 1000 · float).
inline Eigen::Vector3d key_translation_mm(const Eigen::Vector3d& mm) {
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) out[i] = 1000.0 * double(static_cast<float>(0.001 * mm[i]));
  return out;
}

/// A unit rotation key as glTF stores it: float components, or normalised shorts c / 32767
/// (rounded to nearest; a reader decodes max(c / 32767, -1) and renormalises).
inline Eigen::Quaterniond key_rotation(const Eigen::Quaterniond& unit, bool shorts) {
  Eigen::Vector4d c = unit.coeffs();
  for (int i = 0; i < 4; ++i) {
    c[i] = shorts ? std::round(c[i] * 32767.0) / 32767.0 : double(static_cast<float>(c[i]));
  }
  return Eigen::Quaterniond(c[3], c[0], c[1], c[2]);
}

}  // namespace glovebake
