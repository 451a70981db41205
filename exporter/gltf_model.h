#pragma once
// Internal to the exporter: the tinygltf model that the glTF object writers (exporter/gltf_*.cpp,
// one per object kind) fill for write_gltf.cpp, and what they share. tinygltf's types stay in
// exporter/'s .cpp files and these internal headers; write_gltf.h does not see them.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "core/hand.h"
#include "exporter/node_keys.h"
#include "importers/tinygltf.h"

namespace glovebake::detail {

inline constexpr double kMmToM = 0.001;
inline constexpr const char* kDracoExtension = "KHR_draco_mesh_compression";

/// The rig as the file places it (write_gltf.h: C = kMmToM · axes).
struct RigPlacement {
  const HandRig& rig;
  Eigen::Matrix3d axes;                    // rig → glTF axes, a signed permutation
  std::vector<Eigen::Vector3d> pivots_mm;  // node origins, one per segment, in the rig's axes

  /// Segment s's node origin in the file: C · pivot_mm, metres.
  Eigen::Vector3d pivot_m(std::size_t s) const { return kMmToM * (axes * pivots_mm[s]); }
};

/// A rotation at rest: q is ±identity within kConstantTolerance (node_keys.h).
inline bool is_identity(const Eigen::Quaterniond& q) {
  const Eigen::Vector4d c = q.coeffs();  // x y z w
  return (c - Eigen::Vector4d(0, 0, 0, 1)).lpNorm<Eigen::Infinity>() <= kConstantTolerance ||
         (c + Eigen::Vector4d(0, 0, 0, 1)).lpNorm<Eigen::Infinity>() <= kConstantTolerance;
}

}  // namespace glovebake::detail
