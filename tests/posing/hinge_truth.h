#pragma once
// A chain-rig fixture whose segments move by exact hinges with a sliding centre (the motion
// family of the kinematic completion model), for the beyond-the-paper completion tests.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <random>
#include <string>
#include <vector>

#include "core/examples.h"
#include "core/hand.h"
#include "tests/posing/helpers.h"

namespace glovebake::test {

/// Per segment: x ↦ R(θ)(x − C) + C + slide, θ = angle0 + angle1 φ + angle2 φ² (radians),
/// slide = v1 θ + v2 θ² (mm), axis and C (rig frame, pose 0) fixed.
struct HingeTruth {
  std::vector<Eigen::Vector3d> axis, centre, v1, v2;
  std::vector<double> angle0, angle1, angle2;

  double angle(int n, double phi) const {
    return angle0[n] + angle1[n] * phi + angle2[n] * phi * phi;
  }
  Eigen::Quaterniond q(int n, double phi) const {
    return Eigen::Quaterniond(Eigen::AngleAxisd(angle(n, phi), axis[n]));
  }
  /// t about the segment's origin O (the parent's reference centroid): t = (I − R)(C − O) + slide.
  Eigen::Vector3d t(const HandRig& rig, int n, double phi) const {
    const double a = angle(n, phi);
    const Eigen::Vector3d c = centre[n] - parent_centroid(rig, n);
    return c - q(n, phi) * c + v1[n] * a + v2[n] * a * a;
  }
};

inline HingeTruth hinge_truth(const HandRig& rig, std::mt19937& rng, bool curved_angle) {
  HingeTruth h;
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    h.axis.push_back(Eigen::Vector3d(0.2 * uniform(rng), 1.0, 0.3 * uniform(rng)).normalized());
    // 20-25 mm proximal of the segment's first marker: a finger-like lever arm.
    h.centre.push_back(rig.reference_mm[rig.segments[n].markers[0]] -
                       Eigen::Vector3d(22.0, 0.0, 0.0) + random_vector(rng, 3.0));
    h.v1.push_back(random_vector(rng, 2.0));
    h.v2.push_back(random_vector(rng, 2.0));
    h.angle0.push_back(-0.3);
    h.angle1.push_back(curved_angle ? 0.004 : 0.008);
    h.angle2.push_back(curved_angle ? 2e-5 : 0.0);
  }
  return h;
}

/// A posture of the hinge truth at glove vector phi, placed by root; `extra` (radians, about
/// the segment's axis) is added to segment `bad_segment`'s angle (an injected negative).
inline PostureExample hinge_example(const HandRig& rig, const HingeTruth& h,
                                    const std::string& name, const std::vector<double>& phi,
                                    const Eigen::Isometry3d& root, int bad_segment = -1,
                                    double extra = 0.0) {
  std::vector<Eigen::Quaterniond> q(rig.segments.size(), Eigen::Quaterniond::Identity());
  std::vector<Eigen::Vector3d> t(rig.segments.size(), Eigen::Vector3d::Zero());
  for (std::size_t n = 1; n < rig.segments.size(); ++n) {
    const double x = phi[rig.segments[n].sensor];
    q[n] = h.q(int(n), x);
    t[n] = h.t(rig, int(n), x);
    if (int(n) == bad_segment) {
      const Eigen::Quaterniond off(Eigen::AngleAxisd(extra, h.axis[n]));
      const Eigen::Vector3d c = h.centre[n] - parent_centroid(rig, int(n));
      t[n] = off * (t[n] - c) + c;  // the same joint, bent `extra` further about C
      q[n] = off * q[n];
    }
  }
  return {name, phi, posed(rig, q, t, root), {}};
}

}  // namespace glovebake::test
