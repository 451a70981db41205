#pragma once
// Least-squares rigid registration of corresponding point sets (Kabsch / Umeyama without scale).

#include <Eigen/Core>
#include <span>
#include <string_view>

#include "core/motion.h"

namespace glovebake {

/// The rigid motion mapping `from` onto `to` in the least-squares sense, and how well it does.
struct RigidFit {
  RigidMotion motion;   // a proper rotation (never a reflection), unit
  double rms_mm = 0.0;  // sqrt(mean |motion(from) − to|²) over the used pairs
  int point_count = 0;  // pairs used (both points present)
};

/// Degeneracy limits. A set is rejected when
///  - coincident: its spread (RMS distance of the points from their centroid) is below
///    min_spread_mm. 1 µm is far below marker size and capture noise, so only points that are
///    the same point (or copies) trip it;
///  - collinear: σ₂/σ₁ < min_planarity, σ₁ ≥ σ₂ the two largest singular values of the centred
///    points (σ₁ is the spread along the main axis). The rotation about the line is then fixed
///    only by the σ₂ off-line extent: 1 % means a marker 0.1 mm off a 10 mm line, where 0.1 mm of
///    noise would already swing that rotation by tens of degrees.
struct RegisterOptions {
  double min_spread_mm = 1e-3;
  double min_planarity = 1e-2;
};

/// Names for errors: InputError(source, place, ...) names the set that is at fault.
struct RegisterLabels {
  std::string_view from_source;  // e.g. the posture name
  std::string_view to_source;    // e.g. the rig name when `to` holds reference markers
  std::string_view place;        // e.g. "segment index2"
};

/// Rigid motion with to ≈ motion(from), pairs i where both from[i] and to[i] are finite (a
/// missing marker has NaN coordinates and is skipped). SVD of the 3×3 cross-covariance; the
/// sign of det(V·Uᵀ) guards against returning a reflection (the best proper rotation is
/// returned, with its larger residual, when `to` is a mirror image).
/// Throws InputError when fewer than 3 pairs are present or either used set is coincident or
/// collinear (see RegisterOptions). Precondition: from.size() == to.size().
RigidFit register_points(std::span<const Eigen::Vector3d> from_mm,
                         std::span<const Eigen::Vector3d> to_mm, const RegisterLabels& labels,
                         const RegisterOptions& options = {});

}  // namespace glovebake
