#pragma once
// Rotation vectors (axis × angle, radians) and small helpers shared by the fitted joint models
// (fit_kinematic.cpp, fit_coupled.cpp). Internal to posing/.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace glovebake::rotation_vector {

/// The rotation by |r| about r / |r| (first order near 0).
inline Eigen::Quaterniond exp_rotation(const Eigen::Vector3d& r) {
  const double angle = r.norm();
  if (angle < 1e-12)
    return Eigen::Quaterniond(1.0, 0.5 * r.x(), 0.5 * r.y(), 0.5 * r.z()).normalized();
  const Eigen::Vector3d v = std::sin(0.5 * angle) / angle * r;
  return Eigen::Quaterniond(std::cos(0.5 * angle), v.x(), v.y(), v.z());
}

/// The inverse of exp_rotation, taking q or −q to the same vector (angle <= π).
inline Eigen::Vector3d log_rotation(Eigen::Quaterniond q) {
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  return 2.0 * std::atan2(s, q.w()) / s * q.vec();
}

/// uⁱ for a small whole i >= 0.
inline double power(double u, int i) {
  double p = 1.0;
  for (int k = 0; k < i; ++k) p *= u;
  return p;
}

}  // namespace glovebake::rotation_vector
