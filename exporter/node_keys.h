#pragma once
// The exporter's animation keys of one take: node-local TRS per frame as the glTF stores it,
// computed from the take's world motions a run of frames per thread (internal to exporter/).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/hand.h"
#include "exporter/write_gltf.h"

namespace glovebake::detail {

/// A channel is "constant" when every key is this close to the first (metres / quaternion units).
inline constexpr double kConstantTolerance = 1e-9;

/// One node's keys: float values as written (translation x y z in metres, rotation x y z w, unit
/// in float and hemisphere-continuous from key to key), the first key in double, and whether a
/// channel is constant (every key within kConstantTolerance of the first, compared in double).
struct NodeKeys {
  const float* translation = nullptr;  // 3 per frame
  const float* rotation = nullptr;     // 4 per frame
  Eigen::Vector3d first_translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond first_rotation = Eigen::Quaterniond::Identity();
  bool translation_constant = true;
  bool rotation_constant = true;
};

struct TakeKeys {
  std::size_t frames = 0;
  std::unique_ptr<float[]> storage;  // what the NodeKeys point into
  std::vector<NodeKeys> nodes;       // one per rig segment
};

/// "take '<name>'": how errors and warnings about a take name it.
std::string take_source(const TakeStream& take);

/// Node n's keys: the node-local TRS of core/node_local.h (pivots_mm: the rig's pivots, in its
/// axes), moved to glTF's as C L C⁻¹ with C = `axes` (a signed permutation) times 0.001.
/// `threads` runs of frames are read and converted at once (the result does not depend on it).
/// Throws InputError("take '<name>'", "frame <f>") for the first non-finite motion or rotation
/// farther than kUnitRotationTolerance from unit length (motion_problem, core/motion.h), and
/// whatever a reader throws (the first
/// run's, by frame, when several fail).
/// `progress` (may be empty) is called from the calling thread with the frames done so far.
TakeKeys node_keys(const HandRig& rig, const TakeStream& take, const Eigen::Matrix3d& axes,
                   std::span<const Eigen::Vector3d> pivots_mm, unsigned threads,
                   const std::function<void(std::size_t)>& progress = {});

}  // namespace glovebake::detail
