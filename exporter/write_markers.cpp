#include "exporter/write_markers.h"

#include <array>
#include <cassert>
#include <cctype>
#include <charconv>
#include <cmath>
#include <ostream>
#include <string>
#include <string_view>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/file_name.h"

namespace glovebake {
namespace {

// Shortest text that parses back to the same double (std::to_chars without a precision), so
// read_trc / read_marker_csv reproduce every value bit for bit.
void put_number(std::ostream& out, double value) {
  std::array<char, 32> text;
  auto [end, error] = std::to_chars(text.data(), text.data() + text.size(), value);
  assert(error == std::errc());
  out.write(text.data(), end - text.data());
}

void check_shape(const MarkerData& data) {
  assert(data.positions_mm.size() == data.frame_count() * data.marker_count());
  (void)data;
}

// A label the format cannot carry is bad data from wherever it came (e.g. a C3D label with a
// tab), not a caller mistake, so it is reported rather than asserted.
void check_labels(const std::filesystem::path& path, const MarkerData& data,
                  std::string_view forbidden) {
  for (const std::string& label : data.labels) {
    if (label.empty()) throw OutputError(path.string(), "empty marker label cannot be written");
    if (label.find_first_of(forbidden) != std::string::npos) {
      throw OutputError(path.string(), "marker label \"" + label +
                                           "\" contains a separator and cannot be written");
    }
  }
}

}  // namespace

void write_trc(const std::filesystem::path& path, const MarkerData& data) {
  check_shape(data);
  check_labels(path, data, std::string_view("\t\r\n", 3));
  AtomicFile file(path);
  std::ostream& out = file.stream();
  const std::size_t frames = data.frame_count();
  const std::size_t markers = data.marker_count();

  out << "PathFileType\t4\t(X/Y/Z)\t" << path.filename().string() << '\n';
  out << "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
         "OrigDataStartFrame\tOrigNumFrames\n";
  put_number(out, data.rate_hz);
  out << '\t';
  put_number(out, data.rate_hz);
  out << '\t' << frames << '\t' << markers << "\tmm\t";
  put_number(out, data.rate_hz);
  out << '\t' << data.first_frame << '\t' << frames << '\n';

  out << "Frame#\tTime";
  for (const std::string& label : data.labels) out << '\t' << label << "\t\t";
  out << "\n\t";
  for (std::size_t m = 1; m <= markers; ++m) out << "\tX" << m << "\tY" << m << "\tZ" << m;
  // OpenSim's writer leaves one empty line before the data.
  out << "\n\n";

  for (std::size_t f = 0; f < frames; ++f) {
    out << static_cast<long long>(data.first_frame) + static_cast<long long>(f) << '\t';
    put_number(out, data.times_s[f]);
    for (std::size_t m = 0; m < markers; ++m) {
      const Eigen::Vector3d& p = data.at(f, m);
      if (is_missing(p)) {
        out << "\t\t\t";
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        out << '\t';
        put_number(out, p[k]);
      }
    }
    out << '\n';
  }
  file.commit();
}

void write_marker_csv(const std::filesystem::path& path, const MarkerData& data) {
  check_shape(data);
  check_labels(path, data, std::string_view(",\"\r\n", 4));
  AtomicFile file(path);
  std::ostream& out = file.stream();
  out << "# units: mm\n";
  out << "time";
  for (const std::string& label : data.labels) {
    out << ',' << label << "_x," << label << "_y," << label << "_z";
  }
  out << '\n';
  for (std::size_t f = 0; f < data.frame_count(); ++f) {
    put_number(out, data.times_s[f]);
    for (std::size_t m = 0; m < data.marker_count(); ++m) {
      const Eigen::Vector3d& p = data.at(f, m);
      if (is_missing(p)) {
        out << ",,,";
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        out << ',';
        put_number(out, p[k]);
      }
    }
    out << '\n';
  }
  file.commit();
}

void write_markers(const std::filesystem::path& path, const MarkerData& data) {
  const std::string ext = lower_extension(path);
  if (ext == ".trc") return write_trc(path, data);
  if (ext == ".csv") return write_marker_csv(path, data);
  throw OutputError(path.string(),
                    "unknown marker file extension \"" + ext + "\" (expected .trc or .csv)");
}

}  // namespace glovebake
