#pragma once
// A glove take's own rate, as a key rate: the median time step, snapped to the rate the glove
// was most likely set to, and how much the steps wander around it.

#include <span>

namespace glovebake {

/// The common glove and capture rates (Hz) a measured rate snaps to.
inline constexpr double kCommonRatesHz[] = {24,  25,  30,  48,  50,  60,  90,  100,
                                            120, 200, 240, 250, 480, 500, 1000};

struct TakeRate {
  double rate_hz = 0.0;      // the key rate: median_hz snapped, or 4 significant digits; 0: none
  double median_hz = 0.0;    // 1 / the median positive time step, as measured
  bool snapped = false;      // rate_hz is one of kCommonRatesHz (within 0.1 % of median_hz)
  double jitter_ms = 0.0;    // rms of (step − 1 / rate_hz) over the positive steps, milliseconds
  double max_step_ms = 0.0;  // the longest step (a gap shows here), milliseconds
};

/// The nearest of kCommonRatesHz when within 0.1 % of `measured_hz`, else `measured_hz` rounded
/// to 4 significant digits (90.0009 → 90, 120.00000000000043 → 120, 73.3425 → 73.34). `snapped`
/// (may be null) says which. measured_hz <= 0 (no rate) gives 0.
double snap_rate_hz(double measured_hz, bool* snapped = nullptr);

/// The rate of time stamps `times_s` (non-decreasing; repeated stamps are not steps); all zero
/// for fewer than two distinct times.
TakeRate measure_rate(std::span<const double> times_s);

}  // namespace glovebake
