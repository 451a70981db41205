#pragma once
// The Blender import script (exporter/blender_import.py): imports a baked file with its take's
// frame rate and frame range, the workarounds Debian 12's Blender needs, and the studio camera.

#include <filesystem>
#include <string_view>

namespace glovebake {

/// The script's text, as shipped in the source tree.
std::string_view blender_import_script();

/// Writes the script to `path` (atomically; OutputError as AtomicFile).
void write_blender_import_script(const std::filesystem::path& path);

}  // namespace glovebake
