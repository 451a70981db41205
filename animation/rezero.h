#pragma once
// Re-zeroing a glove that drifted between calibration and take.

#include <span>
#include <vector>

#include "core/glove_take.h"

namespace glovebake {

/// Adds one offset per sensor to every sample of `take` (in place) so that the sensor's median
/// over the frames with t0_s <= time <= t1_s (finite samples only) equals reference_phi[s]:
/// the glove vector the model has for the posture held in that window (normally the open-hand
/// pose-0 example). Returns the offsets (raw glove units, one per sensor). Values are not
/// clamped to the ADC range. A NaN reference leaves its sensor as it is (offset 0: a sensor
/// that drives no segment has no reference). Preconditions: t0_s <= t1_s; reference_phi has
/// one value per take sensor, in the take's column order.
/// Throws InputError(take.name, "time") when the window holds no frame, and
/// InputError(take.name, "sensor '<name>'") when a sensor has no finite sample in it.
std::vector<double> rezero(GloveTake& take, double t0_s, double t1_s,
                           std::span<const double> reference_phi);

}  // namespace glovebake
