#pragma once
// One hand scan into the rig's segment meshes (`glovebake segment`, docs/your-own-hand.md step
// 3): the scan registered to the reference markers, the joints estimated, every scan triangle
// given to the segment whose bone is nearest (so the cuts fall at the joints), and each piece
// closed where it was cut. No files: the command reads and writes.

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/examples.h"
#include "core/hand.h"
#include "core/mesh.h"
#include "posing/joint_centres.h"

namespace glovebake {

/// The scan's frame to the rig's: x ↦ R (scale · x) + t (mm).
struct ScanPlacement {
  double scale = 1.0;  // mm per scan unit
  std::string units;   // "mm", "cm", "in" or "m"
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();
  double rms_mm = 0.0;         // the rigid fit's residual over the picked markers
  int markers = 0;             // pairs used
  double on_surface_mm = 0.0;  // the picked markers' median distance from the scan's vertices
};

/// Picked markers further than this from the scan (median) are not on it in any unit.
inline constexpr double kMaxPickedDistanceMm = 15.0;

/// From markers picked on the scan (millimetres, the scan's frame; NaN = not picked; one per
/// rig marker) to the rig's reference markers: the scan's unit is the one that puts them on its
/// surface (a scan file states none), then a rigid fit, so picking error does not resize the
/// performer. InputError (naming `source`) with fewer than 3 pairs, collinear ones, or markers
/// on the scan in no unit.
ScanPlacement place_scan(const TriangleMesh& scan, std::span<const Eigen::Vector3d> picked_mm,
                         const HandRig& rig, const std::string& source);

/// The scan moved into the rig's frame by `placement`.
TriangleMesh placed(TriangleMesh scan, const ScanPlacement& placement);

struct SegmentScanOptions {
  double prior_weight = 1e-4;  // joint_centres' pull toward the scan-based prior
};

/// One segment's closed mesh and what it is made of.
struct ScanPiece {
  TriangleMesh mesh;       // rig frame, mm: its scan triangles and the caps
  TriangleMesh scan_part;  // only its scan triangles (the coloured preview)
  std::size_t scan_triangles = 0;
  double scan_area_mm2 = 0.0;
  double cut_area_mm2 = 0.0;  // the caps that close it
  int cuts = 0;               // holes closed
  double volume_mm3 = 0.0;
  bool closed = false, outward = false, self_intersecting = false;
  std::vector<std::string> findings;  // check_mesh's, empty when fine
};

struct SegmentedScan {
  std::vector<int> labels;                 // per scan triangle: the rig segment it went to
  std::vector<ScanPiece> pieces;           // per rig segment
  std::vector<JointCentre> joints;         // per rig segment (the root's unused)
  std::vector<Eigen::Vector3d> priors_mm;  // the joints' scan-based priors
  std::size_t snapped = 0;                 // triangles the cuts' move onto creases changed
  std::size_t relabelled = 0;              // triangles moved to join their piece's main part
};

/// Splits `scan` (rig frame, mm, any number of closed or open shells) into one mesh per rig
/// segment. Joints: each segment's joint with its parent, first from the template's proportion
/// (template_joint_fraction) moved to the middle of the scan's thickness there (along the
/// normal of the segment's markers), then from the examples' relative motions (joint_centres)
/// when `examples` are given. Bones: from a segment's joint to each child's joint; a leaf's
/// continues its parent's direction past its joint, the root's runs from its child's joint back
/// through its markers. A triangle walks down the tree into a child past the child's joint
/// plane when the child's subtree has the nearest bone (a segment hinged along its own length,
/// beside its parent, has no plane); the cuts then move onto the creases beside them
/// (snap_cuts_to_creases); stray bits, zigzag teeth and pinches are cleaned up; each segment's
/// triangles are closed by caps (CGAL), the first way that passes check_mesh as written in
/// float (docs/method.md, "Splitting a scan"). InputError naming `source` for a scan without
/// triangles or a segment that gets none.
SegmentedScan segment_scan(const TriangleMesh& scan, const HandRig& rig,
                           std::span<const PostureExample> examples, const std::string& source,
                           const SegmentScanOptions& options = {});

/// The template's proportion for a segment's joint: where along the way from its parent's joint
/// (the root's: its marker centroid) to its own marker centroid the joint lies (0 the parent's
/// joint, 1 its own markers).
double template_joint_fraction(const std::string& segment);

/// A colour per segment for previews (sRGB 0..1, distinct neighbours).
Eigen::Vector3f segment_colour(int segment);

}  // namespace glovebake
