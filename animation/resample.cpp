#include "animation/resample.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <vector>

namespace glovebake {

double median_rate_hz(const GloveTake& take) {
  std::vector<double> steps;
  for (std::size_t f = 1; f < take.frame_count(); ++f) {
    const double step = take.times_s[f] - take.times_s[f - 1];
    if (step > 0) steps.push_back(step);
  }
  if (steps.empty()) return 0.0;
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  return 1.0 / steps[steps.size() / 2];
}

GloveTake resample(const GloveTake& take, double fps) {
  assert(fps > 0);
  const std::size_t n = take.frame_count();
  const std::size_t sensors = take.sensor_count();
  GloveTake out;
  out.name = take.name;
  out.sensors = take.sensors;
  if (n == 0) return out;

  // Merge repeated timestamps (mean of the finite values).
  std::vector<double> times;
  std::vector<std::size_t> group_start;
  for (std::size_t f = 0; f < n; ++f) {
    if (times.empty() || take.times_s[f] != times.back()) {
      times.push_back(take.times_s[f]);
      group_start.push_back(f);
    }
  }
  group_start.push_back(n);
  const std::size_t m = times.size();
  // Without repeats the take's own columns are the merged ones.
  std::vector<double> merged(m < n ? m * sensors : 0);
  for (std::size_t s = 0; s < sensors && m < n; ++s) {
    auto column = take.channel(s);
    for (std::size_t g = 0; g < m; ++g) {
      double sum = 0;
      int count = 0;
      for (std::size_t f = group_start[g]; f < group_start[g + 1]; ++f) {
        if (!std::isnan(column[f])) sum += column[f], ++count;
      }
      merged[s * m + g] = count ? sum / count : std::numeric_limits<double>::quiet_NaN();
    }
  }

  const double t0 = times.front();
  // A last sample up to 1 % of a step before a grid point still gets that key (holding its
  // value): written time stamps are rounded (a 90 Hz take with 5 decimals ends at 5.32222 s,
  // 0.0002 steps before key 479), and a take at its own rate must keep every row.
  const std::size_t frames = std::size_t(std::floor((times.back() - t0) * fps + 0.01)) + 1;
  out.times_s.resize(frames);
  for (std::size_t k = 0; k < frames; ++k) out.times_s[k] = double(k) / fps;
  out.values.resize(frames * sensors);
  for (std::size_t s = 0; s < sensors; ++s) {
    const double* column = m < n ? merged.data() + s * m : take.channel(s).data();
    double* target = out.values.data() + s * frames;
    std::size_t i = 0;  // times[i] <= t < times[i + 1]
    for (std::size_t k = 0; k < frames; ++k) {
      const double t = t0 + double(k) / fps;
      while (i + 1 < m && times[i + 1] <= t) ++i;
      if (i + 1 >= m || times[i] == t) {
        target[k] = column[i];
        continue;
      }
      const double a = column[i], b = column[i + 1];
      const double u = (t - times[i]) / (times[i + 1] - times[i]);
      target[k] = a + (b - a) * u;  // NaN if either neighbour is a dropout
    }
  }
  return out;
}

}  // namespace glovebake
