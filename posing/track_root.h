#pragma once
// World placement: the root segment's motion from a tracked forearm (markers or a rigid body).

#include <span>
#include <string>

#include "core/hand.h"
#include "core/markers.h"
#include "core/motion.h"
#include "core/root_track.h"
#include "posing/register_points.h"

namespace glovebake {

/// x ↦ a(x) blended towards b(x) by u ∈ [0, 1] about `pivot_mm`: the rotation by slerp (the
/// shorter way), the pivot's path linearly, so a body that turns about its own centre is not
/// swung through space between two poses.
RigidMotion blend_about(const RigidMotion& a, const RigidMotion& b, double u,
                        const Eigen::Vector3d& pivot_mm);

/// The root segment's reference markers (rig segment 0) registered onto `markers` frame by frame,
/// as the examples are (register_points). `labels`: the file's labels of the root's markers, in
/// the order of the root segment's markers; empty = the rig's own marker names. `source` names
/// the file. A frame with fewer than 3 of them present, or a degenerate set, is a gap
/// (tracked = 0). Throws InputError(source, "labels", ...) naming the root markers the file does
/// not have, and (source, "markers", ...) when no frame has 3 of them.
RootTrack track_root_markers(const HandRig& rig, const MarkerData& markers,
                             std::span<const std::string> labels, const std::string& source,
                             const RegisterOptions& options = {});

/// A rigid body's absolute poses (body → world, as `poses.motions`) as root motions: root(t) =
/// B(t) ∘ B(rest)⁻¹, so the root sits at its reference pose at root-file time `rest_s` (when the
/// hand was held as in the reference capture). B(rest) is interpolated between the tracked poses
/// around rest_s. `pivot_mm`: the root's reference marker centroid (RootTrack::pivot_mm).
/// Throws InputError(poses.source, "time", ...) when rest_s is outside the tracked poses or in a
/// gap.
RootTrack relative_to_rest(RootTrack poses, double rest_s, const Eigen::Vector3d& pivot_mm);

/// The root's reference marker centroid: the pivot of its interpolation and of the node.
Eigen::Vector3d root_pivot_mm(const HandRig& rig);

}  // namespace glovebake
