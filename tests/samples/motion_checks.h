#pragma once
// Rigid-motion checks shared by the sample generator's tests.

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <vector>

#include "core/motion.h"

namespace glovebake {

// Rigid motion (R, t) minimising Σ |R a_i + t - b_i|² (Kabsch with reflection guard).
inline Eigen::Isometry3d fit_rigid(const std::vector<Eigen::Vector3d>& a,
                                   const std::vector<Eigen::Vector3d>& b) {
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) {
    ca += a[i];
    cb += b[i];
  }
  ca /= double(a.size());
  cb /= double(b.size());
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) h += (a[i] - ca) * (b[i] - cb).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  motion.linear() = svd.matrixV() * d * svd.matrixU().transpose();
  motion.translation() = cb - motion.linear() * ca;
  return motion;
}

inline Eigen::Isometry3d isometry(const RigidMotion& m) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = m.rotation.toRotationMatrix();
  out.translation() = m.translation_mm;
  return out;
}

inline std::vector<Eigen::Vector3d> pick(const std::vector<Eigen::Vector3d>& all,
                                         const std::vector<int>& which) {
  std::vector<Eigen::Vector3d> out;
  for (int i : which) out.push_back(all[i]);
  return out;
}

// The point x that moves least over a set of rigid motions (least squares of |M_k x - x|) and
// how far the worst motion still moves it, mm. A point joint has a residual of zero.
inline double fixed_point_residual_mm(const std::vector<Eigen::Isometry3d>& motions) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const auto& m : motions) {
    const Eigen::Matrix3d a = m.linear() - Eigen::Matrix3d::Identity();
    normal += a.transpose() * a;
    rhs -= a.transpose() * m.translation();
  }
  const Eigen::Vector3d x = normal.ldlt().solve(rhs);
  double worst = 0.0;
  for (const auto& m : motions) worst = std::max(worst, (m * x - x).norm());
  return worst;
}

}  // namespace glovebake
