#pragma once
// Readers of a tracked root's own files: a rigid body's poses (CSV), and the frame transform
// from a studio frame to the rig frame (JSON).

#include <filesystem>
#include <string>

#include "core/markers.h"  // millimetres_per
#include "core/motion.h"
#include "core/root_track.h"

namespace glovebake {

/// Rigid-body CSV `time,x,y,z,qw,qx,qy,qz` (header names case-insensitive), the body's pose per
/// row: body → world, position in the unit of an optional first line `# units: m|cm|mm`, else
/// `default_units` (empty: the file must state it). The quaternion must be unit to 1e-3 (it is
/// renormalised); times strictly increase. A row whose seven pose cells are all empty is a frame
/// where the body was not tracked (RootTrack::tracked = 0). Returns the absolute poses
/// (relative_to_rest makes them root motions). InputError names the file, line and column.
RootTrack read_rigid_body_csv(const std::filesystem::path& path, const std::string& default_units);

/// True when `path` is a .csv (any case) whose header (after an optional `# units:` line) starts
/// `time,x,y,z,qw`: a rigid body rather than markers.
bool is_rigid_body_csv(const std::filesystem::path& path);

/// `glovebake-transform/1` JSON: x_rig = T(x_file), as {"matrix": 4×4 row-major} or
/// {"rotation": 3×3 rows or {"w","x","y","z"}, "translation": [x, y, z]}, with "unit" (mm, cm,
/// m) for the translation. The rotation must be orthonormal with det +1 (to 1e-6) and a matrix's
/// last row 0 0 0 1. InputError names the file and JSON pointer.
RigidMotion read_transform(const std::filesystem::path& path);

}  // namespace glovebake
