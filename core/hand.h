#pragma once
// The hand rig: segments in a tree, their markers in reference pose 0, the glove's sensors.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/mesh.h"

namespace glovebake {

struct Segment {
  std::string name;
  int parent = -1;           // index into HandRig::segments; -1 for the root
  std::vector<int> markers;  // indices into HandRig::marker_names; at least 3, not collinear
  int sensor = -1;           // driving sensor, index into HandRig::sensors; -1 for the root
  std::string mesh_path;     // resolved path of the segment mesh; empty when the rig has none
  // The mesh itself, in mm, when the model file carries it (calibrate --embed-meshes); then
  // mesh_path is empty and no file is read.
  std::shared_ptr<const TriangleMesh> embedded_mesh;
  // The rig or model file named mesh_path absolutely (not relative to itself): a farm's
  // --path-map cannot rewrite it (bake/farm.h).
  bool mesh_path_absolute_in_file = false;
};

/// Invariants (established by read_hand): exactly one root, segments[0] is the root, and every
/// parent precedes its children (so a forward loop poses root to leaf). Names are unique.
struct HandRig {
  std::string name;
  std::vector<std::string> sensors;  // glove channel names, in the glove's order
  std::vector<Segment> segments;
  std::vector<std::string> marker_names;
  std::vector<Eigen::Vector3d> reference_mm;  // pose 0, one per marker_names entry, millimetres
  double mesh_units_to_mm = 1.0;              // the rig's "units": 1 for "mm", 1000 for "m"

  int find_segment(std::string_view name) const;
  int find_sensor(std::string_view name) const;
  int find_marker(std::string_view name) const;
};

/// The reference positions (mm, pose 0) of a segment's markers that are present (finite), in the
/// segment's marker order: the points its motion is measured on.
std::vector<Eigen::Vector3d> present_reference_mm(const HandRig& rig, int segment);

}  // namespace glovebake
