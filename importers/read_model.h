#pragma once
// Reads the calibrated hand model file ("glovebake-model/1", written by exporter/write_model.h).

#include <filesystem>

#include "posing/calibrate.h"

namespace glovebake {

/// Reads a model and rebuilds its completion tables (refitting each segment's stored choice).
/// InputError with the JSON pointer.
HandModel read_model(const std::filesystem::path& path);

}  // namespace glovebake
