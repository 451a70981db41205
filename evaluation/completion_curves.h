#pragma once
// The completion curves of the paper's Fig. 12 as data: per driven segment, each model's
// completed rotation q0..q3 sampled across the driving sensor's range, and the examples it was
// fitted on (what `glovebake evaluate --plots` draws).

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "core/hand.h"
#include "posing/complete.h"
#include "posing/example_transforms.h"

namespace glovebake {

struct CurveOptions {
  int samples = 481;     // points per curve, ≥ 2, evenly spaced over [phi_min, phi_max]
  double margin = 0.08;  // the range shown extends the examples' φ range by this × its span
};

/// One model's curve on one segment. Quaternions (w, x, y, z) are put in the examples'
/// hemisphere (the side of the sum of the used examples' q): q and −q are one rotation.
struct CompletionCurve {
  CompletionMethod method = CompletionMethod::linear;  // the model's (CompletionModel::method)
  CompletionMethod segment_method = CompletionMethod::linear;  // what this segment uses (auto:
                                                               // the candidate it chose)
  std::vector<double> phi;                    // glove values, ascending, CurveOptions::samples
  std::vector<std::array<double, 4>> q_wxyz;  // complete_segment(model, phi).q, one per phi
};

/// An example of the segment's table as a point of the curves' plane.
struct CurveExample {
  std::string name;
  double phi = 0.0;
  std::array<double, 4> q_wxyz{};  // in the curves' hemisphere
  bool rejected = false;           // weight 0 (calibrate --reject)
};

/// One driven segment.
struct SegmentCurves {
  int segment = 0;  // HandRig::segments index
  int sensor = 0;   // its driving sensor (HandRig::sensors index)
  /// The φ range shown: all examples' φ range (the rejected included) widened by margin × its
  /// span each side (span 1 when the examples share one φ).
  double phi_min = 0.0, phi_max = 0.0;
  /// The used examples' φ range: outside it the curves extrapolate (±∞ reversed when every
  /// example is rejected).
  double used_min = 0.0, used_max = 0.0;
  std::size_t rejected = 0;             // examples of weight 0
  std::vector<CompletionCurve> curves;  // one per model, in the given order
  std::vector<CurveExample> examples;   // the table's order
};

/// Curves of every driven segment (sensor ≥ 0), in rig order, for `models` (each built for
/// `rig`, e.g. build_completion_model on `tables`). `tables`: the examples to show, with their
/// weights (calibrate's HandModel::tables). Preconditions: tables.size() == rig.segments.size(),
/// every driven segment has an example; options.samples ≥ 2.
std::vector<SegmentCurves> completion_curves(const HandRig& rig,
                                             std::span<const SegmentExamples> tables,
                                             std::span<const CompletionModel> models,
                                             const CurveOptions& options = {});

}  // namespace glovebake
