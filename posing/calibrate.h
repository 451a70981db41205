#pragma once
// Calibration: from the rig and its posture examples to a ready-to-pose hand model.

#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "core/examples.h"
#include "core/hand.h"
#include "posing/complete.h"
#include "posing/detect_negatives.h"
#include "posing/example_transforms.h"
#include "posing/register_points.h"

namespace glovebake {

/// What calibrate does about negative examples (docs/method.md, "Beyond the paper").
enum class RejectMode {
  none,       // use every selected example (the paper's procedure)
  automatic,  // detect_negatives, and give the flagged (example, segment) pairs weight 0
};

struct CalibrateOptions {
  CompletionMethod method = CompletionMethod::automatic;  // the paper's were linear etc.
  Extrapolation extrapolation = Extrapolation::extend;
  RejectMode reject = RejectMode::none;
  DetectOptions detect;              // for RejectMode::automatic
  std::vector<std::string> use;      // example names to use; empty: all
  std::vector<std::string> exclude;  // example names to leave out (wins over `use`)
  RegisterOptions registration;
};

/// Glove values seen in the used examples, raw glove units; NaN when no finite value.
struct SensorRange {
  double min = std::numeric_limits<double>::quiet_NaN();
  double max = std::numeric_limits<double>::quiet_NaN();
};

/// Rigid-fit residual of one used example over the non-root segments (0 with only a root).
struct ExampleResidual {
  std::string name;
  double mean_mm = 0.0;  // mean over segments of the per-segment rms
  double max_mm = 0.0;   // worst segment
};

struct HandModel {
  HandRig rig;
  CompletionMethod method = CompletionMethod::linear;
  Extrapolation extrapolation = Extrapolation::extend;
  std::vector<SegmentExamples> tables;     // per rig segment, over the used examples; rejected
                                           // (example, segment) pairs have weight 0
  CompletionModel completion;              // precomputed from `tables` for `method`
  std::vector<SensorRange> sensor_ranges;  // per rig sensor
  std::vector<ExampleResidual> residuals;  // per used example, in input order
  std::vector<NegativeFinding> rejected;   // calibrate's findings (RejectMode::automatic);
                                           // not stored in the model file (the weights are)
};

/// Indices (input order) of the examples to use: all, or those named in `use`, minus those in
/// `exclude`. Throws SettingsError (a usage error: the names come from the command
/// line) for a name matching no example, or when no example is left.
std::vector<std::size_t> select_examples(std::span<const PostureExample> examples,
                                         std::span<const std::string> use,
                                         std::span<const std::string> exclude);

/// Example transforms of the selected examples, rejection (options.reject) and the completion
/// model for options.method and options.extrapolation.
/// Throws SettingsError as select_examples, InputError as example_transforms.
HandModel calibrate(const HandRig& rig, std::span<const PostureExample> examples,
                    const CalibrateOptions& options = {});

}  // namespace glovebake
