#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

#include "core/errors.h"
#include "core/input_file.h"
#include "core/markers.h"
#include "importers/read_markers.h"
#include "importers/text_cells.h"

// CSV `time,<M>_x,<M>_y,<M>_z,...`, one row per frame, optionally preceded by `# units: m|cm|mm`.
// No quoting: labels are plain names, cells are numbers or empty. Spaces and tabs around cells
// (trailing tabs included) are trimmed; "# units:" with no unit is millimetres, with a warning.

namespace glovebake {
namespace {

struct Reader {
  std::string source;

  [[noreturn]] void fail(std::size_t line, std::string detail) const {
    throw InputError(source, "line " + std::to_string(line), std::move(detail));
  }
  [[noreturn]] void fail(std::size_t line, std::size_t column, std::string detail) const {
    throw InputError(source, "line " + std::to_string(line) + ", column " + std::to_string(column),
                     std::move(detail));
  }
  // A warning's text, in the form of InputError::what(): "file:line 1: detail".
  std::string warning(std::size_t line, const std::string& detail) const {
    return source + ":line " + std::to_string(line) + ": " + detail;
  }
};

using text::lowercase;

// The whole cell must be a finite decimal number.
double parse_number(const Reader& reader, std::size_t line, std::size_t column,
                    std::string_view cell, const char* what) {
  const auto value = text::parse_finite(cell);
  if (!value) reader.fail(line, column, text::number_problem(cell, what));
  return *value;
}

}  // namespace

MarkerData read_marker_csv(const std::filesystem::path& path) {
  Reader reader{path.string()};
  check_input_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(reader.source, "", "cannot open file");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(reader.source, "", "read failed");

  std::vector<std::string_view> lines;
  {
    std::string_view rest(text);
    while (!rest.empty()) {
      std::size_t nl = rest.find('\n');
      lines.push_back(rest.substr(0, nl));
      if (nl == std::string_view::npos) break;
      rest.remove_prefix(nl + 1);
    }
  }
  // Trailing blank lines are an editor's doing; blank lines in between are not allowed.
  while (!lines.empty() && text::trim(lines.back()).empty()) lines.pop_back();

  MarkerData data;
  double scale = 1.0;
  std::size_t line = 1;
  if (!lines.empty() && text::trim(lines[0]).starts_with('#')) {
    std::string_view comment = text::trim(text::trim(lines[0]).substr(1));
    const std::string_view key = "units:";
    if (lowercase(comment.substr(0, key.size())) != key) {
      reader.fail(1, "expected \"# units: m|cm|mm\", found " + text::shown(lines[0]));
    }
    data.source_units = std::string(text::trim(comment.substr(key.size())));
    if (data.source_units.empty()) {
      data.source_units = "mm";
      data.warnings.push_back(reader.warning(1, "no unit after \"# units:\"; millimetres assumed"));
    }
    scale = millimetres_per(data.source_units);
    if (scale == 0)
      reader.fail(1, "unknown unit " + text::shown(data.source_units) + " (expected m, cm or mm)");
    line = 2;
  }

  // Header: time, then complete x/y/z triples per marker.
  if (line > lines.size()) reader.fail(line, "no header row (expected time,<M>_x,<M>_y,<M>_z,...)");
  const std::vector<std::string_view> header = text::split(lines[line - 1], ',');
  if (header[0] != "time") {
    reader.fail(line, 1, "first column must be \"time\", found " + text::shown(header[0]));
  }
  if (header.size() < 4 || (header.size() - 1) % 3 != 0) {
    reader.fail(line, "expected time and complete <M>_x,<M>_y,<M>_z triples, found " +
                          std::to_string(header.size()) + " columns");
  }
  std::unordered_set<std::string_view> seen;
  for (std::size_t col = 1; col < header.size(); col += 3) {
    std::string_view label;
    for (std::size_t k = 0; k < 3; ++k) {
      const std::string_view name = header[col + k];
      const std::string suffix = std::string("_") + "xyz"[k];
      if (name.size() <= suffix.size() || !name.ends_with(suffix) ||
          (k > 0 && name.substr(0, name.size() - 2) != label)) {
        reader.fail(line, col + k + 1,
                    "expected " + (k == 0 ? std::string("<marker>") : std::string(label)) + suffix +
                        ", found " + text::shown(name));
      }
      if (k == 0) label = name.substr(0, name.size() - 2);
    }
    if (!seen.insert(label).second)
      reader.fail(line, col + 1, "duplicate marker " + text::shown(label));
    data.labels.emplace_back(label);
  }
  const std::size_t markers = data.labels.size();
  ++line;

  if (line > lines.size()) reader.fail(line, "no data rows");
  // A row holds header.size() cells, so at least header.size() bytes (its commas and newline):
  // the reservation is made only when the rows can be there, so it stays proportional to the
  // file; a shorter file fails on its rows below.
  const std::size_t frames = lines.size() - line + 1;
  if (frames <= text.size() / header.size()) {
    data.times_s.reserve(frames);
    data.positions_mm.reserve(frames * markers);
  }
  for (; line <= lines.size(); ++line) {
    const std::vector<std::string_view> cells = text::split(lines[line - 1], ',');
    if (cells.size() != header.size()) {
      reader.fail(line, "expected " + std::to_string(header.size()) + " cells, found " +
                            std::to_string(cells.size()));
    }
    const double time_s = parse_number(reader, line, 1, cells[0], "time");
    if (!data.times_s.empty() && !(time_s > data.times_s.back())) {
      reader.fail(line, 1, "time does not increase");
    }
    data.times_s.push_back(time_s);
    for (std::size_t m = 0; m < markers; ++m) {
      const std::size_t col = 1 + 3 * m;
      const int empty = cells[col].empty() + cells[col + 1].empty() + cells[col + 2].empty();
      Eigen::Vector3d p = Eigen::Vector3d::Constant(kMissing);
      if (empty == 0) {
        for (int k = 0; k < 3; ++k) {
          p[k] = scale * parse_number(reader, line, col + k + 1, cells[col + k], "coordinate");
          if (!(std::fabs(p[k]) <= kMaxCoordinateMm)) {
            reader.fail(line, col + k + 1,
                        "coordinate " + std::string(cells[col + k]) + " " + kCoordinateTooLarge);
          }
        }
      } else if (empty != 3) {
        reader.fail(line, col + 1,
                    "marker " + text::shown(data.labels[m]) +
                        " has some coordinates empty and some present");
      }
      data.positions_mm.push_back(p);
    }
  }

  // Rate from the median step, robust to an occasional dropped frame.
  if (data.frame_count() > 1) {
    std::vector<double> steps(data.frame_count() - 1);
    for (std::size_t f = 1; f < data.frame_count(); ++f) {
      steps[f - 1] = data.times_s[f] - data.times_s[f - 1];
    }
    std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
    double median = steps[steps.size() / 2];
    if (steps.size() % 2 == 0) {
      median = 0.5 * (median + *std::max_element(steps.begin(), steps.begin() + steps.size() / 2));
    }
    data.rate_hz = 1.0 / median;
  }
  return data;
}

}  // namespace glovebake
