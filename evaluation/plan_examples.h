#pragma once
// Which grasps to record next (`glovebake plan`, docs/method.md "Choosing the next grasps"):
// for every sensor that drives a segment, where the posture examples lie against the range the
// glove reaches in the takes, an error expected from the distance to the nearest example (its
// rate measured by the model's own leave-one-out errors), and the library grasps
// (core/grasp_library.h) that would lower that error most, placed on each sensor by inverting the
// model's own joint curve at the grasp's typical angle.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "core/glove_take.h"
#include "posing/calibrate.h"

namespace glovebake {

/// A grasp that lowers the hand's expected error by less than this is not suggested: it would
/// be measured at the markers' noise, not the model's.
inline constexpr double kMinPlanGainMm = 0.01;

struct PlanOptions {
  int suggestions = 5;  // grasps to recommend, chosen one after another
};

/// An interval of a sensor's reach with no example inside.
struct SensorGap {
  double lo = 0.0, hi = 0.0;    // raw glove units
  double frame_fraction = 0.0;  // of the takes' frames (of the reach's span without takes)
};

struct SensorPlan {
  int sensor = -1;                          // rig sensor index
  std::string name;                         // the rig's sensor name
  std::vector<int> segments;                // the segments it drives, rig order
  int joint_segment = -1;                   // the first of them: where library grasps are placed
  double reach_min = 0.0, reach_max = 0.0;  // the takes' values (the examples' range without)
  std::size_t samples = 0;                  // finite take values
  std::vector<double> examples;             // the used examples' values, ascending
  double outside_fraction = 0.0;            // of the samples, beyond the examples' range
  double loo_mm = 0.0;                      // mean leave-one-out error of its segments' models
  /// How fast its segments' own error grows with the distance to the nearest example, summed
  /// over them (mm on their markers per sensor unit): measured on the examples with neighbours
  /// on both sides (inside) and on the range's ends (outside), from their leave-one-out errors.
  double rate_inside_mm = 0.0, rate_outside_mm = 0.0;
  /// Its part of the hand's expected error (ExamplePlan::expected_mm), mm: the parts of all
  /// sensors add up to the whole.
  double expected_mm = 0.0;
  SensorGap widest_gap;  // the longest stretch of the reach without an example
  double wanted = 0.0;   // the one new example value that would lower expected_mm most
  double wanted_gain_mm = 0.0;
  /// Along the reach, at `grid`: its part of the hand's expected error at that value now and
  /// with every suggestion recorded (mm; weighted by `density` and summed, expected_mm), and the
  /// samples' density (fraction per bin). For the plot.
  std::vector<double> grid, error_mm, error_after_mm, density;
};

struct GraspSuggestion {
  std::string name, object;
  double gain_mm = 0.0;          // lowers the hand's expected error by this
  std::vector<double> values;    // per SensorPlan: where the grasp is expected (NaN: unplaced)
  std::vector<double> gains_mm;  // per SensorPlan: its part of gain_mm
};

struct ExamplePlan {
  std::vector<SensorPlan> sensors;  // the driving sensors, rig order
  bool from_takes = false;          // reach from takes; else the examples' own range
  /// The hand's expected error: the mean over the takes' samples and the driven segments of the
  /// errors expected along each segment's chain (its own and its ancestors', added: at most
  /// what they make together), each the rate times the distance to the nearest example.
  double expected_mm = 0.0;
  double expected_after_mm = 0.0;            // the same with every suggestion recorded
  std::vector<GraspSuggestion> suggestions;  // in the order to record them
  /// Every library grasp not yet recorded that some sensor places, in library order: where it
  /// would read and what it alone would gain (as the first suggestion).
  std::vector<GraspSuggestion> placed;
  std::vector<std::string> recorded;  // library grasps among the model's examples
  std::vector<std::string> unplaced;  // library grasps no sensor could place
};

/// Plans the next grasps for `model` over `takes` (columns in rig sensor order, as
/// read_take_for gives them; empty: the reach is the examples' own range, so only the gaps
/// between examples count). Library grasps already among the examples (by name) are not
/// suggested. A suggestion must lower the expected error by kMinPlanGainMm: fewer than
/// options.suggestions when nothing else does.
ExamplePlan plan_examples(const HandModel& model, std::span<const GloveTake> takes,
                          const PlanOptions& options = {});

}  // namespace glovebake
