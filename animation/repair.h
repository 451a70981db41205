#pragma once
// Glove stream repair: find dropouts, spikes, stuck and saturated sensors in a raw take, fill
// short dropouts and remove one-sample spikes, and report everything per sensor.

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "core/glove_take.h"

namespace glovebake {

struct RepairOptions {
  /// Dropout runs (NaN) whose hole — the time from the last finite sample before to the first
  /// one after — is at most this long are filled by linear interpolation in time. Longer runs,
  /// and runs at the start or end of the take (no sample on one side), stay NaN and are
  /// reported as unfilled. 0 fills nothing.
  double max_gap_s = 0.1;
  /// A sample is a spike when it differs from the median of itself and its two neighbours by
  /// more than max(spike_threshold · local variation, spike_min_counts), the local variation
  /// being the median |first difference| over ±spike_window samples around it. <= 0 disables.
  double spike_threshold = 8.0;
  double spike_min_counts = 4.0;  // raw glove units; keeps quantisation steps from counting
  int spike_window = 8;
  /// A run of bit-identical values longer than this is reported as stuck. <= 0 disables.
  double stuck_s = 2.0;
  /// Samples at or beyond these ADC limits (raw glove units) are reported as saturated.
  /// NaN disables the check on that side (e.g. 0 and 255 for an 8-bit glove).
  double adc_min = std::numeric_limits<double>::quiet_NaN();
  double adc_max = std::numeric_limits<double>::quiet_NaN();
};

enum class StreamIssueKind {
  dropout_filled,  // NaN run interpolated (a warning)
  dropout,         // NaN run left in place: too long or at an end (an error for posing)
  spike,           // one-sample glitch, replaced by the median of 3
  stuck,           // bit-identical for longer than RepairOptions::stuck_s (not changed)
  saturated_low,   // at or below RepairOptions::adc_min (not changed)
  saturated_high,  // at or above RepairOptions::adc_max (not changed)
};

/// "dropout (filled)", "dropout", "spike", "stuck", "saturated (min)", "saturated (max)".
const char* issue_name(StreamIssueKind kind);

/// A run of consecutive affected samples: frames first_frame .. first_frame + count − 1 of the
/// input take, at times t0_s .. t1_s (the take's own time stamps).
struct StreamIssue {
  StreamIssueKind kind = StreamIssueKind::dropout;
  double t0_s = 0.0;
  double t1_s = 0.0;
  std::size_t first_frame = 0;
  std::size_t count = 0;
};

struct SensorReport {
  std::string sensor;
  std::vector<StreamIssue> issues;  // sorted by kind, then by first_frame
};

struct StreamReport {
  std::string take;
  std::vector<SensorReport> sensors;  // one per take sensor, in column order

  /// Issues of this kind over all sensors (runs, not samples).
  std::size_t count(StreamIssueKind kind) const;
  /// Samples affected by issues of this kind over all sensors.
  std::size_t samples(StreamIssueKind kind) const;
  /// True when a dropout is left unfilled: posing the take would throw.
  bool has_errors() const { return count(StreamIssueKind::dropout) > 0; }
};

/// Repairs `take` in place and reports what it found. Order: the time check, spikes (on finite
/// triples of the raw samples), dropout filling, then stuck and saturation detection on the
/// repaired values. Timestamps are not changed (repeats stay; resample merges them).
/// Throws InputError(take.name, "frame <f>") for a non-finite time stamp or one earlier than
/// the frame before.
StreamReport repair(GloveTake& take, const RepairOptions& options = {});

}  // namespace glovebake
