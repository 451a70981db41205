#pragma once
// Writes marker trajectories that read_trc / read_marker_csv read back exactly.

#include <filesystem>

#include "core/markers.h"

namespace glovebake {

/// OpenSim TRC in millimetres, every frame, labels kept, missing markers as empty cells.
/// Written atomically (temp file + rename). Throws OutputError.
void write_trc(const std::filesystem::path& path, const MarkerData& data);

/// CSV `time,<M>_x,<M>_y,<M>_z,...` in millimetres with a `# units: mm` first line.
void write_marker_csv(const std::filesystem::path& path, const MarkerData& data);

/// Dispatches on the extension (.trc or .csv).
void write_markers(const std::filesystem::path& path, const MarkerData& data);

}  // namespace glovebake
