#pragma once
// A two-axis joint for the coupled-model tests: the chain rig's proximal segment turns about a
// primary axis by an angle linear in s_prox and about a second axis by an angle linear in the
// spare sensor s_spare (which drives no segment), both through one centre; the distal segment
// is a plain hinge on s_dist. Composed independently of posing/ (Eigen::Isometry3d).

#include <Eigen/Geometry>
#include <random>
#include <string>
#include <vector>

#include "core/examples.h"
#include "tests/posing/helpers.h"

namespace glovebake::test {

struct TwoAxisTruth {
  bool outer = true;  // R = R_b(β) R_a(θ) (outer) or R_a(θ) R_b(β)
  Eigen::Vector3d axis_a = Eigen::Vector3d::UnitY(), axis_b = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d centre_mm = {45.0, 0.0, 0.0};  // rig frame, pose 0
  double a0 = -0.2, a1 = 0.008;                  // θ = a0 + a1 φ_prox (radians)
  double b0 = -0.3, b1 = 0.005;                  // β = b0 + b1 φ_spare
  Eigen::Vector3d dist_axis = Eigen::Vector3d::UnitY(), dist_centre_mm = {75.0, 0.0, 0.0};
  double d1 = 0.006;  // distal angle = d1 φ_dist

  Eigen::Quaterniond q_prox(const std::vector<double>& phi) const {
    const Eigen::Quaterniond a(Eigen::AngleAxisd(a0 + a1 * phi[0], axis_a.normalized()));
    const Eigen::Quaterniond b(Eigen::AngleAxisd(b0 + b1 * phi[2], axis_b.normalized()));
    return outer ? b * a : a * b;
  }
  Eigen::Quaterniond q_dist(const std::vector<double>& phi) const {
    return Eigen::Quaterniond(Eigen::AngleAxisd(d1 * phi[1], dist_axis.normalized()));
  }
  /// Relative motions about each segment's origin O (x ↦ q (x − O) + t + O), index 0 unused.
  void motions(const HandRig& rig, const std::vector<double>& phi,
               std::vector<Eigen::Quaterniond>& q, std::vector<Eigen::Vector3d>& t) const {
    q = {Eigen::Quaterniond::Identity(), q_prox(phi), q_dist(phi)};
    const Eigen::Vector3d cs[3] = {Eigen::Vector3d::Zero(), centre_mm, dist_centre_mm};
    t.assign(3, Eigen::Vector3d::Zero());
    for (int n = 1; n < 3; ++n) {
      const Eigen::Vector3d c = cs[n] - parent_centroid(rig, n);
      t[n] = c - q[n] * c;
    }
  }
  PostureExample example(const HandRig& rig, const std::string& name,
                         const std::vector<double>& phi, const Eigen::Isometry3d& root) const {
    std::vector<Eigen::Quaterniond> q;
    std::vector<Eigen::Vector3d> t;
    motions(rig, phi, q, t);
    return {name, phi, posed(rig, q, t, root), {}};
  }
};

/// Glove vectors (s_prox, s_dist, s_spare) spread over 0..200, 0..200, 40..160.
inline std::vector<double> random_glove(std::mt19937& rng) {
  std::uniform_real_distribution<double> wide(0.0, 200.0), narrow(40.0, 160.0);
  const double a = wide(rng), b = wide(rng), c = narrow(rng);
  return {a, b, c};
}

}  // namespace glovebake::test
