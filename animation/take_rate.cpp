#include "animation/take_rate.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace glovebake {

double snap_rate_hz(double measured_hz, bool* snapped) {
  if (snapped) *snapped = false;
  if (!(measured_hz > 0) || !std::isfinite(measured_hz)) return 0.0;
  // A median step is one difference of two written time stamps: rounding them (5 decimals at
  // 90 Hz give steps of 0.01111 and 0.01112 s) or a float clock moves it off the glove's
  // setting by far less than 0.1 %, while the common rates are at least 4 % apart.
  for (const double common : kCommonRatesHz) {
    if (std::abs(measured_hz - common) <= 1e-3 * common) {
      if (snapped) *snapped = true;
      return common;
    }
  }
  const double digits = std::floor(std::log10(measured_hz)) + 1;  // before the decimal point
  const double scale = std::pow(10.0, 4 - digits);
  return std::round(measured_hz * scale) / scale;
}

TakeRate measure_rate(std::span<const double> times_s) {
  TakeRate rate;
  std::vector<double> steps;
  for (std::size_t f = 1; f < times_s.size(); ++f) {
    const double step = times_s[f] - times_s[f - 1];
    if (step > 0) steps.push_back(step);
  }
  if (steps.empty()) return rate;
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  rate.median_hz = 1.0 / sorted[sorted.size() / 2];
  rate.rate_hz = snap_rate_hz(rate.median_hz, &rate.snapped);
  const double period = 1.0 / rate.rate_hz;
  double sum = 0.0;
  for (const double step : steps) {
    sum += (step - period) * (step - period);
    rate.max_step_ms = std::max(rate.max_step_ms, 1e3 * step);
  }
  rate.jitter_ms = 1e3 * std::sqrt(sum / double(steps.size()));
  return rate;
}

}  // namespace glovebake
