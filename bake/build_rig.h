#pragma once
// A performer's rig from the standard template (`glovebake rig`): the 18-segment tree and its
// driving sensors (core/hand_template.h), the reference capture's markers matched to segments
// by name (`<segment>_1`, `_2`, `_3`, ..., or the labels a marker map gives them), a mesh per
// segment by file name (`<segment>.ply|.obj|.stl|.off`), and an optional sensor map renaming
// the sensors.

#include <filesystem>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/hand.h"
#include "importers/check_mesh.h"

namespace glovebake {

enum class HandSide { right, left };

struct RigRequest {
  std::filesystem::path reference_markers;  // the static open-hand capture (TRC, CSV, C3D)
  std::filesystem::path meshes_dir;         // one mesh per segment, named after it; empty:
                                            // no meshes (segment makes them from a scan)
  HandSide side = HandSide::right;          // the template: a left hand is the mirror image
  std::filesystem::path sensor_map;         // glovebake-sensors/1; empty: the template's names
  double mesh_units_to_mm = 1.0;            // the meshes' unit: 1 (mm) or 1000 (m)
  std::string name;                         // the rig's name; empty: "right hand" / "left hand"
  /// glovebake-markers/1: the template's marker names → the capture's labels, for a marker
  /// set named its own way; empty: the capture is labelled <segment>_<k>. The rig keeps the
  /// capture's labels (the posture sessions' captures use them too).
  std::filesystem::path marker_map;
};

struct RigSegmentReport {
  std::string name;
  std::vector<std::string> markers;  // the labels matched, in order
  std::filesystem::path mesh;
  MeshReport mesh_check;            // inspect's checks
  double farthest_marker_mm = 0.0;  // the largest distance of a marker from its mesh's nearest
  std::string farthest_marker;      // vertex (markers sit on the skin: a few mm)
};

struct RigResult {
  HandRig rig;  // reference_mm from the capture, mesh paths as found
  std::vector<RigSegmentReport> segments;
  /// Everything missing or wrong, each naming its file and place (a segment's missing markers
  /// with the labels expected, a missing mesh with the file names expected, a mesh that cannot
  /// be read, markers never present or collinear, the other hand): the rig may be written only
  /// when there is none.
  std::vector<InputError> problems;
  /// What inspect would report and more: mesh findings (open, inward, self-intersecting),
  /// markers far from their mesh, labels and mesh files that match no segment.
  std::vector<std::string> warnings;
};

/// Matches the template to the files. Throws InputError only when the reference capture or the
/// sensor map cannot be read or the meshes folder is not one.
RigResult build_rig(const RigRequest& request);

/// Writes `result.rig` to `path` (hand.json, paths relative to its folder) atomically, after
/// reading it back as every command does (read_hand); a failure there is an InputError naming
/// `path` and leaves no file. Throws OutputError.
void write_rig(const std::filesystem::path& path, const RigRequest& request,
               const RigResult& result);

/// Which hand the markers and meshes are: the little finger's side × the fingers' direction
/// against the back of the hand (the palm's markers above its mesh). 0 when the rig cannot
/// tell (no palm mesh, degenerate geometry), +1 right, -1 left.
int handedness(const HandRig& rig, const std::vector<TriangleMesh>& meshes_mm);

}  // namespace glovebake
