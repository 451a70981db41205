#include "importers/read_root.h"

#include <Eigen/Geometry>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string_view>
#include <vector>

#include "core/errors.h"
#include "core/markers.h"
#include "importers/json_reader.h"
#include "importers/json_rotation.h"
#include "importers/text_cells.h"

namespace glovebake {
namespace {

using text::lowercase;

constexpr std::array<const char*, 8> kColumns = {"time", "x", "y", "z", "qw", "qx", "qy", "qz"};

// The file's lines (LF or CRLF), trailing blank lines dropped.
std::vector<std::string> read_lines(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "cannot open file");
  std::vector<std::string> lines;
  std::string line;
  try {
    while (text::read_line(in, line)) lines.push_back(line);
  } catch (const std::ios_base::failure& e) {
    throw InputError(path.string(), "", std::string("cannot read: ") + e.what());
  }
  if (in.bad()) throw InputError(path.string(), "", "read failed");
  while (!lines.empty() && text::trim(lines.back()).empty()) lines.pop_back();
  return lines;
}

// The unit of a "# units: X" line, or nullopt when `line` is not one.
std::optional<std::string> units_line(std::string_view line) {
  line = text::trim(line);
  if (!line.starts_with('#')) return std::nullopt;
  std::string_view comment = text::trim(line.substr(1));
  if (lowercase(comment.substr(0, 6)) != "units:") return std::nullopt;
  return std::string(text::trim(comment.substr(6)));
}

}  // namespace

bool is_rigid_body_csv(const std::filesystem::path& path) {
  if (lowercase(path.extension().string()) != ".csv") return false;  // not a text file to peek in
  std::ifstream in(path, std::ios::binary);
  std::string line;
  for (int i = 0; i < 2 && text::read_line(in, line); ++i) {
    if (units_line(line)) continue;
    const auto cells = text::split(line, ',');
    return cells.size() >= 5 && lowercase(cells[0]) == "time" && lowercase(cells[1]) == "x" &&
           lowercase(cells[4]) == "qw";
  }
  return false;
}

RootTrack read_rigid_body_csv(const std::filesystem::path& path, const std::string& default_units) {
  const std::string source = path.string();
  const auto fail = [&](std::size_t line, std::size_t column, const std::string& what) {
    throw InputError(source,
                     "line " + std::to_string(line) +
                         (column ? ", column " + std::to_string(column) : std::string()),
                     what);
  };
  const std::vector<std::string> lines = read_lines(path);
  std::size_t line = 1;
  std::string unit = default_units;
  if (!lines.empty()) {
    if (const auto stated = units_line(lines[0])) {
      if (!default_units.empty() && lowercase(*stated) != lowercase(default_units)) {
        fail(
            1, 0,
            "the file says units " + text::shown(*stated) + ", --root-units says " + default_units);
      }
      unit = *stated;
      line = 2;
    }
  }
  if (unit.empty())
    fail(1, 0, "no unit: add a first line \"# units: mm\" (or m, cm) or give --root-units");
  const double scale = millimetres_per(unit);
  if (scale == 0) fail(1, 0, "unknown unit " + text::shown(unit) + " (expected m, cm or mm)");

  if (line > lines.size()) fail(line, 0, "no header row (expected time,x,y,z,qw,qx,qy,qz)");
  const auto header = text::split(lines[line - 1], ',');
  for (std::size_t c = 0; c < kColumns.size(); ++c) {
    if (c >= header.size() || lowercase(header[c]) != kColumns[c]) {
      fail(line, c + 1,
           "expected the header time,x,y,z,qw,qx,qy,qz; column " + std::to_string(c + 1) +
               " should be \"" + kColumns[c] + "\", found " +
               (c < header.size() ? text::shown(header[c]) : std::string("nothing")));
    }
  }
  if (header.size() != kColumns.size())
    fail(line, kColumns.size() + 1, "extra column " + text::shown(header[kColumns.size()]));
  ++line;
  if (line > lines.size()) fail(line, 0, "no data rows");

  RootTrack track;
  track.source = source;
  for (; line <= lines.size(); ++line) {
    const auto cells = text::split(lines[line - 1], ',');
    if (cells.size() != kColumns.size()) {
      fail(line, 0, "expected 8 cells, found " + std::to_string(cells.size()));
    }
    const auto number = [&](std::size_t c, const char* what) {
      const auto v = text::parse_finite(cells[c]);
      if (!v) fail(line, c + 1, text::number_problem(cells[c], what));
      return *v;
    };
    const double time_s = number(0, "time");
    if (!track.times_s.empty() && !(time_s > track.times_s.back()))
      fail(line, 1, "time does not increase");
    std::size_t empty = 0;
    for (std::size_t c = 1; c < 8; ++c) empty += cells[c].empty();
    RigidMotion pose;
    if (empty == 0) {
      pose.translation_mm = scale * Eigen::Vector3d(number(1, "x"), number(2, "y"), number(3, "z"));
      for (int k = 0; k < 3; ++k) {
        if (!(std::fabs(pose.translation_mm[k]) <= kMaxCoordinateMm))
          fail(line, std::size_t(k) + 2,
               std::string("xyz").substr(std::size_t(k), 1) + " " + kCoordinateTooLarge);
      }
      Eigen::Quaterniond q(number(4, "qw"), number(5, "qx"), number(6, "qy"), number(7, "qz"));
      if (std::abs(q.norm() - 1.0) > 1e-3) {
        fail(line, 5,
             "the quaternion is not unit (length " + std::to_string(q.norm()) +
                 "): expected qw,qx,qy,qz of a rotation");
      }
      pose.rotation = q.normalized();
    } else if (empty != 7) {
      fail(line, 2, "some pose cells are empty and some are not (all seven empty: not tracked)");
    }
    track.times_s.push_back(time_s);
    track.motions.push_back(pose);
    track.tracked.push_back(empty == 0);
  }
  return track;
}

RigidMotion read_transform(const std::filesystem::path& path) {
  using importers::json;
  const importers::JsonReader reader(path);
  const json root = reader.parse();
  reader.format(root, "glovebake-transform/1");
  reader.only_keys(root, "", {"format", "matrix", "rotation", "translation", "unit"});
  const std::string unit = reader.string(reader.member(root, "", "unit"), "/unit");
  const double scale = millimetres_per(unit);
  if (scale == 0) reader.fail("/unit", "unknown unit \"" + unit + "\" (expected mm, cm or m)");

  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  const auto has = [&](const char* key) { return root.contains(key); };
  if (has("matrix")) {
    if (has("rotation") || has("translation"))
      reader.fail("/matrix", "give either \"matrix\" or \"rotation\" and \"translation\"");
    const json& rows = reader.array(root["matrix"], "/matrix");
    if (rows.size() != 4) reader.fail("/matrix", "expected 4 rows");
    for (int i = 0; i < 4; ++i) {
      const auto row = reader.numbers<4>(rows[i], "/matrix/" + std::to_string(i));
      if (i < 3) {
        r.row(i) << row[0], row[1], row[2];
        t[i] = row[3];
      } else if (row[0] != 0 || row[1] != 0 || row[2] != 0 || row[3] != 1) {
        reader.fail("/matrix/3", "the last row must be 0, 0, 0, 1 (a rigid transform)");
      }
    }
  } else {
    r = importers::read_rotation(reader, reader.member(root, "", "rotation"), "/rotation");
    const auto v = reader.numbers<3>(reader.member(root, "", "translation"), "/translation");
    t << v[0], v[1], v[2];
  }
  if (has("matrix")) importers::check_rotation(reader, r, "/matrix");
  RigidMotion out;
  out.rotation = Eigen::Quaterniond(r).normalized();
  out.translation_mm = scale * t;
  if (!(out.translation_mm.lpNorm<Eigen::Infinity>() <= kMaxCoordinateMm))
    reader.fail("/translation", std::string("the translation ") + kCoordinateTooLarge);
  return out;
}

}  // namespace glovebake
