#pragma once
// The point-joint baseline of the accuracy reports (docs/fidelity.md, README): every segment
// turns about a fixed joint centre on a fixed axis by an angle linear in its sensor, the
// skeleton model of data-glove animation after Kirk et al. 2005 ("Skeletal parameter
// estimation from optical motion capture data"). Not a completion method of glovebake: the
// yardstick that the completion methods are compared with.

#include <span>

#include "core/hand.h"
#include "posing/complete.h"
#include "posing/example_transforms.h"

namespace glovebake {

/// Per driven segment n, from its examples (q_k, t_k, φ_k), all of them (weights ignored):
///   axis a: the principal direction of the examples' rotation vectors r_k (angle in (−π, π]);
///   angle θ(φ) = α0 + α1 u, u = (φ − phi_centre) / phi_scale, least squares of a·r_k on u_k
///     (phi_centre, phi_scale: the examples' φ range's centre and half-width);
///   centre C − O_n: least squares of (I − R_k)(C − O_n) = t_k, with a 1e-6 ridge, so the
///     point of the joint axis nearest O_n when the examples all turn about one axis;
///   no slide, no mean offset.
/// As a KinematicModel (q_mean = identity, rot[0] = α0 a, rot[1] = α1 a, centre_mm = C − O_n)
/// in a CompletionModel whose method is kinematic; the root and segments without a sensor are
/// as build_completion_model(..., linear) makes them. Exact for a hinge: examples of a segment
/// rotated about a fixed point and axis by an angle linear in φ give back that motion at every
/// φ of their range (up to the ridge and rounding).
/// Preconditions: tables.size() == rig.segments.size(); a driven segment has ≥ 1 example.
CompletionModel point_joint_model(const HandRig& rig, std::span<const SegmentExamples> tables);

}  // namespace glovebake
