#pragma once
// The stream stage of a bake: a raw glove take as read from its file to the uniform, clean
// take that posing samples at the key rate.

#include <optional>
#include <span>
#include <vector>

#include "animation/repair.h"
#include "animation/smooth.h"
#include "animation/take_rate.h"
#include "core/glove_take.h"

namespace glovebake {

/// A time window in the take's own time stamps, seconds, t0_s <= t1_s.
struct TimeWindow {
  double t0_s = 0.0;
  double t1_s = 0.0;
};

struct StreamOptions {
  bool repair = true;  // detect and repair (animation/repair.h); off: as read
  RepairOptions repair_options;
  std::optional<TimeWindow> rezero;  // open-hand interval for per-sensor re-zeroing
  std::optional<TimeWindow> trim;    // keep only this part of the take
  double fps = 0.0;  // key rate; 0 = the (trimmed) take's own: measure_rate(...).rate_hz
  std::optional<OneEuroOptions> smooth;
};

struct ProcessedTake {
  GloveTake uniform;  // times k / fps from 0, no NaN
  double fps = 0.0;
  double start_s = 0.0;  // the raw take's time of uniform frame 0 (its first, trimmed, sample)
  TakeRate rate;         // the (trimmed) take's own rate, measured from its time stamps
  StreamReport report;   // what repair found, in the raw take's times
  std::vector<double> rezero_offsets;  // per sensor (raw glove units) when re-zeroed, else empty
};

/// repair → re-zero → trim → resample → smooth, in that order: the re-zero window is in the
/// raw take's time and may lie outside the trimmed part; smoothing needs the uniform rate.
/// `rezero_reference`: one value per take sensor (the glove vector of the posture held in the
/// re-zero window; NaN leaves that sensor as it is); only read when options.rezero is set.
/// Throws InputError(take.name, ...) for decreasing or non-finite times, a dropout that repair
/// cannot fill (naming the sensor and its time range, and how to get past it) or, without
/// repair, any dropout — in both cases only inside the trim window, if any — a take with
/// fewer than two distinct times (no rate; give fps), a trim or re-zero window without frames.
ProcessedTake process_take(GloveTake take, const StreamOptions& options,
                           std::span<const double> rezero_reference = {});

}  // namespace glovebake
