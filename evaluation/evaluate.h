#pragma once
// Accuracy of completion against measured postures (paper sec. 5.2, Table 1): the method
// fitted on some examples and compared with captures it was not fitted on.

#include <cstddef>
#include <span>
#include <vector>

#include "core/examples.h"
#include "core/hand.h"
#include "evaluation/error_summary.h"
#include "posing/complete.h"
#include "posing/register_points.h"

namespace glovebake {

struct EvaluateOptions {
  std::vector<CompletionMethod> methods = {CompletionMethod::idw1, CompletionMethod::idw2,
                                           CompletionMethod::linear};
  RegisterOptions registration;
};

/// Marker errors |predicted − measured| (mm) of one method over all held-out postures.
/// A held-out posture is predicted from its glove vector alone, except for the root: the
/// glove does not see the arm, so the root is placed by registering the root segment's
/// reference markers onto the held-out markers (its residual is part of the error).
struct MethodEvaluation {
  CompletionMethod method = CompletionMethod::linear;
  /// Over all compared markers (present in pose 0 and in the posture) of all held-out
  /// postures; error.count is how many were compared.
  ErrorSummary error;
  std::vector<double> segment_mean_mm;  // per rig segment; NaN where no marker was compared
  std::vector<double> posture_mean_mm;  // per held-out posture, in order; NaN if none compared
};

/// Fits on `examples` (all of them; select first with select_examples), predicts every
/// posture of `held_out`. One result per options.methods entry, in that order.
/// Throws InputError as example_transforms, and for a held-out posture of the wrong size, a
/// non-finite driving sensor value ("sensor <name>") or unusable root markers.
std::vector<MethodEvaluation> evaluate(const HandRig& rig, std::span<const PostureExample> examples,
                                       std::span<const PostureExample> held_out,
                                       const EvaluateOptions& options = {});

/// A calibrated model as it is (its per-segment methods and rejected examples: what `predict`
/// and `bake` use) on `postures`, all of them held out. The result's method is model.method.
/// Throws InputError as evaluate for a posture.
MethodEvaluation evaluate_model(const HandRig& rig, const CompletionModel& model,
                                std::span<const PostureExample> postures,
                                const RegisterOptions& registration = {});

/// Leave-one-out: each example in turn is held out and predicted from all the others;
/// posture_mean_mm is per example. Throws SettingsError with fewer than 2 examples.
std::vector<MethodEvaluation> evaluate_leave_one_out(const HandRig& rig,
                                                     std::span<const PostureExample> examples,
                                                     const EvaluateOptions& options = {});

}  // namespace glovebake
