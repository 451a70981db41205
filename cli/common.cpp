#include "cli/common.h"

#include "importers/read_glove_csv.h"

namespace glovebake::cli {

CompletionMethod parse_method_option(const std::optional<std::string>& text,
                                     CompletionMethod fallback) {
  if (!text) return fallback;
  auto method = parse_completion_method(*text);
  if (!method)
    throw UsageError("unknown --method '" + *text +
                     "' (auto, coupled, kinematic, linear, idw1, idw2)");
  return *method;
}

GloveTake read_take_for(const HandModel& model, const std::string& path, unsigned threads) {
  GloveTake take = select_sensors(read_glove_csv(path, threads), model.rig.sensors, path);
  take.name = std::filesystem::path(path).stem().string();
  return take;
}

std::size_t count_out_of_range(const HandModel& model, const GloveTake& take) {
  std::size_t count = 0;
  for (std::size_t f = 0; f < take.frame_count(); ++f) {
    for (const Segment& s : model.rig.segments) {
      if (s.sensor < 0) continue;
      const double v = take.at(f, s.sensor);
      const SensorRange& r = model.sensor_ranges[s.sensor];
      if (v < r.min || v > r.max) {
        ++count;
        break;
      }
    }
  }
  return count;
}

}  // namespace glovebake::cli
