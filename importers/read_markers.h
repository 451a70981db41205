#pragma once
// Marker trajectories from OpenSim TRC, plain CSV and C3D, converted to millimetres.

#include <filesystem>

#include "core/markers.h"

namespace glovebake {

/// OpenSim TRC (tab separated; header rows PathFileType / DataRate... / values / labels /
/// X1 Y1 Z1...). The Units value is honoured; LF or CRLF; empty cells are missing markers.
MarkerData read_trc(const std::filesystem::path& path);

/// CSV `time,<M>_x,<M>_y,<M>_z,...` in millimetres, or in the unit named by an optional first
/// line `# units: m|cm|mm`. Empty cells are missing markers.
MarkerData read_marker_csv(const std::filesystem::path& path);

/// C3D: Intel, DEC and SGI/MIPS processor types, float and scaled int16 storage, POINT:LABELS
/// (and LABELS2...), POINT:UNITS, POINT:SCALE, POINT:RATE; residual < 0 marks a missing sample.
MarkerData read_c3d(const std::filesystem::path& path);

/// Dispatches on the extension (.trc, .csv, .c3d; case-insensitive).
MarkerData read_markers(const std::filesystem::path& path);

}  // namespace glovebake
