#pragma once
// How much a frame's pose depends on which posture examples were recorded (beyond the paper;
// docs/method.md, "Completion spread"): per segment, the jackknife spread of its completion at
// the frame's glove values, the models refitted without each used example in turn. Small where
// the examples agree, large where a take leaves the range they cover. A guide to where the
// pose is uncertain, not a bound on its error.

#include <span>
#include <vector>

#include "posing/calibrate.h"

namespace glovebake {

/// The refitted models of one segment and what evaluating them needs.
struct SegmentSpread {
  std::vector<SegmentModel> without;    // the segment's model refitted without used example k
  std::vector<Eigen::Vector3d> probes;  // its reference markers (mm)
  Eigen::Vector3d origin_mm = Eigen::Vector3d::Zero();
  int sensor = -1;                   // driving sensor (rig index); -1 for the root
  std::vector<int> coupled_sensors;  // the table's (rig indices), for a coupled model
};

struct SpreadModel {
  std::vector<SegmentSpread> segments;  // per rig segment
};

/// The jackknife models of every segment: its chosen candidate (model.completion) refitted
/// without each example of weight > 0 in turn. Cost: one fit per used example and segment.
SpreadModel spread_model(const HandModel& model);

/// Per segment, the spread of its markers' world positions at one glove frame `phi` (one value
/// per rig sensor), mm: locally s_n = sqrt((K − 1) / K · Σ_k d_k²), d_k the motion distance
/// (rms on the segment's markers) between the model without example k and the full model;
/// along the chain the root-sum-square of s over the segment and its ancestors. 0 for the root and
/// for a segment with fewer than 2 used examples. `out` has one entry per rig segment.
void completion_spread_mm(const SpreadModel& spread, const HandModel& model,
                          std::span<const double> phi, std::span<double> out);

}  // namespace glovebake
