#pragma once
// The kinematic completion model (beyond the paper): a joint fitted to one segment's examples.
// See KinematicModel in posing/complete.h for the model and docs/method.md ("Beyond the paper").

#include <Eigen/Core>
#include <array>
#include <span>

#include "posing/complete.h"
#include "posing/example_transforms.h"

namespace glovebake {

/// One member of the family the kinematic method chooses from by leave-one-out error.
struct KinematicVariant {
  int rot_degree = 2;    // degree of the rotation-vector polynomial in u, 1..3
  int slide_degree = 2;  // degree of the slide polynomial, 0..2
  bool one_axis = true;  // rot[i] all along one fitted axis (a hinge) or free 3-vectors
};

/// The variants, simplest first (ties in leave-one-out error go to the earlier one).
std::span<const KinematicVariant> kinematic_variants();

/// Weighted least-squares fit (ridge-regularised; weights ≥ 0, one per example, 0 = left
/// out) of `variant` to the examples. Their quaternions must share a hemisphere
/// (align_hemisphere). Degrees are capped at (distinct φ of weight > 0) − 1, so one example
/// gives the constant motion. Precondition: some weight > 0, finite φ.
KinematicModel fit_kinematic(std::span<const ExampleTransform> examples,
                             std::span<const double> weights, int variant);

/// The mean rate of the rotation-vector polynomial Σ rot[i] uⁱ over [u_min, u_max], its chord
/// (radians per unit u; zero for an empty range): the rate Extrapolation::extend keeps turning
/// at beyond the range, for the kinematic and coupled models and in the pose kernels alike.
Eigen::Vector3d mean_turn_rate(const std::array<Eigen::Vector3d, 4>& rot, double u_min,
                               double u_max);

/// The fitted motion at glove value phi (see Extrapolation for φ outside the examples' range).
LocalMotion complete_kinematic(const KinematicModel& model, double phi,
                               Extrapolation extrapolation);

/// As complete_kinematic, but beyond the range along the fitted curves' end tangents (the
/// slide's too): how negative-example detection continues its robust fit, since it asks
/// whether an end example continues the curve the others trace there, and a strongly curved
/// joint's mean rate would flag a good one (posing/detect_negatives.cpp).
LocalMotion complete_kinematic_tangent(const KinematicModel& model, double phi);

}  // namespace glovebake
