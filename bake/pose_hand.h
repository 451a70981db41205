#pragma once
// One static pose of the measured hand, for `glovebake pose`: the node origins a static glTF
// uses, the segment meshes posed and merged, and what to warn about the glove vector.

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/motion.h"
#include "posing/calibrate.h"

namespace glovebake {

/// Node origins at the joints (rig frame, mm), estimated from the model's own posture examples
/// (their measured relative motions, composed root to leaf): a single pose cannot tell where a
/// joint is.
std::vector<Eigen::Vector3d> example_pivots_mm(const HandModel& model);

/// Every segment mesh moved by its world motion (`world`: one per mesh), in the meshes' units,
/// one per segment (empty where the segment has no mesh). An attribute (normals, UVs, colours)
/// is kept only when every segment mesh with vertices has it, so one file can hold them all.
std::vector<TriangleMesh> posed_meshes(std::span<const TriangleMesh> meshes,
                                       std::span<const RigidMotion> world);

/// posed_meshes merged into one mesh (segment order).
TriangleMesh posed_mesh(std::span<const TriangleMesh> meshes, std::span<const RigidMotion> world);

/// One line per driving sensor of `phi` (model sensor order) outside the examples' range.
std::vector<std::string> out_of_range_warnings(const HandModel& model, std::span<const double> phi);

}  // namespace glovebake
