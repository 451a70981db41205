#pragma once
// Smoothing of uniformly sampled glove streams: the One Euro filter (Casiez, Roussel and Vogel,
// "1€ Filter: A Simple Speed-based Low-pass Filter for Noisy Input in Interactive Systems",
// CHI 2012), one independent filter per sensor.

#include "core/glove_take.h"

namespace glovebake {

/// A first-order low-pass whose cutoff rises with the signal's speed:
///   cutoff = min_cutoff_hz + beta · |smoothed derivative|   (derivative in glove units / s,
/// itself low-passed at d_cutoff_hz). min_cutoff_hz sets the jitter at rest (lower: smoother,
/// more lag when slow), beta the lag on fast motion (higher: less lag, more jitter when fast).
struct OneEuroOptions {
  double min_cutoff_hz = 1.0;  // > 0
  double beta = 0.0;           // >= 0, seconds per glove unit
  double d_cutoff_hz = 1.0;    // > 0
};

/// The filtered take (same sensors, times and size). Per sensor, with rate r = fps, Te = 1/r,
/// alpha(fc) = 1 / (1 + r / (2π fc)):
///   y_0 = x_0, dy_0 = 0;   for i >= 1:
///   d_i = (x_i − x_{i−1}) · r,   dy_i = dy_{i−1} + alpha(d_cutoff_hz) (d_i − dy_{i−1}),
///   y_i = y_{i−1} + alpha(min_cutoff_hz + beta |dy_i|) (x_i − y_{i−1}).
/// The derivative is of the raw samples, as in the authors' reference code. Deterministic: a
/// plain forward pass. A NaN sample stays NaN and restarts the filter at the next finite one.
/// Precondition: the take is uniformly sampled at `fps` (resample's output), fps > 0, options
/// in range.
GloveTake smooth(const GloveTake& take, double fps, const OneEuroOptions& options);

}  // namespace glovebake
