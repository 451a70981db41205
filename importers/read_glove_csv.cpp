#include "importers/read_glove_csv.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include "core/errors.h"
#include "importers/text_cells.h"

namespace glovebake {
namespace {

std::string line_place(std::size_t line, std::string_view column = {}) {
  std::string place = "line " + std::to_string(line);
  if (!column.empty()) place += ", column '" + std::string(column) + "'";
  return place;
}

}  // namespace

GloveTake read_glove_csv(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(source, "", "cannot open glove CSV");

  std::string line;
  std::size_t line_number = 0;
  std::vector<std::string> header;
  while (text::read_line(in, line)) {
    ++line_number;
    if (text::trim(line).empty() || line.front() == '#') continue;
    if (line.find('\0') != std::string::npos) {
      throw InputError(source, line_place(line_number), "binary data, not a CSV text file");
    }
    for (std::string_view cell : text::split(line, ',')) header.emplace_back(cell);
    break;
  }
  if (header.empty()) throw InputError(source, "line 1", "empty file: expected a header 'time,<sensor>,...'");

  int time_column = -1;
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (header[c].empty()) {
      throw InputError(source, line_place(line_number), "column " + std::to_string(c + 1) + " has no name");
    }
    if (std::find(header.begin(), header.begin() + c, header[c]) != header.begin() + c) {
      throw InputError(source, line_place(line_number), "column '" + header[c] + "' appears twice");
    }
    if (header[c] == "time") time_column = static_cast<int>(c);
  }
  if (time_column < 0) {
    throw InputError(source, line_place(line_number), "header has no 'time' column (seconds)");
  }

  GloveTake take;
  take.name = path.stem().string();
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (static_cast<int>(c) != time_column) take.sensors.push_back(header[c]);
  }
  // Rows are read frame-major, then transposed into one column per sensor.
  std::vector<double> rows;
  const std::size_t sensor_count = take.sensors.size();
  while (text::read_line(in, line)) {
    ++line_number;
    if (text::trim(line).empty() || line.front() == '#') continue;
    auto cells = text::split(line, ',');
    if (cells.size() != header.size()) {
      throw InputError(source, line_place(line_number),
                       "expected " + std::to_string(header.size()) + " cells, found " +
                           std::to_string(cells.size()));
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const bool is_time = static_cast<int>(c) == time_column;
      std::string_view cell = cells[c];
      double value = std::numeric_limits<double>::quiet_NaN();
      if (!is_time && (cell.empty() || text::is_nan_text(cell))) {
        // dropout
      } else if (auto parsed = text::parse_finite(cell)) {
        value = *parsed;
      } else {
        throw InputError(source, line_place(line_number, header[c]),
                         text::number_problem(cell, is_time ? "time" : "value"));
      }
      if (is_time) {
        if (!take.times_s.empty() && value < take.times_s.back()) {
          throw InputError(source, line_place(line_number, "time"),
                           "time " + text::format_exact(value) + " s goes back (previous " +
                               text::format_exact(take.times_s.back()) + " s)");
        }
        take.times_s.push_back(value);
      } else {
        rows.push_back(value);
      }
    }
  }
  if (take.times_s.empty()) throw InputError(source, line_place(line_number), "no samples after the header");

  const std::size_t frames = take.times_s.size();
  take.values.resize(frames * sensor_count);
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t s = 0; s < sensor_count; ++s) take.values[s * frames + f] = rows[f * sensor_count + s];
  }
  return take;
}

GloveTake select_sensors(const GloveTake& take, std::span<const std::string> sensors,
                         const std::string& source) {
  GloveTake out;
  out.name = take.name;
  out.times_s = take.times_s;
  out.sensors.assign(sensors.begin(), sensors.end());
  out.values.reserve(sensors.size() * take.frame_count());
  std::vector<std::string> missing;
  for (const std::string& name : sensors) {
    auto it = std::find(take.sensors.begin(), take.sensors.end(), name);
    if (it == take.sensors.end()) {
      missing.push_back(name);
      continue;
    }
    auto column = take.channel(static_cast<std::size_t>(it - take.sensors.begin()));
    out.values.insert(out.values.end(), column.begin(), column.end());
  }
  if (!missing.empty()) {
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    throw InputError(source, "header", "missing sensor column" + std::string(missing.size() > 1 ? "s " : " ") + list);
  }
  return out;
}

std::vector<double> hold_vector(const GloveTake& take, std::optional<std::pair<double, double>> window,
                                const std::string& source) {
  std::vector<double> result(take.sensor_count());
  std::vector<double> samples;
  for (std::size_t s = 0; s < take.sensor_count(); ++s) {
    samples.clear();
    auto column = take.channel(s);
    for (std::size_t f = 0; f < take.frame_count(); ++f) {
      const double t = take.times_s[f];
      if (window && (t < window->first || t > window->second)) continue;
      if (!std::isnan(column[f])) samples.push_back(column[f]);
    }
    if (samples.empty()) {
      std::string where = window ? "in the window [" + text::format_exact(window->first) + ", " +
                                       text::format_exact(window->second) + "] s"
                                 : "in the file";
      throw InputError(source, "column '" + take.sensors[s] + "'", "no sample " + where);
    }
    // Median: robust to the odd glitch during a hold.
    const std::size_t mid = samples.size() / 2;
    std::nth_element(samples.begin(), samples.begin() + mid, samples.end());
    double median = samples[mid];
    if (samples.size() % 2 == 0) {
      median = 0.5 * (median + *std::max_element(samples.begin(), samples.begin() + mid));
    }
    result[s] = median;
  }
  return result;
}

}  // namespace glovebake
