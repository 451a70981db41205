#pragma once
// The studio camera file (glovebake-camera/1).

#include <filesystem>

#include "core/camera.h"

namespace glovebake {

/// {"format": "glovebake-camera/1", "width", "height", "fx", "fy", "cx", "cy",
///  "distortion": {"k1", "k2", "p1", "p2", "k3"} (optional, each optional),
///  "world_to_camera": {"rotation": 3×3 rows or {"w","x","y","z"}, "translation": [x, y, z],
///  "unit": "mm"|"cm"|"m"}}. Checked: width, height whole and ≥ 1; fx, fy > 0; the principal
/// point inside the image; finite distortion; an orthonormal rotation with det +1 (to 1e-6).
/// InputError names the file and the JSON pointer.
StudioCamera read_camera(const std::filesystem::path& path);

}  // namespace glovebake
