#pragma once
// Completion fidelity on the sample hand (docs/fidelity.md): the dense ground-truth error of
// every completion method over several sample settings (seeds, reproduction error, glove
// noise, negatives), negative-example detection against the sample's truth, and the
// point-joint baseline. Feeds tools/fidelity_report.cpp.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "evaluation/dense_error.h"
#include "evaluation/error_summary.h"
#include "evaluation/hand_family.h"
#include "samples/sample_hand.h"

namespace glovebake {

/// One model of a setting and its dense error (all markers of all dense postures).
struct FidelityRow {
  std::string label;  // "linear", ..., "auto --reject auto", "point joint (Kirk et al. 2005)"
  ErrorSummary dense;
};

/// A negative example of the sample (its ground truth).
struct FidelityNegative {
  std::string example_name;
  std::string finger;  // "index" ... "little": the finger grasped differently
};

/// An (example, segment) pair that calibrate --reject auto (method auto) rejected.
struct FidelityFinding {
  std::string example_name;
  std::string segment_name;
  double loo_error_mm = 0.0;  // NegativeFinding's figures
  double rotation_deg = 0.0;
  double threshold_mm = 0.0;
  bool true_negative = false;  // a negative example and a segment of the finger it got wrong
};

/// One sample setting.
struct FidelitySetting {
  SampleOptions sample;
  /// linear, idw1, idw2, markley1, markley2, kinematic, coupled, auto (calibrate on all 16
  /// examples, --reject none); linear and auto with --reject auto; linear on the positives only
  /// ("negatives removed by hand"); the point-joint baseline on all 16. rows[0] (linear) is the
  /// baseline of the report's ratios.
  std::vector<FidelityRow> rows;
  std::vector<FidelityNegative> negatives;  // the sample's, examples.json order
  std::size_t true_pairs = 0;               // (negative example, segment of its finger) pairs
  std::size_t flagged = 0;                  // pairs rejected by auto --reject auto
  std::size_t hits = 0;                     // of those, true pairs
  std::vector<FidelityFinding> findings;    // calibrate's order
  /// Per non-root segment what auto chose: "<segment> <candidate>", candidate e.g. "linear",
  /// "kinematic#2" (kinematic_variants()[2]), "coupled#1(index_abd)".
  std::vector<std::string> auto_choice;
  std::vector<std::string> segment_names;  // rig segments
  DenseError linear, automatic;            // dense error of linear and auto (all 16, --reject none)
};

struct FidelityReport {
  int dense_postures = 300;  // per setting
  std::vector<FidelitySetting> settings;
  FamilyOptions family;                // how `families` was computed
  std::vector<FamilyResult> families;  // empty when not asked for
};

/// The report's six sample settings (seeds 1-6 with varied reproduction error, glove noise and
/// negative count; the other options at their defaults).
std::vector<SampleOptions> fidelity_settings();

/// One setting: the sample hand of `sample`, dense_postures postures of dense_postures(hand,
/// ..., sample.seed, own stream), every row's model calibrated on the sample's examples.
/// Deterministic. Precondition: dense_postures ≥ 1.
FidelitySetting compute_fidelity_setting(const SampleOptions& sample, int dense_postures);

/// Every setting of fidelity_settings(), in order, with dense_postures postures each, and
/// when `family` is given the hand families (compute_families; its own dense_postures).
FidelityReport compute_fidelity(int dense_postures = 300,
                                const std::optional<FamilyOptions>& family = std::nullopt);

/// The report as Markdown; `command` is the regenerate command quoted in it. Deterministic (no
/// dates, no timings). Precondition: at least one setting.
std::string format_fidelity_markdown(const FidelityReport& report, std::string_view command);

}  // namespace glovebake
