#pragma once
// What the kinematic and coupled fits first take from a segment's examples of weight > 0: the
// φ range and the mean rotation.

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "posing/example_transforms.h"

namespace glovebake {

struct UsedPhi {
  double lo = INFINITY, hi = -INFINITY;  // range of the driving sensor's φ
  double weight_sum = 0.0;
  std::vector<double> distinct;  // the distinct φ values, in example order
};

inline UsedPhi used_phi(std::span<const ExampleTransform> examples,
                        std::span<const double> weights) {
  UsedPhi out;
  for (std::size_t k = 0; k < examples.size(); ++k) {
    if (!(weights[k] > 0.0)) continue;
    out.lo = std::min(out.lo, examples[k].phi);
    out.hi = std::max(out.hi, examples[k].phi);
    out.weight_sum += weights[k];
    if (std::find(out.distinct.begin(), out.distinct.end(), examples[k].phi) ==
        out.distinct.end()) {
      out.distinct.push_back(examples[k].phi);
    }
  }
  return out;
}

/// Weighted mean rotation (Markley): the principal eigenvector of Σ w q qᵀ over the examples of
/// weight > 0, w ≥ 0; blind to the signs of the examples' q.
inline Eigen::Quaterniond weighted_mean_rotation(std::span<const ExampleTransform> examples,
                                                 std::span<const double> weights) {
  Eigen::Matrix4d scatter = Eigen::Matrix4d::Zero();
  for (std::size_t k = 0; k < examples.size(); ++k) {
    if (weights[k] > 0.0)
      scatter += weights[k] * examples[k].motion.rotation.coeffs() *
                 examples[k].motion.rotation.coeffs().transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(scatter);
  Eigen::Vector4d top = solver.eigenvectors().col(3);
  if (top[3] < 0.0) top = -top;
  return Eigen::Quaterniond(top[3], top[0], top[1], top[2]).normalized();
}

}  // namespace glovebake
