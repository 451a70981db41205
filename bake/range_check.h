#pragma once
// Glove values against the posture examples' range, said so that a user can tell a take that
// leaves the range a little (normal: the examples do not reach every extreme) from one whose
// glove is scaled or zeroed otherwise than at calibration (counts ×4, a re-zero window that
// does not hold the example's pose).

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/glove_take.h"
#include "posing/calibrate.h"

namespace glovebake {

/// How far one driving sensor of a take leaves the examples' range.
struct SensorExcess {
  std::size_t sensor = 0;       // rig sensor index
  std::size_t frames = 0;       // frames with the value outside the range
  double min = 0.0, max = 0.0;  // the take's own range of the sensor (finite values)
  double below = 0.0;           // counts below the examples' minimum (0: never below)
  double above = 0.0;           // counts above the examples' maximum (0: never above)
  double span = 0.0;            // the examples' max − min (counts)
  /// The larger excess as a percentage of span (infinite for a span of 0).
  double percent() const;
};

/// A take whose every excess is within this share of its sensor's span leaves the range "a
/// little": a note, not a warning. Beyond kFarPercent the warning says the glove is likely
/// scaled or zeroed otherwise than at calibration.
inline constexpr double kSlightPercent = 25.0;
inline constexpr double kFarPercent = 50.0;
/// A re-zero offset beyond this share of the span is more than drift.
inline constexpr double kRezeroPercent = 25.0;

/// Every sensor that drives a segment and leaves the examples' range in `take` (columns in rig
/// sensor order), largest percent() first.
std::vector<SensorExcess> outside_examples(const HandModel& model, const GloveTake& take);

/// "160 counts above (97 % of the examples' span 40..205)": how far one value (or range) is
/// beyond the examples' range of `sensor`.
std::string excess_text(const HandModel& model, const SensorExcess& excess);

/// One line for the take (`name`: its file stem), or nothing when every value is inside the
/// examples' range: a note when it leaves the range a little, else a warning.
void describe_outside(const HandModel& model, const GloveTake& take, const std::string& name,
                      std::vector<std::string>& notes, std::vector<std::string>& warnings);

/// A warning when a re-zero moved a driving sensor by more than kRezeroPercent of its
/// examples' span: the window most likely does not hold example `reference` (offsets: one per
/// rig sensor, as ProcessedTake::rezero_offsets).
std::optional<std::string> rezero_warning(const HandModel& model, std::span<const double> offsets,
                                          const std::string& reference, const std::string& name);

}  // namespace glovebake
