#include "animation/sync_root.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <vector>

#include "animation/take_rate.h"
#include "core/errors.h"

namespace glovebake {
namespace {

// |ω| between consecutive tracked samples, at their mid times.
struct Speed {
  std::vector<double> t, w;
};

Speed angular_speed(const RootTrack& r) {
  Speed s;
  for (std::size_t i = 1; i < r.size(); ++i) {
    if (!r.tracked[i] || !r.tracked[i - 1]) continue;
    const double dt = r.times_s[i] - r.times_s[i - 1];
    if (!(dt > 0)) continue;
    const double angle = r.motions[i - 1].rotation.angularDistance(r.motions[i].rotation);
    s.t.push_back(0.5 * (r.times_s[i] + r.times_s[i - 1]));
    s.w.push_back(angle / dt);
  }
  return s;
}

// Linear interpolation of `s` at time t (clamped at the ends).
double at(const Speed& s, double t) {
  const auto it = std::lower_bound(s.t.begin(), s.t.end(), t);
  if (it == s.t.begin()) return s.w.front();
  if (it == s.t.end()) return s.w.back();
  const std::size_t b = std::size_t(it - s.t.begin()), a = b - 1;
  const double u = (t - s.t[a]) / (s.t[b] - s.t[a]);
  return s.w[a] + u * (s.w[b] - s.w[a]);
}

// Pearson r of imu.w against root |ω| at imu.t + offset, over every `stride`-th IMU sample.
double correlation(const Speed& imu, const Speed& root, double offset, std::size_t stride) {
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < imu.t.size(); i += stride) {
    const double x = imu.w[i], y = at(root, imu.t[i] + offset);
    sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y;
    ++n;
  }
  const double vx = sxx - sx * sx / double(n), vy = syy - sy * sy / double(n);
  if (!(vx > 0) || !(vy > 0)) return 0.0;
  return (sxy - sx * sy / double(n)) / std::sqrt(vx * vy);
}

}  // namespace

RootSync sync_root(const RootTrack& root, const RootTrack& imu, const std::string& take) {
  const Speed a = angular_speed(imu), b = angular_speed(root);
  const auto fail = [&](const std::string& what) {
    throw InputError(root.source, "time",
                     "--root-sync auto for take '" + take + "': " + what +
                         "; give the offset with --root-offset S");
  };
  if (a.t.size() < 10 || b.t.size() < 10) fail("too few tracked samples to correlate");
  double peak = 0;
  for (double w : a.w) peak = std::max(peak, w);
  if (peak < 0.2) fail("the glove's IMU hardly turns (peak 0.2 rad/s): no wrist motion to sync on");

  // Offsets that keep the take inside the root's span.
  const double lo = b.t.front() - a.t.front(), hi = b.t.back() - a.t.back();
  if (!(hi >= lo)) fail("the root file is shorter than the take");
  const double step = 1.0 / measure_rate(a.t).median_hz;  // ≥ 10 increasing times
  // Coarse: every 20 ms on every k-th sample; then fine around the best, to a quarter step.
  const double coarse = std::max(0.02, step);
  const std::size_t stride = std::max<std::size_t>(1, std::size_t(0.02 / step));
  std::vector<std::pair<double, double>> scores;  // (offset, r)
  for (double o = lo; o <= hi + 1e-12; o += coarse)
    scores.emplace_back(o, correlation(a, b, o, stride));
  const auto best =
      std::max_element(scores.begin(), scores.end(),
                       [](const auto& x, const auto& y) { return x.second < y.second; });
  RootSync sync;
  sync.offset_s = best->first;
  double r_best = best->second;
  for (double o = std::max(lo, best->first - coarse); o <= std::min(hi, best->first + coarse);
       o += step / 4) {
    const double r = correlation(a, b, o, 1);
    if (r > r_best) r_best = r, sync.offset_s = o;
  }
  sync.correlation = correlation(a, b, sync.offset_s, 1);
  for (const auto& [o, r] : scores) {
    if (std::abs(o - sync.offset_s) >= kSeparationS && r > sync.runner_up)
      sync.runner_up = r, sync.runner_up_offset_s = o;
  }
  std::ostringstream s;
  s << std::setprecision(3) << "best offset " << sync.offset_s << " s correlates "
    << sync.correlation;
  if (sync.correlation < kMinCorrelation)
    fail(s.str() + ", below " + std::to_string(kMinCorrelation).substr(0, 3));
  if (sync.correlation - sync.runner_up < kMinMargin) {
    s << ", but " << sync.runner_up_offset_s << " s correlates " << sync.runner_up
      << " too (ambiguous)";
    fail(s.str());
  }
  return sync;
}

}  // namespace glovebake
