#pragma once
// Per-segment choice of a completion model by leave-one-out error (the kinematic and automatic
// methods, beyond the paper), and the leave-one-out residuals that negative-example detection
// builds on.

#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

#include "posing/complete.h"
#include "posing/example_transforms.h"

namespace glovebake {

/// A concrete model: one of the paper's methods (variant −1), a kinematic variant (index into
/// kinematic_variants()) or a coupled variant (index into coupled_variants()) with its coupled
/// sensors (indices into the table's coupled_sensors; −1 = unused).
struct CompletionCandidate {
  CompletionMethod method = CompletionMethod::linear;
  int variant = -1;
  std::array<int, CoupledModel::kMaxInputs> coupled_slots{-1, -1};
};

/// The candidate a built segment model is: its method, variant and coupled sensors.
CompletionCandidate candidate_of(const SegmentModel& model);

/// What `method` chooses from: kinematic its variants; automatic linear and the kinematic
/// variants (in that order: ties go to the earlier); coupled the kinematic variants (its
/// fallback); any other method itself. The coupled candidates depend on the table: see
/// select_coupled.
std::vector<CompletionCandidate> completion_candidates(CompletionMethod method);

/// The segment model of one candidate over the table's examples of weight ≠ 0 (the paper's
/// methods ignore other weights; the kinematic fit uses them). As build_segment_model.
SegmentModel build_candidate_model(const SegmentExamples& table, int parent,
                                   const CompletionCandidate& candidate,
                                   Extrapolation extrapolation = Extrapolation::extend);

/// RMS over the probe points p of |a(p) − b(p)|, a(p) = q_a (p − O) + t_a + O (mm).
double motion_distance_mm(const LocalMotion& a, const LocalMotion& b,
                          const Eigen::Vector3d& origin_mm,
                          std::span<const Eigen::Vector3d> probe_mm);

/// The completed motion of a segment model at example e's glove values (φ and, for a coupled
/// model, e.coupled_phi).
LocalMotion complete_at_example(const SegmentModel& model, const ExampleTransform& e);

/// Per example k: the motion distance between example k and the candidate fitted to the other
/// examples (their weights as given), at φ_k (and its coupled values). NaN for examples of weight 0
/// and when no other example has weight > 0.
std::vector<double> leave_one_out_errors(const SegmentExamples& table,
                                         const CompletionCandidate& candidate,
                                         std::span<const Eigen::Vector3d> probe_mm);

struct SelectedCandidate {
  CompletionCandidate candidate;
  double loo_error_mm = 0.0;  // mean of its finite leave-one-out errors (NaN: none)
};

/// The candidate with the least mean leave-one-out error; with fewer than 3 used examples the
/// first candidate (no fair comparison is possible). Precondition: candidates not empty.
SelectedCandidate select_candidate(const SegmentExamples& table,
                                   std::span<const CompletionCandidate> candidates,
                                   std::span<const Eigen::Vector3d> probe_mm);

/// Coupled sensors of one segment, chosen greedily by mean leave-one-out error: the best single
/// coupled sensor (with coupled_variants()[0]), then the best second one if it lowers the error
/// by the margin kCoupledMargin, then the best variant for that set. loo_error_mm = +∞ (and the
/// candidate meaningless) when the table has no coupled sensor that varies, or fewer than
/// kMinCoupledExamples used examples.
inline constexpr int kMinCoupledExamples = 6;
SelectedCandidate select_coupled(const SegmentExamples& table,
                                 std::span<const Eigen::Vector3d> probe_mm);

/// select_coupled adds a second coupled sensor only if it lowers the leave-one-out error below
/// (1 − kCoupledMargin) × the first's: that choice is made over more candidates, so its error is
/// the more optimistic one. automatic takes the coupled candidate whenever its error is below
/// the best single-sensor candidate's, with no margin, and always on a segment whose parent is
/// the root (the wrist) when it has one coupled sensor (wrist_abd on the standard glove): in the
/// grasps a joint's abduction co-varies with its flexion, so
/// leave-one-out undervalues the abduction sensor that a take, where the two move apart, needs
/// (docs/method.md, "Hands we did not design").
inline constexpr double kCoupledMargin = 0.1;

}  // namespace glovebake
