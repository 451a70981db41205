#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

#include "core/errors.h"
#include "core/input_file.h"
#include "core/markers.h"
#include "importers/read_markers.h"
#include "importers/text_cells.h"

// OpenSim TRC as written by OpenSim's TRCFileAdapter, Mokka, Cortex and MATLAB exporters:
//   1 PathFileType <tab> 4 <tab> (X/Y/Z) <tab> name
//   2 DataRate CameraRate NumFrames NumMarkers Units OrigDataRate OrigDataStartFrame OrigNumFrames
//   3 the values of line 2
//   4 Frame# Time label1 "" "" label2 "" "" ...
//   5 "" "" X1 Y1 Z1 X2 Y2 Z2 ...
//   (blank lines) then one row per frame: frame number, time (s), x y z per marker.
// Tabs only: OpenSim 4 stopped splitting on spaces (opensim-core PR #2187) and pads numbers
// with spaces ("       146"), so cells are trimmed instead. Trailing tabs are common.
// Liberal where real files are irregular, with a warning in MarkerData::warnings: no Units
// (millimetres), two trailing tabs on a row, Frame# with gaps (rows kept at their Time).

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
  // A warning's text, in the form of InputError::what(): "file:line 7: detail".
  std::string warning(std::size_t line, const std::string& detail) const {
    return source + ":line " + std::to_string(line) + ": " + detail;
  }
  std::string warning(std::size_t line, std::size_t column, const std::string& detail) const {
    return source + ":line " + std::to_string(line) + ", column " + std::to_string(column) + ": " +
           detail;
  }
};

// The whole cell must be a finite decimal number.
double parse_number(const Reader& reader, std::size_t line, std::size_t column,
                    std::string_view cell, const char* what) {
  const auto value = text::parse_finite(cell);
  if (!value) reader.fail(line, column, text::number_problem(cell, what));
  return *value;
}

long long parse_integer(const Reader& reader, std::size_t line, std::size_t column,
                        std::string_view cell, const char* what) {
  long long value = 0;
  auto [end, error] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  if (error != std::errc() || end != cell.data() + cell.size()) {
    reader.fail(line, column, std::string(what) + " " + text::shown(cell) + " is not an integer");
  }
  return value;
}

}  // namespace

MarkerData read_trc(const std::filesystem::path& path) {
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
  auto line_cells = [&](std::size_t number) {
    if (number > lines.size()) reader.fail(number, "file ends inside the TRC header");
    return text::split(lines[number - 1], '\t');
  };

  // Line 1: PathFileType.
  std::vector<std::string_view> cells = line_cells(1);
  if (cells[0] != "PathFileType") {
    reader.fail(1, 1, "not a TRC file: expected \"PathFileType\", found " + text::shown(cells[0]));
  }

  // Lines 2 and 3: header keys and their values, looked up by name.
  const std::vector<std::string_view> keys = line_cells(2);
  const std::vector<std::string_view> values = line_cells(3);
  if (keys.size() == 1 && keys[0].find(' ') != std::string_view::npos) {
    reader.fail(2, "header is not tab separated (TRC cells are separated by tabs)");
  }
  auto find_column = [&](std::string_view key) -> std::optional<std::size_t> {
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if (keys[i] == key) return i;
    }
    return std::nullopt;
  };
  auto find_key = [&](std::string_view key) -> std::size_t {
    const std::optional<std::size_t> i = find_column(key);
    if (!i) reader.fail(2, "header has no " + std::string(key));
    if (*i >= values.size() || values[*i].empty()) {
      reader.fail(3, *i + 1, "no value for " + std::string(key));
    }
    return *i;
  };
  const std::size_t rate_col = find_key("DataRate");
  const std::size_t frames_col = find_key("NumFrames");
  const std::size_t markers_col = find_key("NumMarkers");

  MarkerData data;
  data.rate_hz = parse_number(reader, 3, rate_col + 1, values[rate_col], "DataRate");
  if (data.rate_hz < 0.0) reader.fail(3, rate_col + 1, "DataRate is negative");
  const long long frame_total =
      parse_integer(reader, 3, frames_col + 1, values[frames_col], "NumFrames");
  const long long marker_total =
      parse_integer(reader, 3, markers_col + 1, values[markers_col], "NumMarkers");
  if (frame_total < 1) reader.fail(3, frames_col + 1, "NumFrames must be at least 1");
  if (marker_total < 1) reader.fail(3, markers_col + 1, "NumMarkers must be at least 1");
  // Both counts are refused from the file's real size before anything is allocated from them:
  // each of the NumFrames data rows holds Frame#, Time and 3 cells per marker, so it takes at
  // least 3 × NumMarkers + 1 bytes (its tabs and newline).
  if (static_cast<unsigned long long>(frame_total) > lines.size() ||
      static_cast<unsigned long long>(marker_total) > text.size() / 3 ||
      static_cast<std::size_t>(frame_total) >
          text.size() / (3 * static_cast<std::size_t>(marker_total) + 1)) {
    reader.fail(3, "NumFrames " + std::to_string(frame_total) + " / NumMarkers " +
                       std::to_string(marker_total) + " do not fit in the file (" +
                       std::to_string(text.size()) +
                       " bytes; each row takes at least 3 × NumMarkers + 1)");
  }
  const std::size_t markers = static_cast<std::size_t>(marker_total);
  const std::size_t frames = static_cast<std::size_t>(frame_total);
  // Units may be left out (some exporters drop the column or its value): millimetres, the unit
  // OpenSim and the other writers use, with a warning.
  const std::optional<std::size_t> units_col = find_column("Units");
  if (!units_col) {
    data.warnings.push_back(reader.warning(2, "header has no Units; millimetres assumed"));
  } else if (*units_col >= values.size() || values[*units_col].empty()) {
    data.warnings.push_back(
        reader.warning(3, *units_col + 1, "no value for Units; millimetres assumed"));
  } else {
    data.source_units = std::string(values[*units_col]);
  }
  const double scale = millimetres_per(data.source_units);
  if (scale == 0.0) {
    reader.fail(3, *units_col + 1,
                "unknown Units " + text::shown(data.source_units) + " (expected mm, cm or m)");
  }

  // Line 4: Frame#, Time, then each label followed by two empty cells.
  cells = line_cells(4);
  if (cells.size() < 2 || cells[0] != "Frame#" || cells[1] != "Time") {
    reader.fail(4, 1, "expected \"Frame#\" and \"Time\" to start the label row");
  }
  std::unordered_set<std::string_view> seen;
  for (std::size_t m = 0; m < markers; ++m) {
    const std::size_t col = 2 + 3 * m;
    if (col >= cells.size() || cells[col].empty()) {
      reader.fail(4, col + 1,
                  "NumMarkers is " + std::to_string(markers) + " but only " + std::to_string(m) +
                      " marker labels are present");
    }
    for (std::size_t k = 1; k <= 2; ++k) {
      if (col + k < cells.size() && !cells[col + k].empty()) {
        reader.fail(4, col + k + 1,
                    "expected an empty cell after label " + text::shown(cells[col]) + ", found " +
                        text::shown(cells[col + k]));
      }
    }
    if (!seen.insert(cells[col]).second) {
      reader.fail(4, col + 1, "duplicate marker label " + text::shown(cells[col]));
    }
    data.labels.emplace_back(cells[col]);
  }
  for (std::size_t col = 2 + 3 * markers; col < cells.size(); ++col) {
    if (!cells[col].empty()) {
      reader.fail(
          4, col + 1,
          "label " + text::shown(cells[col]) + " beyond NumMarkers " + std::to_string(markers));
    }
  }

  // Line 5: X1 Y1 Z1 ... for every marker.
  cells = line_cells(5);
  for (std::size_t m = 0; m < markers; ++m) {
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t col = 2 + 3 * m + k;
      const std::string expected = std::string(1, "XYZ"[k]) + std::to_string(m + 1);
      if (col >= cells.size() || cells[col] != expected) {
        reader.fail(5, col + 1,
                    "expected column name " + expected + ", found " +
                        (col < cells.size() ? text::shown(cells[col]) : "end of line"));
      }
    }
  }

  // Data rows. Some exporters (e.g. BTK's UpperLimbStatic.trc) append unlabelled trajectories
  // beyond NumMarkers: they are checked like the rest and dropped, having no name to use.
  std::size_t line = 6;
  while (line <= lines.size() && text::trim(lines[line - 1]).empty()) ++line;
  // frames × markers < the file size (checked above), so these stay proportional to it.
  data.times_s.reserve(frames);
  data.positions_mm.reserve(frames * markers);
  const std::size_t row_cells = 2 + 3 * markers;
  // Tolerated irregularities, reported once each with the first place and how often.
  std::size_t trailing_lines = 0, trailing_first = 0;
  std::size_t gaps = 0, gap_line = 0;
  long long gap_from = 0, gap_to = 0, previous_frame = 0;
  for (; line <= lines.size(); ++line) {
    if (text::trim(lines[line - 1]).empty()) {
      for (std::size_t rest = line; rest <= lines.size(); ++rest) {
        if (!text::trim(lines[rest - 1]).empty()) reader.fail(line, "blank line inside the data");
      }
      break;
    }
    cells = text::split(lines[line - 1], '\t');
    // Empty cells beyond the last whole triple are tabs at the end of the line: one is the usual
    // form (BTK, Mokka), two are dropped with a warning. Whole empty triples stay: they are
    // missing unlabelled trajectories.
    if (const std::size_t extra = (cells.size() - 2) % 3; cells.size() > row_cells && extra > 0 &&
                                                          cells.back().empty() &&
                                                          cells[cells.size() - extra].empty()) {
      cells.resize(cells.size() - extra);
      if (extra == 2 && trailing_lines++ == 0) trailing_first = line;
    }
    if (cells.size() < row_cells || (cells.size() - 2) % 3 != 0) {
      reader.fail(line, "expected " + std::to_string(row_cells) + " cells (Frame#, Time, " +
                            std::to_string(markers) + " × x y z), found " +
                            std::to_string(cells.size()));
    }
    if (data.frame_count() == frames) {
      reader.fail(line, "more data rows than NumFrames " + std::to_string(frames));
    }
    const long long frame_number = parse_integer(reader, line, 1, cells[0], "Frame#");
    if (data.times_s.empty()) {
      if (frame_number < std::numeric_limits<int>::min() ||
          frame_number > std::numeric_limits<int>::max()) {
        reader.fail(line, 1, "Frame# out of range");
      }
      data.first_frame = static_cast<int>(frame_number);
    } else if ((previous_frame == std::numeric_limits<long long>::max() ||
                frame_number != previous_frame + 1) &&
               gaps++ == 0) {
      gap_line = line, gap_from = previous_frame, gap_to = frame_number;
    }
    previous_frame = frame_number;
    const double time_s = parse_number(reader, line, 2, cells[1], "Time");
    if (!data.times_s.empty() && !(time_s > data.times_s.back())) {
      reader.fail(line, 2, "Time does not increase");
    }
    data.times_s.push_back(time_s);
    const std::size_t triples = (cells.size() - 2) / 3;
    for (std::size_t m = 0; m < triples; ++m) {
      const std::size_t col = 2 + 3 * m;
      Eigen::Vector3d p;
      int empty = 0;
      int nan = 0;
      for (int k = 0; k < 3; ++k) {
        empty += cells[col + k].empty();
        nan += text::is_nan_text(cells[col + k]);
      }
      // A missing marker is three empty cells (Mokka, BTK) or three NaN (OpenSim, pose2sim).
      if (empty == 3 || nan == 3) {
        p = Eigen::Vector3d::Constant(kMissing);
      } else if (empty + nan > 0) {
        reader.fail(
            line, col + 1,
            "marker " + std::to_string(m + 1) + " has some coordinates missing and some present");
      } else {
        for (int k = 0; k < 3; ++k) {
          p[k] = scale * parse_number(reader, line, col + k + 1, cells[col + k], "coordinate");
          if (!(std::fabs(p[k]) <= kMaxCoordinateMm)) {
            reader.fail(line, col + k + 1,
                        "coordinate " + std::string(cells[col + k]) + " " + kCoordinateTooLarge);
          }
        }
      }
      if (m < markers) data.positions_mm.push_back(p);
    }
  }
  if (data.frame_count() != frames) {
    reader.fail(line, "NumFrames is " + std::to_string(frames) + " but " +
                          std::to_string(data.frame_count()) + " data rows were found");
  }
  if (trailing_lines > 0) {
    data.warnings.push_back(reader.warning(
        trailing_first,
        "2 tabs at the end of the line ignored" +
            (trailing_lines > 1 ? " (and on " + std::to_string(trailing_lines - 1) +
                                      (trailing_lines > 2 ? " more lines)" : " more line)")
                                : std::string())));
  }
  if (gaps > 0) {
    data.warnings.push_back(reader.warning(
        gap_line, 1,
        "Frame# " + std::to_string(gap_to) + " follows " + std::to_string(gap_from) +
            (gaps > 1 ? " (Frame# is not consecutive at " + std::to_string(gaps) + " rows)"
                      : std::string()) +
            "; every row is kept as a frame at its Time, no frames are inserted"));
  }
  return data;
}

}  // namespace glovebake
