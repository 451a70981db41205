#pragma once
// Negative-example detection (beyond the paper): per segment, the examples whose motion the
// other examples do not explain. The paper removed such "negative" examples by hand (sec. 5.2).

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "core/hand.h"
#include "posing/example_transforms.h"

namespace glovebake {

struct DetectOptions {
  // An example is flagged on a segment when its leave-one-out error exceeds both
  // factor × (the segment's median leave-one-out error) and floor_mm.
  double factor = 4.0;
  double floor_mm = 4.0;
  int irls_iterations = 6;  // Huber reweighting rounds of the robust fit
};

/// One flagged (example, segment) pair and why.
struct NegativeFinding {
  std::size_t example = 0;  // index into the tables' examples (input order)
  std::string example_name;
  int segment = 0;            // HandRig::segments index
  double loo_error_mm = 0.0;  // motion distance on the segment's markers, predicted from the
                              // robust fit of the other examples
  double rotation_deg = 0.0;  // rotation between that prediction and the example
  double threshold_mm = 0.0;  // what it exceeded
};

/// Robust fit per segment: a kinematic model (one axis, quadratic angle, linear slide) fitted
/// by iteratively reweighted least squares with Huber weights on the motion residuals (mm, on
/// the segment's reference markers), then every example predicted from the others with those
/// weights. Examples already of weight 0 are skipped. Findings ordered by segment, then example.
/// Precondition: tables from example_transforms(rig, ...).
std::vector<NegativeFinding> detect_negatives(const HandRig& rig,
                                              std::span<const SegmentExamples> tables,
                                              const DetectOptions& options = {});

}  // namespace glovebake
