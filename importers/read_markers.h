#pragma once
// Marker trajectories from OpenSim TRC, plain CSV and C3D, converted to millimetres.

#include <filesystem>

#include "core/markers.h"

namespace glovebake {

/// Every reader throws InputError naming the file and the place: "line 12, column 5" for the
/// text formats, "byte 1030 (parameter POINT:LABELS)" or "frame 41, byte 18560" for C3D.
/// Counts a file states (frames, markers, points) are checked against its real size before
/// anything is allocated from them. What a reader accepts against the rules — the irregular
/// forms real capture systems write — it reads the way other readers do and reports in
/// MarkerData::warnings, each text "file:place: what" like an error.

/// OpenSim TRC (tab separated, as OpenSim 4 reads it; header rows PathFileType / DataRate... /
/// values / labels / X1 Y1 Z1...). Units mm, cm or m; LF or CRLF. A missing marker is three
/// empty cells or three NaN cells (OpenSim writes "nan"); Time must increase. first_frame is
/// the first row's Frame#. Trailing cells beyond NumMarkers (unlabelled trajectories some
/// exporters append) must be complete numeric triples and are dropped.
/// Warned and read: no Units key or value (millimetres); two tabs at the end of a row (one is
/// silent); Frame# not consecutive (each row stays a frame at its own Time; none inserted).
MarkerData read_trc(const std::filesystem::path& path);

/// CSV `time,<M>_x,<M>_y,<M>_z,...` in millimetres, or in the unit named by an optional first
/// line `# units: m|cm|mm`. Empty cells are missing markers (all three of a marker); "nan" is
/// an error. Times strictly increase; rate_hz = 1 / median step (0 for one frame).
/// Warned and read: "# units:" with no unit (millimetres).
MarkerData read_marker_csv(const std::filesystem::path& path);

/// C3D: Intel, DEC and SGI/MIPS processor types, float and scaled int16 storage, POINT:LABELS
/// (and LABELS2...), POINT:UNITS (mm when absent), POINT:SCALE, POINT:RATE; parameters win over
/// their header copies. A residual word < 0 or a non-finite coordinate marks a missing sample.
/// Frame f is at f / POINT:RATE seconds; first_frame is the header's first frame number (or
/// TRIAL:ACTUAL_START_FIELD).
/// Warned and read: a header value (points, scale, rate, data start, first/last frame) that
/// disagrees with its parameter (the parameter is used; both values named); a parameter named
/// twice in a group (the first is kept; both byte offsets named); parameter records running past
/// the block count of the parameter header, or a block count past the data (records are read to
/// the last one). Records reaching into the data section are an error.
MarkerData read_c3d(const std::filesystem::path& path);

/// Dispatches on the extension (.trc, .csv, .c3d; case-insensitive); others are an InputError.
MarkerData read_markers(const std::filesystem::path& path);

}  // namespace glovebake
