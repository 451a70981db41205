#pragma once
// Hand rig JSON ("glovebake-hand/1") and posture examples JSON ("glovebake-examples/1").

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/examples.h"
#include "core/hand.h"

namespace glovebake {

/// The "format" member of a glovebake JSON file ("glovebake-hand/1", ...), to dispatch on.
std::string json_format(const std::filesystem::path& path);

/// Reads the rig, its reference markers (TRC/CSV/C3D, mean over frames) and resolves mesh
/// paths relative to the JSON file. Sorts segments so that parents precede children.
/// Throws InputError naming the JSON pointer of the offending element.
HandRig read_hand(const std::filesystem::path& path);

struct ExampleSet {
  std::filesystem::path hand_path;  // resolved "hand" of the manifest
  std::vector<PostureExample> examples;
};

/// Reads an examples manifest: per example a static-hold glove CSV (median over the window)
/// and a static marker capture (mean over the frames). Checks every rig marker and sensor. The
/// manifest's optional "columns" (a column map file) and "time_unit" apply to every hold.
ExampleSet read_examples(const std::filesystem::path& path, const HandRig& hand);

}  // namespace glovebake
