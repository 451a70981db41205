#include "bake/prepare_take.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <sstream>

#include "bake/range_check.h"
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

// Per rig sensor, the first segment whose completion reads it (driving, or coupled in the
// model's chosen completion); -1 for none.
std::vector<int> sensor_readers(const HandModel& model) {
  std::vector<int> reader(model.rig.sensors.size(), -1);
  const auto mark = [&](int sensor, std::size_t segment) {
    if (sensor >= 0 && std::size_t(sensor) < reader.size() && reader[std::size_t(sensor)] < 0)
      reader[std::size_t(sensor)] = int(segment);
  };
  for (std::size_t n = 0; n < model.rig.segments.size(); ++n) mark(model.rig.segments[n].sensor, n);
  for (std::size_t n = 0; n < model.completion.segments.size(); ++n) {
    const SegmentModel& segment = model.completion.segments[n];
    if (const CoupledModel* coupled = segment.coupled()) {
      for (int j = 0; j < coupled->inputs; ++j) mark(coupled->sensor[j], n);
    }
  }
  return reader;
}

// The key rate and where it came from, with the steps' jitter.
std::string rate_note(const std::string& name, const ProcessedTake& take, bool given) {
  const TakeRate& rate = take.rate;
  std::ostringstream line;
  line << std::setprecision(6) << name << ": key rate " << take.fps << " Hz ("
       << (given ? "--fps; the take's own: " : "");
  if (rate.median_hz > 0) {
    line << "median step " << 1e3 / rate.median_hz << " ms = " << rate.median_hz << " Hz";
    if (rate.snapped && std::abs(rate.median_hz - rate.rate_hz) > 1e-9 * rate.rate_hz) {
      line << ", snapped to " << rate.rate_hz << " Hz";
    } else if (!rate.snapped) {
      line << ", no common rate within 0.1 %: " << rate.rate_hz << " Hz";
    }
    // Jitter to 0.1 µs: a float clock's 1e-13 ms is none.
    line << std::setprecision(3) << "; step jitter " << std::round(rate.jitter_ms * 1e4) / 1e4
         << " ms rms, longest step " << rate.max_step_ms << " ms)";
  } else {
    line << "no rate)";
  }
  return line.str();
}

}  // namespace

GloveTake read_take_for(const HandModel& model, const std::string& path, unsigned threads) {
  return read_take_for(model, path, TakeReading{}, nullptr, threads);
}

GloveTake read_take_for(const HandModel& model, const std::string& path, const TakeReading& reading,
                        TakeColumns* found, unsigned threads) {
  GloveCsvOptions options;
  options.columns = reading.columns;
  options.time_unit = reading.time_unit;
  options.threads = threads;
  TakeColumns columns;
  check_input_file(path);  // "is a directory", before the reader opens it
  GloveTake take = read_glove_csv(path, options, &columns.form);

  // Sensors without a column: an error when a segment reads them, else filled and named.
  const std::vector<int> reader = sensor_readers(model);
  std::string needed, unused;
  for (std::size_t s = 0; s < model.rig.sensors.size(); ++s) {
    const std::string& sensor = model.rig.sensors[s];
    if (std::find(take.sensors.begin(), take.sensors.end(), sensor) != take.sensors.end()) continue;
    if (reader[s] < 0) {
      columns.absent.push_back(s);
      unused += (unused.empty() ? "'" : ", '") + sensor + "'";
      continue;
    }
    const Segment& segment = model.rig.segments[std::size_t(reader[s])];
    needed += (needed.empty() ? "'" : ", '") + sensor + "' (" +
              (segment.sensor == int(s) ? "drives" : "coupled in") + " segment '" + segment.name +
              "')";
    for (const auto& [theirs, ours] : reading.columns.columns) {
      if (ours == sensor) needed += " — " + reading.columns.source + " maps '" + theirs + "' to it";
    }
  }
  if (!needed.empty()) {
    std::string columns_text;
    for (std::size_t c = 0; c < take.sensors.size() && c < 8; ++c)
      columns_text += (c ? ", '" : "'") + take.sensors[c] + "'";
    if (take.sensors.size() > 8) columns_text += ", ...";
    throw InputError(path, "line " + std::to_string(columns.form.header_line),
                     "no column for sensor " + needed + "; the file's sensor columns are " +
                         (columns_text.empty() ? "none" : columns_text) +
                         " (map the glove's names to the rig's with --columns FILE.json)");
  }
  for (std::size_t s : columns.absent) {
    take.sensors.push_back(model.rig.sensors[s]);
    take.values.insert(take.values.end(), take.frame_count(), 0.0);
  }
  if (!columns.absent.empty()) {
    columns.notes.push_back(std::filesystem::path(path).stem().string() + ": no column for sensor" +
                            (columns.absent.size() > 1 ? "s " : " ") + unused +
                            ", which no segment of the model reads (method " +
                            std::string(method_name(model.method)) + "); left out");
  }
  take = select_sensors(std::move(take), model.rig.sensors, path);
  take.name = std::filesystem::path(path).stem().string();
  if (found) *found = std::move(columns);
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
        total += Eigen::AngleAxisd(table.examples[k].motion.rotation).angle();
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
                          const std::optional<std::string>& rezero_example, unsigned threads,
                          const TakeReading& reading) {
  PreparedTake out;
  std::vector<double> reference;
  std::string reference_name;
  if (stream.rezero) reference = rezero_reference(model, rezero_example, reference_name);
  TakeColumns columns;
  GloveTake take = read_take_for(model, path, reading, &columns, threads);
  out.name = take.name;
  out.form = columns.form;
  take.name = path;  // errors name the file
  out.take = process_take(std::move(take), stream, reference);
  for (std::size_t s : columns.absent) out.take.report.sensors[s].issues.clear();  // all 0
  out.notes.push_back(rate_note(out.name, out.take, stream.fps > 0));
  out.notes.insert(out.notes.end(), columns.notes.begin(), columns.notes.end());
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
    if (auto warning = rezero_warning(model, out.take.rezero_offsets, reference_name, out.name))
      out.warnings.push_back(*warning);
  }
  describe_outside(model, out.take.uniform, out.name, out.notes, out.warnings);
  return out;
}

PreparedTake prepare_postures(const HandModel& model, const std::string& path,
                              const TakeReading& reading) {
  PreparedTake out;
  TakeColumns columns;
  GloveTake take = read_take_for(model, path, reading, &columns);
  out.name = take.name;
  out.form = columns.form;
  const std::vector<int> reader = sensor_readers(model);
  for (std::size_t s = 0; s < reader.size(); ++s) {
    if (reader[s] < 0) continue;
    const auto column = take.channel(s);
    for (std::size_t f = 0; f < column.size(); ++f) {
      if (std::isnan(column[f])) {
        throw InputError(path,
                         "row " + std::to_string(f) + ", sensor '" + model.rig.sensors[s] + "'",
                         "a dropout (empty or NaN) in a sensor segment '" +
                             model.rig.segments[std::size_t(reader[s])].name +
                             "' reads; --as-postures takes every row as written, without repair");
      }
    }
  }
  out.take.rate = measure_rate(take.times_s);
  out.take.fps = out.take.rate.rate_hz > 0 ? out.take.rate.rate_hz : 1.0;
  out.take.report.take = out.name;
  for (const std::string& s : take.sensors) out.take.report.sensors.push_back({s, {}});
  out.notes.push_back(out.name + ": " + std::to_string(take.frame_count()) +
                      " postures, one per row as written (no repair, resampling or filtering)");
  out.notes.insert(out.notes.end(), columns.notes.begin(), columns.notes.end());
  take.name = out.name;
  out.take.uniform = std::move(take);
  describe_outside(model, out.take.uniform, out.name, out.notes, out.warnings);
  return out;
}

}  // namespace glovebake
