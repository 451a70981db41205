#include "animation/smooth.h"

#include <cassert>
#include <cmath>
#include <numbers>

namespace glovebake {
namespace {

double alpha(double cutoff_hz, double rate_hz) {
  return 1.0 / (1.0 + rate_hz / (2.0 * std::numbers::pi * cutoff_hz));
}

}  // namespace

GloveTake smooth(const GloveTake& take, double fps, const OneEuroOptions& options) {
  assert(fps > 0 && options.min_cutoff_hz > 0 && options.beta >= 0 && options.d_cutoff_hz > 0);
  GloveTake out = take;
  const double alpha_d = alpha(options.d_cutoff_hz, fps);
  for (std::size_t s = 0; s < take.sensor_count(); ++s) {
    const auto x = take.channel(s);
    const auto y = out.channel(s);
    bool started = false;
    double dy = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (std::isnan(x[i])) {
        started = false;
        continue;  // y[i] is the NaN copied from the input
      }
      if (!started) {
        y[i] = x[i];
        dy = 0.0;
        started = true;
        continue;
      }
      dy += alpha_d * ((x[i] - x[i - 1]) * fps - dy);
      const double a = alpha(options.min_cutoff_hz + options.beta * std::abs(dy), fps);
      y[i] = y[i - 1] + a * (x[i] - y[i - 1]);
    }
  }
  return out;
}

}  // namespace glovebake
