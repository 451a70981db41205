#include "animation/process_take.h"

#include <cassert>
#include <cmath>
#include <sstream>

#include "animation/resample.h"
#include "animation/rezero.h"
#include "animation/trim.h"
#include "core/errors.h"

namespace glovebake {
namespace {

// Without repair, the checks it would have made on times and holes still apply.
void check_no_dropouts(const GloveTake& take, const std::optional<TimeWindow>& trim) {
  for (std::size_t s = 0; s < take.sensor_count(); ++s) {
    const auto column = take.channel(s);
    for (std::size_t f = 0; f < column.size(); ++f) {
      const bool kept = !trim || (take.times_s[f] >= trim->t0_s && take.times_s[f] <= trim->t1_s);
      if (kept && std::isnan(column[f])) {
        std::ostringstream what;
        what << "dropout (empty or NaN) at " << take.times_s[f]
             << " s; repair is off (--no-repair), so it cannot be filled";
        throw InputError(take.name,
                         "frame " + std::to_string(f) + ", sensor '" + take.sensors[s] + "'",
                         what.str());
      }
    }
  }
}

// Only dropouts that reach the trim window are errors: the message's advice is to trim them off.
void throw_unfilled(const GloveTake& take, const StreamReport& report, const RepairOptions& options,
                    const std::optional<TimeWindow>& trim) {
  for (const SensorReport& sensor : report.sensors) {
    for (const StreamIssue& issue : sensor.issues) {
      if (issue.kind != StreamIssueKind::dropout) continue;
      if (trim && (issue.t1_s < trim->t0_s || issue.t0_s > trim->t1_s)) continue;
      const bool at_start = issue.first_frame == 0;
      const bool at_end = issue.first_frame + issue.count == take.frame_count();
      std::ostringstream what;
      what << "dropout of " << issue.count << " samples from " << issue.t0_s << " to " << issue.t1_s
           << " s ";
      if (at_start || at_end) {
        what << "at the " << (at_start ? "start" : "end")
             << " of the take (nothing to interpolate from); "
             << "cut it off with --trim";
      } else {
        what << "is longer than the longest gap repair fills (" << options.max_gap_s
             << " s); raise --max-gap or cut it out with --trim";
      }
      throw InputError(
          take.name,
          "frame " + std::to_string(issue.first_frame) + ", sensor '" + sensor.sensor + "'",
          what.str());
    }
  }
}

}  // namespace

ProcessedTake process_take(GloveTake take, const StreamOptions& options,
                           std::span<const double> rezero_reference) {
  ProcessedTake out;
  if (options.repair) {
    out.report = repair(take, options.repair_options);
    if (out.report.has_errors())
      throw_unfilled(take, out.report, options.repair_options, options.trim);
  } else {
    out.report.take = take.name;
    for (const std::string& s : take.sensors) out.report.sensors.push_back({s, {}});
    for (std::size_t f = 0; f < take.frame_count(); ++f) {
      if (!std::isfinite(take.times_s[f]))
        throw InputError(take.name, "frame " + std::to_string(f), "time stamp is not finite");
      if (f > 0 && take.times_s[f] < take.times_s[f - 1]) {
        std::ostringstream what;
        what << "time goes back from " << take.times_s[f - 1] << " s to " << take.times_s[f]
             << " s (time stamps must not decrease)";
        throw InputError(take.name, "frame " + std::to_string(f), what.str());
      }
    }
    check_no_dropouts(take, options.trim);
  }
  if (options.rezero) {
    assert(rezero_reference.size() == take.sensor_count());
    out.rezero_offsets = rezero(take, options.rezero->t0_s, options.rezero->t1_s, rezero_reference);
  }
  if (options.trim) take = trim(take, options.trim->t0_s, options.trim->t1_s);

  out.rate = measure_rate(take.times_s);
  out.fps = options.fps > 0 ? options.fps : out.rate.rate_hz;
  if (!(out.fps > 0)) {
    throw InputError(take.name, "time",
                     "cannot tell the take's rate (fewer than 2 distinct time stamps); give --fps");
  }
  out.start_s = take.times_s.front();
  out.uniform = resample(take, out.fps);
  out.uniform.name = take.name;
  if (options.smooth) out.uniform = smooth(out.uniform, out.fps, *options.smooth);
  return out;
}

}  // namespace glovebake
