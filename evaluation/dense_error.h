#pragma once
// Dense ground-truth error: what a synthetic hand gives and a real one cannot. Many random
// postures, each read once by the simulated glove, posed by a completion model and compared
// with the noise-free markers of the posture behind the reading.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "core/hand.h"
#include "evaluation/error_summary.h"
#include "posing/complete.h"
#include "samples/sample_hand.h"

namespace glovebake {

/// One posture of the dense set.
struct DensePosture {
  std::vector<double> phi;                // raw glove counts, one per rig sensor
  std::vector<Eigen::Vector3d> truth_mm;  // noise-free markers, one per rig marker, rig frame
};

/// Which postures a dense set holds: inside the examples' range (SampleHand::random_posture)
/// or as free takes reach them (SampleHand::free_posture, many beyond it).
enum class PostureDraw { within_examples, free };

/// `count` postures drawn from one random stream (sample_random::stream(seed, stream), apart
/// from the generator's streams): per posture one of `draw`, then SampleHand::glove_counts of
/// it (noise, hysteresis from a random side, 8-bit quantisation), then true_markers_mm.
/// Deterministic: a function of the hand, count, seed, stream and draw. Precondition: count ≥ 0.
std::vector<DensePosture> dense_postures(const SampleHand& hand, int count, std::uint64_t seed,
                                         std::uint64_t stream,
                                         PostureDraw draw = PostureDraw::within_examples);

/// The errors of every posed rig marker over a dense set.
struct DenseError {
  ErrorSummary all;                     // every marker of every posture
  std::vector<double> segment_mean_mm;  // per rig segment over its markers and the postures;
  std::vector<double> segment_max_mm;   // NaN for a segment without markers
};

/// Poses every posture with pose_frame, the root at the identity (the sample's forearm stays
/// in the rig frame), and compares each segment's posed reference markers with truth_mm.
/// Precondition: the model is built for `rig` and the postures are the rig's.
DenseError dense_error(const HandRig& rig, const CompletionModel& model,
                       std::span<const DensePosture> postures);

}  // namespace glovebake
