#pragma once
// The hand rig file, `glovebake-hand/1` (docs/formats.md), from a rig in memory.

#include <filesystem>
#include <string>

#include "core/hand.h"

namespace glovebake {

/// The rig as hand.json text: segments in rig order (name, parent, mesh, markers, sensor), the
/// mesh files and `reference_markers` relative to `dir` (the file's folder) with '/' separators,
/// units "mm" or "m" from rig.mesh_units_to_mm (1 or 1000). reference_mm is not written: it is
/// the reference capture's to give.
std::string hand_json(const HandRig& rig, const std::filesystem::path& reference_markers,
                      const std::filesystem::path& dir);

}  // namespace glovebake
