#pragma once
// The coupled completion model (beyond the paper; the paper's future work, sec. 6): a segment
// driven by its own sensor plus one or two coupled sensors, each turning the segment about a
// second fitted axis. See CoupledModel in posing/complete.h and docs/method.md ("Coupled
// sensors").

#include <span>

#include "posing/complete.h"
#include "posing/example_transforms.h"

namespace glovebake {

/// One member of the family the coupled method chooses from by leave-one-out error.
struct CoupledVariant {
  int rot_degree = 2;    // degree of the primary rotation-vector polynomial in u, 1..3
  int slide_degree = 2;  // degree of the slide polynomial in u, 0..2
  bool outer = true;     // q = exp(b) ⊗ exp(a) (true) or exp(a) ⊗ exp(b)
};

/// The variants, simplest first (ties in leave-one-out error go to the earlier one). Variant 0
/// is the one the sensor choice is made with.
std::span<const CoupledVariant> coupled_variants();

/// Weighted fit (weights ≥ 0, one per table example, 0 = left out) of `variant` with the
/// coupled sensors at `slots` (1..CoupledModel::kMaxInputs distinct indices into
/// table.coupled_sensors / ExampleTransform::coupled_phi). The rotation is fitted by damped
/// Gauss-Newton on the rotation residuals log(q_model⁻¹ q_k) (radians), started from the
/// linear least-squares fit of the examples' rotation vectors, with a small ridge; the
/// translation by linear least squares given the measured rotations. Exact (up to the ridge)
/// for two hinges through one centre at angles polynomial in u and linear in v. Degrees are capped
/// at (distinct φ of weight > 0) − 1; a coupled sensor that does not vary over the used examples
/// gets no axis (its terms stay 0). Preconditions: some weight > 0, finite φ, the table's
/// quaternions in one hemisphere (align_hemisphere).
CoupledModel fit_coupled(const SegmentExamples& table, std::span<const double> weights,
                         std::span<const int> slots, int variant);

/// The fitted motion at driving value phi and coupled values psi[j] (raw glove units, j <
/// model.inputs; a non-finite value is taken at its examples' centre). Outside the examples'
/// range see CoupledModel.
LocalMotion complete_coupled(const CoupledModel& model, double phi, std::span<const double> psi,
                             Extrapolation extrapolation);

}  // namespace glovebake
