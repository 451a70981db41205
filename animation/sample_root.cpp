#include "animation/sample_root.h"

#include <algorithm>
#include <iomanip>
#include <sstream>

#include "animation/take_rate.h"
#include "core/errors.h"
#include "posing/track_root.h"

namespace glovebake {
namespace {

std::string seconds(double s) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << s << " s";
  return out.str();
}

}  // namespace

RootSamples sample_root(const RootTrack& track, std::span<const double> take_times_s,
                        const RootTiming& timing, const std::string& take) {
  std::vector<std::size_t> tracked;  // indices of the tracked poses
  for (std::size_t i = 0; i < track.size(); ++i) {
    if (track.tracked[i]) tracked.push_back(i);
  }
  RootSamples out;
  if (take_times_s.empty()) return out;
  if (tracked.empty()) throw InputError(track.source, "", "the root is never tracked");
  const double median_hz = measure_rate(track.times_s).median_hz;
  const double step = median_hz > 0 ? 1.0 / median_hz : 0.0;
  // Key times a hair outside the span (rounding of the two files' time stamps) take the end pose.
  const double slack_s = 1e-6 + 1e-3 * step;
  const double first_s = track.times_s[tracked.front()], last_s = track.times_s[tracked.back()];
  const double t0 = take_times_s.front() + timing.offset_s;
  const double t1 = take_times_s.back() + timing.offset_s;
  if (t0 < first_s - slack_s || t1 > last_s + slack_s) {
    std::ostringstream what;
    what << "take '" << take << "' runs from " << seconds(take_times_s.front()) << " to "
         << seconds(take_times_s.back()) << ", root-file time " << seconds(t0) << " to "
         << seconds(t1) << " with --root-offset " << timing.offset_s << ", but the root is tracked "
         << "only from " << seconds(first_s) << " to " << seconds(last_s)
         << ": set --root-offset (root-file time = take time + offset) or cut the take with --trim";
    throw InputError(track.source, "time", what.str());
  }

  out.motions.resize(take_times_s.size());
  std::size_t k = 0;  // into `tracked`: tracked[k] is the last tracked pose at or before τ
  for (std::size_t f = 0; f < take_times_s.size(); ++f) {
    const double tau = std::clamp(take_times_s[f] + timing.offset_s, first_s, last_s);
    while (k + 1 < tracked.size() && track.times_s[tracked[k + 1]] <= tau) ++k;
    const std::size_t a = tracked[k];
    if (track.times_s[a] == tau || k + 1 == tracked.size()) {
      out.motions[f] = track.motions[a];
      continue;
    }
    const std::size_t b = tracked[k + 1];
    const double ta = track.times_s[a], tb = track.times_s[b];
    const bool gap = b > a + 1 || (step > 0 && tb - ta > 2.5 * step);
    bool held = false;
    if (gap) {
      const bool long_gap = tb - ta > timing.max_gap_s;
      if (long_gap && !timing.hold) {
        std::ostringstream place, what;
        if (b > a + 1) {
          place << "frames " << a + 1 << ".." << b - 1;
        } else {
          place << "between frames " << a << " and " << b;
        }
        place << " (" << seconds(ta) << " to " << seconds(tb) << ")";
        what << "the root is not tracked for " << seconds(tb - ta)
             << ", longer than --root-max-gap " << timing.max_gap_s << " s; take '" << take
             << "' frame " << f << " (" << seconds(take_times_s[f])
             << ") falls in it: --root-hold keeps the last tracked "
             << "pose, or raise --root-max-gap";
        throw InputError(track.source, place.str(), what.str());
      }
      held = long_gap;
      if (out.gaps.empty() || out.gaps.back().first != a + 1 || out.gaps.back().t0_s != ta) {
        out.gaps.push_back({ta, tb, a + 1, b - 1, 0, held});
      }
      ++out.gaps.back().keys;
    }
    out.motions[f] = held ? track.motions[a]
                          : blend_about(track.motions[a], track.motions[b], (tau - ta) / (tb - ta),
                                        track.pivot_mm);
  }
  return out;
}

}  // namespace glovebake
