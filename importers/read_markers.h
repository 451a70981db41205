#pragma once
// Marker trajectories from OpenSim TRC, plain CSV and C3D, converted to millimetres.

#include <filesystem>

#include "core/markers.h"

namespace glovebake {

/// Every reader throws InputError naming the file and the place: "line 12, column 5" for the
/// text formats, "byte 1030 (parameter POINT:LABELS)" or "frame 41, byte 18560" for C3D.

/// OpenSim TRC (tab separated, as OpenSim 4 reads it; header rows PathFileType / DataRate... /
/// values / labels / X1 Y1 Z1...). Units mm, cm or m; LF or CRLF. A missing marker is three
/// empty cells or three NaN cells (OpenSim writes "nan"); Time must increase. first_frame is
/// the first row's Frame#. Trailing cells beyond NumMarkers (unlabelled trajectories some
/// exporters append) must be complete numeric triples and are dropped.
MarkerData read_trc(const std::filesystem::path& path);

/// CSV `time,<M>_x,<M>_y,<M>_z,...` in millimetres, or in the unit named by an optional first
/// line `# units: m|cm|mm`. Empty cells are missing markers (all three of a marker); "nan" is
/// an error. Times strictly increase; rate_hz = 1 / median step (0 for one frame).
MarkerData read_marker_csv(const std::filesystem::path& path);

/// C3D: Intel, DEC and SGI/MIPS processor types, float and scaled int16 storage, POINT:LABELS
/// (and LABELS2...), POINT:UNITS (mm when absent), POINT:SCALE, POINT:RATE; parameters win over
/// their header copies. A residual word < 0 or a non-finite coordinate marks a missing sample.
/// Frame f is at f / POINT:RATE seconds; first_frame is the header's first frame number.
MarkerData read_c3d(const std::filesystem::path& path);

/// Dispatches on the extension (.trc, .csv, .c3d; case-insensitive); others are an InputError.
MarkerData read_markers(const std::filesystem::path& path);

}  // namespace glovebake
