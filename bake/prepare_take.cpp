#include "bake/prepare_take.h"

#include <Eigen/Geometry>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <sstream>

#include "core/errors.h"
#include "core/input_file.h"
#include "importers/read_glove_csv.h"

namespace glovebake {
namespace {

std::string seconds_text(double s) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << s;
  return out.str();
}

// What repair found, one line per sensor and kind, with up to three time ranges.
void describe(const StreamReport& report, const std::string& take, std::vector<std::string>& notes,
              std::vector<std::string>& warnings) {
  for (const SensorReport& sensor : report.sensors) {
    for (std::size_t i = 0; i < sensor.issues.size();) {
      const StreamIssueKind kind = sensor.issues[i].kind;
      std::size_t end = i;
      std::size_t samples = 0;
      while (end < sensor.issues.size() && sensor.issues[end].kind == kind)
        samples += sensor.issues[end++].count;
      std::ostringstream line;
      line << take << ": sensor '" << sensor.sensor << "': " << issue_name(kind) << " ×"
           << (end - i) << " (" << samples << (samples == 1 ? " sample" : " samples") << ") at ";
      for (std::size_t j = i; j < end && j < i + 3; ++j) {
        const StreamIssue& issue = sensor.issues[j];
        line << (j > i ? ", " : "") << seconds_text(issue.t0_s);
        if (issue.t1_s > issue.t0_s) line << "–" << seconds_text(issue.t1_s);
        line << " s";
      }
      if (end - i > 3) line << ", …";
      const bool repaired =
          kind == StreamIssueKind::dropout_filled || kind == StreamIssueKind::spike;
      (repaired ? notes : warnings).push_back(line.str());
      i = end;
    }
  }
}

}  // namespace

GloveTake read_take_for(const HandModel& model, const std::string& path, unsigned threads) {
  check_input_file(path);  // "is a directory", before the reader opens it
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

std::vector<double> rezero_reference(const HandModel& model,
                                     const std::optional<std::string>& example,
                                     std::string& chosen) {
  const std::vector<ExampleTransform>& first = model.tables.at(0).examples;
  std::size_t pick = first.size();
  if (example) {
    for (std::size_t k = 0; k < first.size(); ++k) {
      if (first[k].name == *example) pick = k;
    }
    if (pick == first.size())
      throw SettingsError("--rezero-example: the model has no example '" + *example + "'");
  } else {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < first.size(); ++k) {
      double total = 0.0;
      for (const SegmentExamples& table : model.tables)
        total += Eigen::AngleAxisd(table.examples[k].q).angle();
      if (total < best) best = total, pick = k;
    }
  }
  chosen = first.at(pick).name;
  std::vector<double> phi(model.rig.sensors.size(), std::numeric_limits<double>::quiet_NaN());
  for (const SegmentExamples& table : model.tables) {
    if (table.sensor >= 0) phi[std::size_t(table.sensor)] = table.examples[pick].phi;
  }
  return phi;
}

PreparedTake prepare_take(const HandModel& model, const std::string& path,
                          const StreamOptions& stream,
                          const std::optional<std::string>& rezero_example, unsigned threads) {
  PreparedTake out;
  std::vector<double> reference;
  std::string reference_name;
  if (stream.rezero) reference = rezero_reference(model, rezero_example, reference_name);
  GloveTake take = read_take_for(model, path, threads);
  out.name = take.name;
  take.name = path;  // errors name the file
  out.take = process_take(std::move(take), stream, reference);
  describe(out.take.report, out.name, out.notes, out.warnings);
  if (!out.take.rezero_offsets.empty()) {
    std::ostringstream line;
    line << out.name << ": re-zeroed to example '" << reference_name << "', offsets (counts)";
    for (std::size_t s = 0; s < out.take.rezero_offsets.size(); ++s) {
      if (out.take.rezero_offsets[s] != 0.0) {
        line << " " << model.rig.sensors[s] << " " << std::showpos << std::setprecision(3)
             << out.take.rezero_offsets[s] << std::noshowpos;
      }
    }
    out.notes.push_back(line.str());
  }
  if (const std::size_t outside = count_out_of_range(model, out.take.uniform)) {
    out.warnings.push_back(
        out.name + ": " + std::to_string(outside) + " of " +
        std::to_string(out.take.uniform.frame_count()) +
        " frames have sensor values outside the examples' range (" +
        std::string(model.extrapolation == Extrapolation::clamp ? "clamped" : "extrapolated") +
        ")");
  }
  return out;
}

}  // namespace glovebake
