#pragma once
// The sample hand's anatomy (internal to samples/): segment dimensions, surface shapes, marker
// sites and sliding joints. Rig frame and units as in samples/sample_hand.h.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "samples/sample_hand.h"

namespace glovebake::sample_model {

/// An elliptical (exponent 2) or rounded-rectangular (exponent > 2) cross-section in the
/// segment's local (lateral, dorsal) plane, millimetres.
struct CrossSection {
  double lateral_centre = 0.0;
  double dorsal_centre = 0.0;
  double half_width = 1.0;
  double half_thickness = 1.0;
};

/// A segment surface swept along its local distal axis: body from y0 to y1 with cross-sections
/// blended start -> middle -> end, closed by elliptical domes cap0 / cap1 long. Local x =
/// `lateral`, y = `distal`, z = `dorsal` (right-handed), from `origin` (rig frame, pose 0).
struct SegmentShape {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d lateral = Eigen::Vector3d::UnitX();
  Eigen::Vector3d distal = Eigen::Vector3d::UnitY();
  Eigen::Vector3d dorsal = Eigen::Vector3d::UnitZ();
  double y0 = 0.0, y1 = 1.0;
  double cap0 = 1.0, cap1 = 1.0;
  CrossSection start, middle, end;
  double exponent = 2.0;
  int around = 32;
  int body_rings = 15;
  int cap_rings = 7;
};

/// Where a marker sits: body parameter t in [0, 1] and lateral position as a fraction of the
/// half width (-1..1), on the dorsal side, lifted off the skin along the surface normal.
struct MarkerSite {
  double t = 0.5;
  double lateral_fraction = 0.0;
};

inline constexpr double kMarkerLiftMm = 2.5;  // marker centre above the skin

/// A joint whose centre slides with flexion (all vectors in the rig frame, pose 0):
///   x -> c(θ) + R x_rel,  R = outer · inner · twist,  c(θ) = c0 + R_outer(slide(θ)),
///   slide(θ) = r|r| (slide_long_mm · long_dir + slide_palmar_mm · palmar_dir), r = θ /
///   slide_range_deg,
/// θ the primary DOF. The primary DOF rotates about primary_axis; a secondary DOF (or -1)
/// rotates about secondary_axis, outside the primary rotation unless secondary_inside.
struct JointModel {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  int primary_dof = -1;
  Eigen::Vector3d primary_axis = -Eigen::Vector3d::UnitX();
  int secondary_dof = -1;
  Eigen::Vector3d secondary_axis = Eigen::Vector3d::UnitZ();
  bool secondary_inside = false;
  Eigen::Vector3d twist_axis = Eigen::Vector3d::UnitY();
  double twist_per_deg = 0.0;  // axial rotation per degree of the primary DOF
  Eigen::Vector3d long_dir = Eigen::Vector3d::UnitY();
  Eigen::Vector3d palmar_dir = -Eigen::Vector3d::UnitZ();
  double slide_long_mm = 0.0;
  double slide_palmar_mm = 0.0;
  double slide_range_deg = 90.0;    // the full slide is reached at this angle
  double axis_drift_per_deg = 0.0;  // the primary axis turns about long_dir with the primary DOF
};

struct SegmentModel {
  std::string name;
  int parent = -1;     // index in segment_models()
  std::string sensor;  // driving sensor name, empty for the root
  SegmentShape shape;
  std::array<MarkerSite, 3> sites;
  JointModel joint;  // relative to the parent; unused for the root
};

/// The section at body parameter t in [0, 1] (smooth blend start -> middle -> end).
CrossSection section_at(const SegmentShape& shape, double t);

/// Signed power: the superellipse |x|^n + |z|^n = 1 is (spow(cos φ, 2/n), spow(sin φ, 2/n)).
double spow(double v, double p);

/// The 18 glove channels, in the glove's order.
const std::vector<std::string>& sensor_names();

/// The 18 segments of a right hand of `design`'s anatomy and joints at size 1 (the sample's
/// own with the default design), root first, parents before children. Mirroring and size are
/// the caller's (SampleHand's) to apply.
std::vector<SegmentModel> segment_models(const HandDesign& design);

/// Surface point of `shape` at body parameter t and angle phi around the axis (phi = 90° is the
/// dorsal midline), and its outward unit normal; rig frame.
void surface_at(const SegmentShape& shape, double t, double phi, Eigen::Vector3d& point,
                Eigen::Vector3d& normal);

/// Noise-free pose-0 marker centre for `site` on `shape`.
Eigen::Vector3d marker_position(const SegmentShape& shape, const MarkerSite& site);

/// The joint's motion of the child relative to its parent (pose-0 coordinates).
Eigen::Isometry3d joint_motion(const JointModel& joint, const HandPosture& posture);

/// World motion from pose 0 of every segment of `segments`, in their order.
std::vector<Eigen::Isometry3d> segment_poses(const std::vector<SegmentModel>& segments,
                                             const HandPosture& posture);

/// The closed triangle mesh of `shape` (with area-weighted vertex normals).
TriangleMesh build_mesh(const SegmentShape& shape);

}  // namespace glovebake::sample_model
