#pragma once
// Example transforms: per posture example and segment, the rigid motion from reference pose 0
// relative to the parent segment (paper sec. 3.2, eq. 1, 2, 5).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "core/examples.h"
#include "core/hand.h"
#include "core/motion.h"
#include "posing/register_points.h"

namespace glovebake {

/// Segment n in posture k, relative to its parent:  p'_k,j = R_kn (p_0,j − O_n) + t_kn + O_n
/// (eq. 5 with T̃_n the shift of the origin to O_n), where p'_k,j are posture k's markers of n
/// after registering posture k's parent markers onto the parent's reference markers.
struct ExampleTransform {
  std::string name;                                       // posture name
  double phi = std::numeric_limits<double>::quiet_NaN();  // Φ_k[sensor]; NaN for the root
  // (R_kn, t_kn) about O_n (a LocalMotion): R_kn unit, t_kn in mm in the parent's reference frame
  RigidMotion motion;
  double residual_mm = 0.0;         // rms of the rigid fit of n's markers (0 for the root)
  double weight = 1.0;              // completion weight: 1 used, 0 rejected (calibrate --reject)
  std::vector<double> coupled_phi;  // Φ_k at SegmentExamples::coupled_sensors, same order
};

/// The table of one segment over the examples.
struct SegmentExamples {
  Eigen::Vector3d origin_mm = Eigen::Vector3d::Zero();  // O_n: centroid of the parent's present
                                                        // reference markers (eq. 2); the root's
                                                        // own centroid (unused)
  int sensor = -1;                                      // HandRig::segments[n].sensor
  std::vector<ExampleTransform> examples;               // input order
  // Beyond the paper: the sensors the coupled models may add to `sensor` (coupled_sensors()
  // of the rig; empty for the root and in model files written before them).
  std::vector<int> coupled_sensors;
};

/// The candidate coupled sensors of a rig (docs/method.md, "Coupled sensors"): the sensors that
/// drive no segment (on a CyberGlove-style glove the abductions and the wrist abduction, the
/// DOFs the single-sensor model cannot see), in rig order. The same for every driven segment;
/// which of them a segment uses is chosen per segment by leave-one-out error.
std::vector<int> coupled_sensors(const HandRig& rig);

/// Those of them segment `segment` may use: with the standard glove (every candidate named as
/// in template_sensors()) the sensors naming the segment's digit (its first name word;
/// "wrist" for the palms): index_prox takes thumb_index_abd and index_middle_abd, the palms
/// wrist_abd. With other sensor names all of coupled_sensors(rig).
std::vector<int> coupled_sensors(const HandRig& rig, int segment);

/// One posture, one segment. The root is the identity (the glove does not see the arm): its
/// examples carry q = 1, t = 0, residual 0, phi NaN. q is returned with w ≥ 0 (the sign the
/// table's hemisphere rule then revises, see align_hemisphere).
/// Throws InputError (source = posture name, or the rig name for reference markers; place
/// "segment <name>") for missing/coincident/collinear markers, a glove vector or marker list of
/// the wrong size, or a non-finite driving sensor value.
ExampleTransform example_transform(const HandRig& rig, int segment, const PostureExample& example,
                                   const RegisterOptions& options = {});

/// Tables for every segment (index = HandRig::segments index) over `examples`; the quaternions
/// of each table are put in one hemisphere with align_hemisphere. Driven segments get the
/// rig's coupled_sensors() that are finite in every example, and each example their values.
std::vector<SegmentExamples> example_transforms(const HandRig& rig,
                                                std::span<const PostureExample> examples,
                                                const RegisterOptions& options = {});

/// Hemisphere rule: q and −q are the same rotation but interpolate differently, so the
/// quaternions of one segment must share a hemisphere before averaging or regression (eq. 8,
/// 10). We flip each q to the side of the segment's mean rotation q̄ (the principal
/// eigenvector of Σ q qᵀ, Markley et al. 2007; itself signed to w ≥ 0). Unlike a plain w ≥ 0
/// rule this stays consistent when a segment's examples sit near 180° from the identity, and
/// since Σ q qᵀ is sign-blind the result does not depend on the signs given: q and −q inputs
/// give the same output. For a usual finger joint (< 180° from its reference) q̄ has w > 0 and
/// the result coincides with w ≥ 0. Quaternions at exactly 90° from q̄ fall back to w ≥ 0.
/// Lengths are kept (the tables are unit; completion tests may pass non-unit ones).
void align_hemisphere(std::span<Eigen::Quaterniond> q);

}  // namespace glovebake
