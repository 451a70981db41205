#pragma once
// A glove take read for a model and put through the stream stage (animation/process_take.h),
// with what the stage found, said in words a user can act on.

#include <optional>
#include <string>
#include <vector>

#include "animation/process_take.h"
#include "core/glove_take.h"
#include "core/motion.h"
#include "posing/calibrate.h"

namespace glovebake {

/// The take's columns in the model's sensor order, named after its file stem. `threads`: the
/// CSV reader's (the same take for any count).
GloveTake read_take_for(const HandModel& model, const std::string& path, unsigned threads = 1);

/// Frames (over all driving sensors) whose value lies outside the examples' range.
std::size_t count_out_of_range(const HandModel& model, const GloveTake& take);

/// The glove vector of the example a re-zero window holds: per sensor that drives a segment,
/// that example's value; NaN (left as is) for the others. `example`: its name, or absent for
/// the example closest to pose 0 (least total rotation of the segments against their parents).
/// `chosen` gets the example's name. SettingsError for a name the model does not have.
std::vector<double> rezero_reference(const HandModel& model,
                                     const std::optional<std::string>& example,
                                     std::string& chosen);

/// One take read and through the stream stage.
struct PreparedTake {
  std::string name;  // the file stem: the animation's name
  ProcessedTake take;
  std::vector<std::string> notes;     // repairs, re-zero offsets
  std::vector<std::string> warnings;  // unrepaired stream issues, values outside the examples
  /// The root segment per frame of take.uniform (world placement, bake/place_root.h); empty:
  /// the root stays at its reference pose.
  std::vector<RigidMotion> root_motions;
};

/// Reads `path` for `model` and runs the stream stage on it; `rezero_example` as
/// rezero_reference (only used with stream.rezero). Throws InputError naming the file.
PreparedTake prepare_take(const HandModel& model, const std::string& path,
                          const StreamOptions& stream,
                          const std::optional<std::string>& rezero_example, unsigned threads = 1);

}  // namespace glovebake
