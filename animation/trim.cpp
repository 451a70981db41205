#include "animation/trim.h"

#include <algorithm>
#include <cassert>
#include <sstream>

#include "core/errors.h"

namespace glovebake {

FrameRange frames_in_window(const GloveTake& take, double t0_s, double t1_s,
                            const char* window_name) {
  assert(t0_s <= t1_s);
  // Times are non-decreasing, so the window is one contiguous run of frames.
  const auto first = std::lower_bound(take.times_s.begin(), take.times_s.end(), t0_s);
  const auto last = std::upper_bound(first, take.times_s.end(), t1_s);
  if (first == last) {
    std::ostringstream what;
    what << window_name << " " << t0_s << " .. " << t1_s << " s holds no frame";
    if (take.frame_count())
      what << "; the take spans " << take.times_s.front() << " .. " << take.times_s.back() << " s";
    throw InputError(take.name, "time", what.str());
  }
  return {std::size_t(first - take.times_s.begin()), std::size_t(last - first)};
}

GloveTake trim(const GloveTake& take, double t0_s, double t1_s) {
  const auto [begin, count] = frames_in_window(take, t0_s, t1_s, "trim window");
  GloveTake out;
  out.name = take.name;
  out.sensors = take.sensors;
  out.times_s.assign(take.times_s.begin() + std::ptrdiff_t(begin),
                     take.times_s.begin() + std::ptrdiff_t(begin + count));
  out.values.resize(count * take.sensor_count());
  for (std::size_t s = 0; s < take.sensor_count(); ++s) {
    const auto column = take.channel(s).subspan(begin, count);
    std::copy(column.begin(), column.end(), out.channel(s).begin());
  }
  return out;
}

}  // namespace glovebake
