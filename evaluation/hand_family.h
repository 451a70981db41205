#pragma once
// Completion fidelity across families of simulated hands the methods were not tuned on
// (docs/fidelity.md, "Hand families"): per family a joint design and a sensor design (or both
// drawn per hand), every other design variable and sample option drawn per hand. Per hand the
// paper's `linear`, `auto` and the default `auto --reject auto`, dense error on free postures
// (many outside the examples' range, as in real takes), where the largest errors come from.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "evaluation/error_summary.h"
#include "samples/sample_hand.h"

namespace glovebake {

struct HandFamily {
  std::string name;                     // "hinge joints, linear sensors", ...
  std::optional<JointDesign> joints;    // empty: drawn per hand
  std::optional<SensorDesign> sensors;  // empty: drawn per hand
};

/// The families of the report: each joint design with a sensor design, and one with both drawn.
std::vector<HandFamily> hand_families();

/// Hand `hand` of family number `family`: the family's designs and, drawn from a stream of
/// (family, hand), size 0.85-1.15, digit lengths ±10 %, left or right, DIP-PIP coupling 0-12°,
/// cross-coupling 0-2x, hysteresis 0-4 counts, 35-95 % of the 8-bit range, performer's grasp
/// variation 0-6°, re-grasp error 1-5°, glove noise 0.2-2 counts, marker noise 0-1 mm, tremor
/// 0.1-0.5°, 0-4 negative examples on any digit (thumb included). Deterministic.
SampleOptions draw_family_hand(const HandFamily& family, std::size_t family_index, int hand);

/// The methods compared per hand, in order: the paper's method 2 (the ratios' baseline),
/// `auto` without rejection and calibrate's default, all on the hand's 16 examples; then two
/// references that say what limits the default: the default on the same 16 grasps recorded
/// without re-grasp error, negatives or marker noise, and on many exact examples (free
/// postures, their true markers and the glove's own noisy reading): the glove's floor.
inline constexpr std::array<std::string_view, 5> kFamilyMethods = {
    "linear", "auto", "auto --reject auto", "default, 16 clean examples",
    "default, exact examples (the floor)"};

/// One method's dense error on one hand: over all marker samples, and split by whether a
/// sensor driving the marker's segment or one of its ancestors read outside the examples'
/// range (min..max over the 16 examples' glove values) in that posture.
struct FamilyMethodError {
  ErrorSummary all, in_range, out_of_range;
  std::string max_segment;        // the segment of the largest error
  bool max_out_of_range = false;  // that sample's chain read outside the examples' range
  bool max_on_negative = false;   // on a digit with a negative example this method used
};

struct FamilyHand {
  SampleOptions sample;
  std::array<FamilyMethodError, kFamilyMethods.size()> methods;
  double postures_out_of_range = 0.0;  // fraction of postures with any sensor outside
  std::size_t negatives = 0;           // negative examples of the hand
  std::size_t true_pairs = 0, flagged = 0, hits = 0;  // detection, as FidelitySetting's
  // The default's completion spread (posing/coverage.h) against its true error, per segment
  // over the postures (each segment's marker mean): the mean over segments of the rank
  // correlation, and the mean true error of the quarter of (posture, segment) samples with the
  // most spread over that of the quarter with the least.
  double spread_rank_correlation = 0.0;
  double spread_quartile_ratio = 0.0;
  // What the recording's errors (re-grasp, negatives, marker noise) move the pose by: the mean
  // over marker samples of the distance between the method fitted to the 16 grasps as recorded
  // and fitted to them recorded perfectly; the paper's line and the default.
  double linear_noise_mm = 0.0;
  double default_noise_mm = 0.0;
};

struct FamilyResult {
  HandFamily family;
  std::vector<FamilyHand> hands;
};

struct FamilyOptions {
  int hands = 30;            // per family, ≥ 1
  int dense_postures = 300;  // free postures per hand, ≥ 1
  int floor_examples = 60;   // exact examples of the floor reference, ≥ 2 (its leave-one-out
                             // selection costs their square: 16 clean ones come within 5 %)
  unsigned threads = 1;      // ≥ 1
};

/// options.hands hands of every family of hand_families(). Deterministic: the same for any
/// thread count.
std::vector<FamilyResult> compute_families(const FamilyOptions& options);

/// The "Hand families" sections of docs/fidelity.md. `sample_row` = the worst mean and max
/// ratio of the default over the sample settings (kept as one row of the family table).
/// Precondition: at least one family with at least one hand.
std::string format_families_markdown(const std::vector<FamilyResult>& families,
                                     const FamilyOptions& options, double sample_worst_mean_ratio,
                                     double sample_worst_max_ratio);

}  // namespace glovebake
