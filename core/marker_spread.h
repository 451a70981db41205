#pragma once
// Whether a segment's markers define its rotation: how far they are from collinear.

#include <Eigen/Core>
#include <span>

namespace glovebake {

/// The second singular value of the centred points over sqrt(count), mm: ~0 for coincident or
/// collinear markers.
double marker_spread_mm(std::span<const Eigen::Vector3d> points);

/// Below this spread a segment's rotation is ill-defined: read_hand refuses the rig, and
/// `glovebake rig` names the segment.
inline constexpr double kMinMarkerSpreadMm = 0.5;

}  // namespace glovebake
