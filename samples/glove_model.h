#pragma once
// The sample glove's sensor model (internal to samples/): which joints each bend sensor reads,
// its response curve, noise and 8-bit quantisation.

#include <array>
#include <random>
#include <vector>

#include "samples/sample_hand.h"

namespace glovebake::sample_glove {

inline constexpr int kSensorCount = 18;

/// Per sensor (glove order), the angle it effectively bends through, degrees: its own joint
/// plus a little of the neighbouring joints (cross-coupling of bend sensors sewn side by side),
/// that pick-up scaled by `cross_coupling` (1 = the sample's glove).
std::array<double, kSensorCount> sensor_angles_deg(const HandPosture& posture,
                                                   double cross_coupling = 1.0);

/// Draws a response curve per sensor, of `design`'s shape, that maps the sensor's working
/// range into part of 0..255 (design.range_use_min..max of it).
std::vector<SensorCurve> make_curves(std::mt19937_64& rng, const HandDesign& design);

/// The noise-free, unquantised value of `curve` at `angle_deg`.
double response(const SensorCurve& curve, double angle_deg);

/// Device reading: response + Gaussian noise (sd `noise_counts`), rounded, clamped to 0..255.
double quantise(double value, double noise_counts, std::mt19937_64& rng);

}  // namespace glovebake::sample_glove
