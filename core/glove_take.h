#pragma once
// Glove samples: raw sensor values over time.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace glovebake {

/// The largest glove value posing accepts, in raw units of any glove (8-bit counts, degrees,
/// 16-bit ADC values and their sums are far below). Beyond it a value is not a reading, and
/// extrapolating one could overflow a double (docs/method.md, "Edge cases").
inline constexpr double kMaxGloveMagnitude = 1e9;
/// What every check of it says after the value.
inline constexpr const char* kGloveValueTooLarge = "is beyond ±1e9: not a glove reading";

/// Structure of arrays: one contiguous column per sensor. NaN is a dropout.
struct GloveTake {
  std::string name;                  // usually the file stem
  std::vector<std::string> sensors;  // column names, in the order of `values` columns
  std::vector<double> times_s;       // non-decreasing (repeats allowed; animation resamples)
  std::vector<double> values;        // [sensor * frame_count() + frame], raw glove units

  std::size_t frame_count() const { return times_s.size(); }
  std::size_t sensor_count() const { return sensors.size(); }
  std::span<const double> channel(std::size_t sensor) const {
    return {values.data() + sensor * frame_count(), frame_count()};
  }
  std::span<double> channel(std::size_t sensor) {
    return {values.data() + sensor * frame_count(), frame_count()};
  }
  double at(std::size_t frame, std::size_t sensor) const {
    return values[sensor * frame_count() + frame];
  }
};

}  // namespace glovebake
