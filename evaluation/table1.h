#pragma once
// The paper's sec. 5.2 experiment (Table 1) on the sample hand, plus the dense ground-truth
// error that a real hand cannot give. Feeds tools/reproduce_table1.cpp (docs/table1.md).

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "evaluation/error_summary.h"
#include "evaluation/evaluate.h"
#include "posing/complete.h"
#include "posing/register_points.h"
#include "samples/sample_hand.h"

namespace glovebake {

struct Table1Options {
  std::uint64_t seed = 1;    // the random choice of configuration (a) and the dense postures
  int dense_postures = 300;  // SampleHand::random_posture draws, > 0
  RegisterOptions registration;
};

/// One example selection, evaluated with every method (idw1, idw2, linear, in that order).
struct Table1Configuration {
  std::string key;                         // "a", "b", "c", "d"
  std::string label;                       // e.g. "8 random examples"
  bool in_paper = true;                    // false for our extra configuration (d)
  std::vector<std::size_t> examples;       // indices into SampleHand::examples(), ascending
  std::vector<MethodEvaluation> held_out;  // evaluate() on SampleHand::evaluation()
  std::vector<ErrorSummary> dense;         // per method: all rig markers of every dense posture
  std::vector<std::vector<double>> dense_segment_mean_mm;  // [method][rig segment], mm
};

struct Table1Report {
  SampleOptions sample;  // SampleHand::options(), seed included
  Table1Options options;
  std::vector<CompletionMethod> methods;     // idw1, idw2, linear
  std::vector<std::string> example_names;    // all 16, examples.json order
  std::vector<bool> negative;                // per example, from the sample's ground truth
  std::vector<std::string> negative_finger;  // per example: "index" ... "little"; empty
  std::vector<std::string>
      negative_note;  // per example: "little finger, MCP -24°, PIP -27°"; empty
  std::string evaluation_name;
  std::vector<std::string> segment_names;  // rig segments
  /// (a) 8 examples drawn at random: the first 8 of a seeded permutation of the 16;
  /// (b) 8 examples without negatives: the first 8 positives of that same permutation, i.e. (a)
  ///     with each negative swapped for the next positive in the draw (so (a) and (b) differ
  ///     only where (a) holds a negative);
  /// (c) all 16;
  /// (d) all 14 (16 − negatives) positives: not in the paper; isolates the negatives' effect
  ///     at (almost) equal example count.
  std::vector<Table1Configuration> configurations;
};

/// Runs every configuration: example transforms and completion as calibrate does, the
/// held-out error as evaluate() (root placed by registering the root markers), and the dense
/// error (dense_error.h): options.dense_postures postures of dense_postures(hand, ...,
/// options.seed, own stream), one glove vector per posture shared by all configurations and
/// methods. Deterministic: a function of the hand's options and `options`.
/// Throws InputError as evaluate() (not for the sample's own data).
Table1Report compute_table1(const SampleHand& hand, const Table1Options& options = {});

/// Rig segments of the fingers that some negative example grasped differently
/// ("<finger>_prox", "_mid", "_dist"), ascending; their motion relative to the parent is what
/// the negatives get wrong (the other segments' examples are fine).
std::vector<std::size_t> negative_segments(const Table1Report& report);

/// Mean of dense_segment_mean_mm[method] over `segments` (each segment has 3 markers, so this
/// is the mean over their markers). NaN for an empty list.
double mean_over_segments(const Table1Configuration& configuration, std::size_t method,
                          const std::vector<std::size_t>& segments);

/// The report as Markdown, beside the paper's Table 1 figures; `command` is the exact
/// regenerate command quoted in it. Deterministic (no dates, no timings).
std::string format_table1_markdown(const Table1Report& report, std::string_view command);

/// The paper's Table 1 (real hand, their capture): mean / median / max marker error (mm) for
/// configuration 0..2 = (a)..(c) and method 0..2 = 1a, 1b, 2.
struct PaperTable1Cell {
  double mean_mm, median_mm, max_mm;
};
PaperTable1Cell paper_table1(int configuration, int method);

}  // namespace glovebake
