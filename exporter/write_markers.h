#pragma once
// Writes marker trajectories that read_trc / read_marker_csv read back exactly.

#include <filesystem>

#include "core/markers.h"

namespace glovebake {

/// Numbers are written as the shortest text that parses back to the same double, so reading
/// the file back gives bit-identical times and positions. A label the format cannot carry
/// (empty, or containing its separator or a line break) is an OutputError.

/// OpenSim TRC in millimetres, every frame, labels kept, missing markers as empty cells.
/// Frame# counts from data.first_frame. Written atomically (temp file + rename). Throws
/// OutputError.
void write_trc(const std::filesystem::path& path, const MarkerData& data);

/// CSV `time,<M>_x,<M>_y,<M>_z,...` in millimetres with a `# units: mm` first line.
void write_marker_csv(const std::filesystem::path& path, const MarkerData& data);

/// Dispatches on the extension (.trc or .csv).
void write_markers(const std::filesystem::path& path, const MarkerData& data);

}  // namespace glovebake
