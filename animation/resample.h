#pragma once
// Glove streams to a uniform rate: what the exporter's key times (k / fps) need.

#include "core/glove_take.h"

namespace glovebake {

/// The take's own rate: 1 / median time step (repeated timestamps ignored); 0 for < 2 distinct
/// times.
double median_rate_hz(const GloveTake& take);

/// Samples every sensor at t0 + k / fps for k = 0 .. floor((t_end − t0) · fps + 0.01) (t0 = first
/// time; the result's times start at 0), linearly interpolating between the neighbouring samples
/// (a last key up to 1 % of a step after t_end, for rounded time stamps, holds the last sample).
/// Repeated timestamps are merged first (mean of their finite values). An output sample is NaN
/// when a neighbour it interpolates is a dropout (repair dropouts first to avoid that).
/// Precondition: fps > 0, non-decreasing times.
GloveTake resample(const GloveTake& take, double fps);

}  // namespace glovebake
