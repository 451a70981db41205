#include "animation/rezero.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>

#include "animation/trim.h"
#include "core/errors.h"

namespace glovebake {

std::vector<double> rezero(GloveTake& take, double t0_s, double t1_s,
                           std::span<const double> reference_phi) {
  assert(t0_s <= t1_s);
  assert(reference_phi.size() == take.sensor_count());
  const auto [begin, count] = frames_in_window(take, t0_s, t1_s, "re-zero window");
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
    if (window.size() % 2 == 0)
      median = 0.5 * (median + *std::max_element(window.begin(), window.begin() + mid));
    offsets[s] = reference_phi[s] - median;
    for (double& v : take.channel(s)) v += offsets[s];
  }
  return offsets;
}

}  // namespace glovebake
