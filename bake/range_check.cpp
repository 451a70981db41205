#include "bake/range_check.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace glovebake {
namespace {

std::string counts(double value) {
  std::ostringstream out;
  out << std::setprecision(4) << value;
  return out.str();
}

std::string percent_text(double percent) {
  if (!std::isfinite(percent)) return "the examples all have one value";
  std::ostringstream out;
  out << std::fixed << std::setprecision(percent < 10 ? 1 : 0) << percent << " %";
  return out.str();
}

std::vector<bool> driving_sensors(const HandModel& model) {
  std::vector<bool> driving(model.rig.sensors.size(), false);
  for (const Segment& s : model.rig.segments) {
    if (s.sensor >= 0) driving[std::size_t(s.sensor)] = true;
  }
  return driving;
}

}  // namespace

double SensorExcess::percent() const {
  const double excess = std::max(below, above);
  return span > 0 ? 100.0 * excess / span : std::numeric_limits<double>::infinity();
}

std::vector<SensorExcess> outside_examples(const HandModel& model, const GloveTake& take) {
  std::vector<SensorExcess> out;
  const std::vector<bool> driving = driving_sensors(model);
  for (std::size_t s = 0; s < driving.size(); ++s) {
    if (!driving[s]) continue;
    const SensorRange& range = model.sensor_ranges[s];
    SensorExcess e;
    e.sensor = s;
    e.span = range.max - range.min;
    e.min = std::numeric_limits<double>::infinity();
    e.max = -e.min;
    for (const double v : take.channel(s)) {
      if (std::isnan(v)) continue;
      e.min = std::min(e.min, v);
      e.max = std::max(e.max, v);
      if (v < range.min || v > range.max) ++e.frames;
    }
    if (e.frames == 0) continue;
    e.below = std::max(0.0, range.min - e.min);
    e.above = std::max(0.0, e.max - range.max);
    out.push_back(e);
  }
  std::stable_sort(out.begin(), out.end(), [](const SensorExcess& a, const SensorExcess& b) {
    return a.percent() > b.percent();
  });
  return out;
}

std::string excess_text(const HandModel& model, const SensorExcess& e) {
  const SensorRange& range = model.sensor_ranges[e.sensor];
  std::string text;
  if (e.below > 0) text = counts(e.below) + " counts below";
  if (e.above > 0) text += (text.empty() ? "" : " and ") + counts(e.above) + " counts above";
  const double percent = e.percent();
  text += " (" + percent_text(percent) + (std::isfinite(percent) ? " of" : ",") +
          " the examples' span " + counts(range.min) + ".." + counts(range.max) + ")";
  return text;
}

void describe_outside(const HandModel& model, const GloveTake& take, const std::string& name,
                      std::vector<std::string>& notes, std::vector<std::string>& warnings) {
  const std::vector<SensorExcess> outside = outside_examples(model, take);
  if (outside.empty()) return;
  std::size_t frames = 0;  // frames with any driving sensor outside
  for (std::size_t f = 0; f < take.frame_count(); ++f) {
    for (const SensorExcess& e : outside) {
      const double v = take.at(f, e.sensor);
      const SensorRange& r = model.sensor_ranges[e.sensor];
      if (v < r.min || v > r.max) {
        ++frames;
        break;
      }
    }
  }
  const double worst = outside.front().percent();
  const bool slight = worst <= kSlightPercent;
  const std::string how = model.extrapolation == Extrapolation::clamp ? "clamped" : "extrapolated";
  std::ostringstream line;
  line << name << ": "
       << (slight                ? "slightly"
           : worst > kFarPercent ? "far"
                                 : "")
       << (slight || worst > kFarPercent ? " " : "") << "outside the examples' range in " << frames
       << " of " << take.frame_count() << " frames (" << how << "), " << outside.size()
       << (outside.size() == 1 ? " sensor: " : " sensors: ");
  constexpr std::size_t kShown = 4;
  for (std::size_t i = 0; i < outside.size() && i < kShown; ++i) {
    const SensorExcess& e = outside[i];
    line << (i ? "; " : "") << model.rig.sensors[e.sensor] << " " << counts(e.min) << ".."
         << counts(e.max) << ", " << excess_text(model, e) << " in " << e.frames
         << (e.frames == 1 ? " frame" : " frames");
  }
  if (outside.size() > kShown) line << "; and " << outside.size() - kShown << " more";
  if (worst > kFarPercent) {
    line << " — is the glove scaled or zeroed otherwise than when the examples were recorded "
            "(or re-zeroed on a window without the example's pose)?";
  }
  (slight ? notes : warnings).push_back(line.str());
}

std::optional<std::string> rezero_warning(const HandModel& model, std::span<const double> offsets,
                                          const std::string& reference, const std::string& name) {
  const std::vector<bool> driving = driving_sensors(model);
  std::ostringstream list;
  std::size_t large = 0;
  for (std::size_t s = 0; s < offsets.size() && s < driving.size(); ++s) {
    const SensorRange& r = model.sensor_ranges[s];
    const double span = r.max - r.min;
    if (!driving[s] || !(std::abs(offsets[s]) > kRezeroPercent / 100.0 * span)) continue;
    list << (large++ ? ", " : "") << model.rig.sensors[s] << " " << std::showpos
         << counts(offsets[s]) << std::noshowpos << " ("
         << percent_text(span > 0 ? 100.0 * std::abs(offsets[s]) / span
                                  : std::numeric_limits<double>::infinity())
         << ")";
  }
  if (large == 0) return std::nullopt;
  return name + ": the re-zero moved " + std::to_string(large) +
         (large == 1 ? " sensor" : " sensors") + " by more than " + counts(kRezeroPercent) +
         " % of the examples' span (counts, % of the span): " + list.str() +
         "; does the --rezero window hold the pose of example '" + reference + "'?";
}

}  // namespace glovebake
