#include "bake/steady_window.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <vector>

namespace glovebake {
namespace {

// Window ends are sample times, which a CSV writes in decimal: 0.37 + 1.0 need not be the
// double 1.37 exactly.
constexpr double kTimeSlackS = 1e-6;

}  // namespace

std::optional<GloveWindow> steadiest_glove_window(const GloveTake& take, double length_s) {
  assert(length_s > 0.0);
  const std::size_t n = take.frame_count(), sensors = take.sensor_count();
  if (n == 0 || sensors == 0) return std::nullopt;
  const std::vector<double>& t = take.times_s;
  if (t.back() - t.front() < length_s - kTimeSlackS) return std::nullopt;

  // Per sensor, prefix counts, sums and sums of squares of the present samples about the
  // sensor's first one (no precision lost to a large offset), so each window costs O(sensors).
  std::vector<std::size_t> count(sensors * (n + 1), 0);
  std::vector<double> sum(sensors * (n + 1), 0.0), sum_squared(sensors * (n + 1), 0.0);
  for (std::size_t s = 0; s < sensors; ++s) {
    const auto v = take.channel(s);
    double origin = 0.0;
    for (double x : v) {
      if (!std::isnan(x)) {
        origin = x;
        break;
      }
    }
    const std::size_t base = s * (n + 1);
    for (std::size_t f = 0; f < n; ++f) {
      const bool present = !std::isnan(v[f]);
      const double d = present ? v[f] - origin : 0.0;
      count[base + f + 1] = count[base + f] + (present ? 1 : 0);
      sum[base + f + 1] = sum[base + f] + d;
      sum_squared[base + f + 1] = sum_squared[base + f] + d * d;
    }
  }

  std::optional<GloveWindow> best;
  std::size_t last = 0;
  for (std::size_t first = 0; first < n; ++first) {
    const double end = t[first] + length_s;
    if (t.back() < end - kTimeSlackS) break;  // later windows are shorter still
    last = std::max(last, first);
    while (last + 1 < n && t[last + 1] <= end + kTimeSlackS) ++last;
    double spread = 0.0;
    bool complete = true;
    for (std::size_t s = 0; s < sensors; ++s) {
      const std::size_t base = s * (n + 1);
      const std::size_t k = count[base + last + 1] - count[base + first];
      if (k == 0) {
        complete = false;
        break;
      }
      const double mean = (sum[base + last + 1] - sum[base + first]) / double(k);
      spread +=
          std::max(0.0, (sum_squared[base + last + 1] - sum_squared[base + first]) / double(k) -
                            mean * mean);
    }
    if (!complete || (best && spread >= best->spread)) continue;
    best = GloveWindow{first, last, t[first], t[last], spread, 0.0, 0};
  }
  if (!best) return std::nullopt;
  for (std::size_t s = 0; s < sensors; ++s) {
    const auto v = take.channel(s);
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t f = best->first; f <= best->last; ++f) {
      if (std::isnan(v[f])) continue;
      lo = std::min(lo, v[f]);
      hi = std::max(hi, v[f]);
    }
    if (hi - lo > best->max_range) {
      best->max_range = hi - lo;
      best->max_range_sensor = s;
    }
  }
  return best;
}

std::optional<MarkerWindow> steadiest_marker_window(const MarkerData& data,
                                                    std::span<const std::size_t> markers,
                                                    std::size_t frames) {
  assert(frames >= 1);
  const std::size_t n = data.frame_count();
  if (n < frames) return std::nullopt;
  // Prefix sums per marker of p and |p|^2 about the marker's first present position (so a
  // capture far from the origin loses no precision), and of frames with every marker present.
  const std::size_t m = markers.size();
  std::vector<Eigen::Vector3d> sum(m * (n + 1), Eigen::Vector3d::Zero());
  std::vector<double> sum_squared(m * (n + 1), 0.0);
  std::vector<std::size_t> complete(n + 1, 0);
  std::vector<Eigen::Vector3d> origin(m, Eigen::Vector3d::Zero());
  for (std::size_t k = 0; k < m; ++k) {
    for (std::size_t f = 0; f < n; ++f) {
      if (!is_missing(data.at(f, markers[k]))) {
        origin[k] = data.at(f, markers[k]);
        break;
      }
    }
  }
  for (std::size_t f = 0; f < n; ++f) {
    bool all = true;
    for (std::size_t k = 0; k < m; ++k) {
      const Eigen::Vector3d& p = data.at(f, markers[k]);
      const std::size_t i = k * (n + 1) + f;
      sum[i + 1] = sum[i];
      sum_squared[i + 1] = sum_squared[i];
      if (is_missing(p)) {
        all = false;
        continue;
      }
      const Eigen::Vector3d d = p - origin[k];
      sum[i + 1] += d;
      sum_squared[i + 1] += d.squaredNorm();
    }
    complete[f + 1] = complete[f] + (all ? 1 : 0);
  }
  std::optional<MarkerWindow> best;
  for (std::size_t first = 0; first + frames <= n; ++first) {
    const std::size_t end = first + frames;  // one past the last row
    if (complete[end] - complete[first] != frames) continue;
    double spread = 0.0;
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t i = k * (n + 1);
      const Eigen::Vector3d mean = (sum[i + end] - sum[i + first]) / double(frames);
      spread +=
          (sum_squared[i + end] - sum_squared[i + first]) / double(frames) - mean.squaredNorm();
    }
    spread = std::max(spread, 0.0);  // rounding can take a constant capture just below 0
    if (best && spread >= best->spread_mm2) continue;
    best = MarkerWindow{first, end - 1, spread};
  }
  return best;
}

MarkerMotion marker_motion(const MarkerData& data, std::span<const std::size_t> markers,
                           std::size_t first, std::size_t last, std::size_t smoothing_frames) {
  assert(first <= last && last < data.frame_count() && smoothing_frames >= 1);
  const std::size_t half = smoothing_frames / 2;
  MarkerMotion worst;
  for (std::size_t marker : markers) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t f = first; f <= last; ++f) mean += data.at(f, marker);
    mean /= double(last - first + 1);
    for (std::size_t f = first; f <= last; ++f) {
      const std::size_t a = f - std::min(half, f - first), b = std::min(last, f + half);
      Eigen::Vector3d running = Eigen::Vector3d::Zero();
      for (std::size_t g = a; g <= b; ++g) running += data.at(g, marker);
      running /= double(b - a + 1);
      const double distance = (running - mean).norm();
      if (distance > worst.mm) worst = {distance, marker, f};
    }
  }
  return worst;
}

}  // namespace glovebake
