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
/// (or "nan") is a dropout, stored as NaN. Throws InputError naming line and column (the first
/// error in the file). A long file is parsed on up to `threads` threads, each a run of lines.
GloveTake read_glove_csv(const std::filesystem::path& path, unsigned threads = 1);

/// Reorders/selects the columns of `take` to exactly `sensors` (moving them when they are
/// already those); a missing sensor is an InputError naming `source` (the take's file).
GloveTake select_sensors(GloveTake take, std::span<const std::string> sensors,
                         const std::string& source);

/// A static hold reduced to one value per sensor: the median over [t0, t1] (whole take if no
/// window), ignoring dropouts. A sensor with no sample in the window is an InputError.
std::vector<double> hold_vector(const GloveTake& take,
                                std::optional<std::pair<double, double>> window,
                                const std::string& source);

}  // namespace glovebake
