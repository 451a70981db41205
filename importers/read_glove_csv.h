#pragma once
// Glove takes and static holds: CSV `time,<sensor>,...`.

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/glove_take.h"

namespace glovebake {

/// Reads every column; `time` (seconds) must be present and never decrease. An empty cell
/// (or "nan") is a dropout, stored as NaN. Throws InputError naming line and column.
GloveTake read_glove_csv(const std::filesystem::path& path);

/// Reorders/selects the columns of `take` to exactly `sensors`; a missing sensor is an
/// InputError naming `source` (the take's file).
GloveTake select_sensors(const GloveTake& take, std::span<const std::string> sensors,
                         const std::string& source);

/// A static hold reduced to one value per sensor: the median over [t0, t1] (whole take if no
/// window), ignoring dropouts. A sensor with no sample in the window is an InputError.
std::vector<double> hold_vector(const GloveTake& take, std::optional<std::pair<double, double>> window,
                                const std::string& source);

}  // namespace glovebake
