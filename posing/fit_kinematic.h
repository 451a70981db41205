#pragma once
// The kinematic completion model (beyond the paper): a joint fitted to one segment's examples.
// See KinematicModel in posing/complete.h for the model and docs/method.md ("Beyond the paper").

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

/// The fitted motion at glove value phi (see Extrapolation for φ outside the examples' range).
LocalMotion complete_kinematic(const KinematicModel& model, double phi,
                               Extrapolation extrapolation);

}  // namespace glovebake
