#pragma once
// Writes the calibrated hand model file ("glovebake-model/1", read by importers/read_model.h):
// self-contained, so predict / bake / pose need nothing but the model and a take.

#include <filesystem>

#include "posing/calibrate.h"

namespace glovebake {

/// Writes the rig (mesh paths absolute), reference markers, per-segment example tables
/// (φ, q, t, residual, and a weight where it is not 1: a rejected example), method,
/// extrapolation policy, sensor ranges and residual summary, and for the methods that select
/// per segment (selects_per_segment) each segment's choice, so reading refits that one model.
/// Atomic; OutputError. Numbers are written in shortest round-trip form: read_model gives back
/// the same model.
void write_model(const std::filesystem::path& path, const HandModel& model);

}  // namespace glovebake
