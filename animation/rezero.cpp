#include "animation/rezero.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>

#include "core/errors.h"

namespace glovebake {

std::vector<double> rezero(GloveTake& take, double t0_s, double t1_s, std::span<const double> reference_phi) {
  assert(t0_s <= t1_s);
  assert(reference_phi.size() == take.sensor_count());
  const auto first = std::lower_bound(take.times_s.begin(), take.times_s.end(), t0_s);
  const auto last = std::upper_bound(first, take.times_s.end(), t1_s);
  if (first == last) {
    std::ostringstream what;
    what << "re-zero window " << t0_s << " .. " << t1_s << " s holds no frame";
    if (take.frame_count()) what << "; the take spans " << take.times_s.front() << " .. " << take.times_s.back() << " s";
    throw InputError(take.name, "time", what.str());
  }
  const auto begin = std::size_t(first - take.times_s.begin());
  const auto count = std::size_t(last - first);
  std::vector<double> offsets(take.sensor_count());
  std::vector<double> window;
  for (std::size_t s = 0; s < take.sensor_count(); ++s) {
    if (std::isnan(reference_phi[s])) continue;  // offsets[s] stays 0
    assert(std::isfinite(reference_phi[s]));
    window.clear();
    for (double v : take.channel(s).subspan(begin, count)) {
      if (std::isfinite(v)) window.push_back(v);
    }
    if (window.empty()) {
      std::ostringstream what;
      what << "no finite sample in the re-zero window " << t0_s << " .. " << t1_s << " s";
      throw InputError(take.name, "sensor '" + take.sensors[s] + "'", what.str());
    }
    // Median; the mean of the two middle values for an even count.
    const std::size_t mid = window.size() / 2;
    std::nth_element(window.begin(), window.begin() + mid, window.end());
    double median = window[mid];
    if (window.size() % 2 == 0) median = 0.5 * (median + *std::max_element(window.begin(), window.begin() + mid));
    offsets[s] = reference_phi[s] - median;
    for (double& v : take.channel(s)) v += offsets[s];
  }
  return offsets;
}

}  // namespace glovebake
