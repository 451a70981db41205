#pragma once
// Marker trajectories as read from TRC, CSV or C3D, converted to millimetres.

#include <Eigen/Core>
#include <cctype>
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace glovebake {

inline constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();

/// The largest marker coordinate posing accepts (1000 km): any capture volume, in any studio
/// frame, is far inside it, and squared distances of such coordinates stay far from overflow
/// (docs/method.md, "Edge cases").
inline constexpr double kMaxCoordinateMm = 1e9;

/// What the marker, root and camera readers say of a coordinate beyond it (after the file's unit
/// is applied: 1e307 m is not a double in mm).
inline constexpr const char* kCoordinateTooLarge =
    "is beyond ±1e9 mm (1000 km) once in millimetres: not a position in a capture volume";

struct MarkerData {
  std::vector<std::string> labels;
  double rate_hz = 0.0;                       // 0 when the source states none (single frame)
  int first_frame = 1;                        // frame number of frame 0 in the source
  std::vector<double> times_s;                // one per frame
  std::vector<Eigen::Vector3d> positions_mm;  // frame-major: [frame * labels.size() + marker]
                                              // a missing sample has all three coordinates NaN
  std::string source_units = "mm";            // the unit the file stated ("mm", "m", "cm", ...)
  // What the reader accepted against the rules and how it read it, one text per finding, each
  // "<file>:<place>: <what>" like an InputError's what() (place "line 7", "byte 1030 (...)").
  std::vector<std::string> warnings;

  std::size_t frame_count() const { return times_s.size(); }
  std::size_t marker_count() const { return labels.size(); }
  const Eigen::Vector3d& at(std::size_t frame, std::size_t marker) const {
    return positions_mm[frame * labels.size() + marker];
  }
  Eigen::Vector3d& at(std::size_t frame, std::size_t marker) {
    return positions_mm[frame * labels.size() + marker];
  }
  int find(std::string_view label) const;
};

inline bool is_missing(const Eigen::Vector3d& p) { return !p.allFinite(); }

/// Millimetres per unit for the length units files state, "mm", "cm" and "m" (any case); 0 for
/// anything else.
inline double millimetres_per(std::string_view unit) {
  const auto is = [&](std::string_view name) {
    if (unit.size() != name.size()) return false;
    for (std::size_t i = 0; i < name.size(); ++i)
      if (std::tolower(static_cast<unsigned char>(unit[i])) != name[i]) return false;
    return true;
  };
  return is("mm") ? 1.0 : is("cm") ? 10.0 : is("m") ? 1000.0 : 0.0;
}

/// Per marker, the mean position over the frames where it is present (kMissing if never).
/// A static capture reduces to one pose this way.
std::vector<Eigen::Vector3d> mean_positions(const MarkerData& data);

}  // namespace glovebake
