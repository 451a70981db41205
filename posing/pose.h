#pragma once
// Posing: compose the completed relative motions root to leaf into world motions from pose 0.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "core/glove_take.h"
#include "core/hand.h"
#include "core/motion.h"
#include "posing/complete.h"

namespace glovebake {

/// world_n = world_parent ∘ (x ↦ q_n (x − O_n) + t_n + O_n), root: world_0 = root ∘ local_0 (the
/// root's local motion is the identity). `root` places the hand (e.g. a wrist tracker, or the
/// registration of the root markers); the glove itself does not see it. world[n] maps segment
/// n's reference-pose points (mm, rig frame) to posed points. Sizes: local and world =
/// model.segments. No allocation.
void pose(const CompletionModel& model, std::span<const LocalMotion> local,
          std::span<RigidMotion> world, const RigidMotion& root = {});

/// complete() and pose() in one pass, without temporaries: the per-frame hot path.
/// phi: glove vector, size model.sensor_count, finite. No allocation.
void pose_frame(const CompletionModel& model, std::span<const double> phi,
                std::span<RigidMotion> world, const RigidMotion& root = {});

/// Posed markers: world[n](p_0,j) for every marker j of segment n, one per
/// HandRig::marker_names entry; NaN for a marker in no segment or missing in pose 0.
std::vector<Eigen::Vector3d> posed_markers(const HandRig& rig, std::span<const RigidMotion> world);

/// A PoseTrack for a whole take: frame f of the track is frame f of the take (the animation
/// stage resamples to a uniform rate first; `fps` is that rate, > 0). Precondition: the take's
/// columns are in rig sensor order (take.sensors == rig.sensors). root_motions: empty for the
/// identity, else one per frame. Throws InputError(take.name, "frame <f>") when a sensor that
/// drives a segment is not finite (a dropout the caller has to fill first).
/// Works on blocks of 16 frames in structure-of-arrays form (vectorised across frames), with
/// model.method; equal to pose_frame frame by frame up to rounding. The frame loop does no
/// allocation (the workspace is made once per call).
PoseTrack pose_take(const HandRig& rig, const CompletionModel& model, const GloveTake& take,
                    double fps, std::span<const RigidMotion> root_motions = {});

}  // namespace glovebake
