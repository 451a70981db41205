#pragma once
// A glove take read for a model and put through the stream stage (animation/process_take.h),
// with what the stage found, said in words a user can act on.

#include <optional>
#include <string>
#include <vector>

#include "animation/process_take.h"
#include "core/glove_take.h"
#include "core/motion.h"
#include "importers/read_glove_csv.h"
#include "posing/calibrate.h"

namespace glovebake {

/// How take files are read (importers/read_glove_csv.h): `--columns`, `--time-unit`.
struct TakeReading {
  ColumnMap columns;                  // the glove's column names → the rig's sensors
  std::optional<TimeUnit> time_unit;  // absent: seconds, refusing times that look like ms / us
};

/// What read_take_for found besides the samples.
struct TakeColumns {
  GloveCsvForm form;
  /// Rig sensors the file has no column for and the model reads for no segment (neither
  /// driving nor coupled): their columns are 0 and the stream stage says nothing about them.
  std::vector<std::size_t> absent;
  std::vector<std::string> notes;  // one line naming the absent sensors, if any
};

/// The take's columns in the model's sensor order, named after its file stem. A sensor without
/// a column is an InputError naming the file, the sensor and the segment it drives when the
/// model reads it; otherwise it is `absent`. `threads`: the CSV reader's (the same take for any
/// count).
GloveTake read_take_for(const HandModel& model, const std::string& path, const TakeReading& reading,
                        TakeColumns* found = nullptr, unsigned threads = 1);
/// The same with the default reading (seconds, no column map).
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

/// One take read and through the stream stage (or, for prepare_postures, as written).
struct PreparedTake {
  std::string name;  // the file stem: the animation's name
  ProcessedTake take;
  GloveCsvForm form;                  // how the file was written (separator, BOM, ...)
  std::vector<std::string> notes;     // the key rate, repairs, re-zero offsets, absent sensors
  std::vector<std::string> warnings;  // unrepaired stream issues, values outside the examples
  /// The root segment per frame of take.uniform (world placement, bake/place_root.h); empty:
  /// the root stays at its reference pose.
  std::vector<RigidMotion> root_motions;
};

/// Reads `path` for `model` and runs the stream stage on it; `rezero_example` as
/// rezero_reference (only used with stream.rezero). Throws InputError naming the file.
PreparedTake prepare_take(const HandModel& model, const std::string& path,
                          const StreamOptions& stream,
                          const std::optional<std::string>& rezero_example, unsigned threads = 1,
                          const TakeReading& reading = {});

/// Reads `path` for `model` as a list of postures (`--as-postures`): every row is one frame
/// as written, at its own time, without repair, resampling or filtering. take.fps is the rows'
/// rate (measure_rate; 1 when they have no rate). A dropout in a sensor the model reads is an
/// InputError naming the file, the row (0-based, as pose --frame counts them) and the sensor.
PreparedTake prepare_postures(const HandModel& model, const std::string& path,
                              const TakeReading& reading = {});

}  // namespace glovebake
