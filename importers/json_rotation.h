#pragma once
// For the JSON readers of rigid transforms (the frame transform, the camera): a rotation given
// as 3×3 rows or a unit quaternion, checked to be one. Include from .cpp files only.

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "importers/json_reader.h"

namespace glovebake::importers {

/// Fails at `pointer` unless `r` is orthonormal (to 1e-6) with det +1.
inline void check_rotation(const JsonReader& reader, const Eigen::Matrix3d& r,
                           const std::string& pointer) {
  if (!((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-6))
    reader.fail(pointer, "the rotation is not orthonormal (to 1e-6)");
  if (r.determinant() < 0) reader.fail(pointer, "the rotation is a reflection (determinant -1)");
}

/// `value` as a rotation: [[r00, r01, r02], [...], [...]] or {"w", "x", "y", "z"} (unit to 1e-6).
/// Fails at `pointer` unless orthonormal (to 1e-6) with det +1.
inline Eigen::Matrix3d read_rotation(const JsonReader& reader, const json& value,
                                     const std::string& pointer) {
  Eigen::Matrix3d r;
  if (value.is_object()) {
    reader.only_keys(value, pointer, {"w", "x", "y", "z"});
    const auto part = [&](const char* k) {
      return reader.number(reader.member(value, pointer, k), pointer + "/" + k);
    };
    const Eigen::Quaterniond q(part("w"), part("x"), part("y"), part("z"));
    if (!(std::abs(q.norm() - 1.0) <= 1e-6))
      reader.fail(pointer, "the quaternion is not unit (length " + std::to_string(q.norm()) + ")");
    r = q.normalized().toRotationMatrix();
  } else {
    const json& rows = reader.array(value, pointer);
    if (rows.size() != 3) reader.fail(pointer, "expected 3 rows (or {\"w\",\"x\",\"y\",\"z\"})");
    for (int i = 0; i < 3; ++i) {
      const auto row = reader.numbers<3>(rows[i], pointer + "/" + std::to_string(i));
      r.row(i) << row[0], row[1], row[2];
    }
  }
  check_rotation(reader, r, pointer);
  return r;
}

}  // namespace glovebake::importers
