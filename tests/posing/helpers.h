#pragma once
// Fixtures for the posing tests: a 3-segment chain rig and postures generated from known
// relative motions, composed independently of posing/pose.cpp (with Eigen::Isometry3d).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/examples.h"
#include "core/hand.h"
#include "core/motion.h"

namespace glovebake::test {

/// palm (root, 4 markers) → proximal (sensor "s_prox") → distal (sensor "s_dist").
/// A third sensor "s_spare" drives nothing.
inline HandRig chain_rig() {
  HandRig rig;
  rig.name = "chain";
  rig.sensors = {"s_prox", "s_dist", "s_spare"};
  rig.marker_names = {"p0", "p1", "p2", "p3", "x0", "x1", "x2", "d0", "d1", "d2"};
  rig.reference_mm = {{0, 0, 0},  {30, 0, 0}, {0, 40, 0}, {10, 10, 8}, {50, 0, 0},
                      {60, 5, 0}, {55, 0, 6}, {80, 0, 0}, {90, 4, 1},  {85, -2, 6}};
  rig.segments = {
      {"palm", -1, {0, 1, 2, 3}, -1, "", nullptr, false},
      {"proximal", 0, {4, 5, 6}, 0, "", nullptr, false},
      {"distal", 1, {7, 8, 9}, 1, "", nullptr, false},
  };
  return rig;
}

/// Centroid of the parent's reference markers (O_n, eq. 2), computed directly.
inline Eigen::Vector3d parent_centroid(const HandRig& rig, int segment) {
  const Segment& parent = rig.segments[rig.segments[segment].parent];
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int m : parent.markers) sum += rig.reference_mm[m];
  return sum / double(parent.markers.size());
}

/// x ↦ R (x − O) + t + O.
inline Eigen::Isometry3d about(const Eigen::Quaterniond& q, const Eigen::Vector3d& t,
                               const Eigen::Vector3d& origin) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.translate(t + origin);
  m.rotate(q.normalized());
  m.translate(-origin);
  return m;
}

/// Markers of the rig posed by per-segment relative motions (index 0, the root, ignored) and a
/// root placement.
inline std::vector<Eigen::Vector3d> posed(const HandRig& rig,
                                          const std::vector<Eigen::Quaterniond>& q,
                                          const std::vector<Eigen::Vector3d>& t,
                                          const Eigen::Isometry3d& root) {
  std::vector<Eigen::Isometry3d> world(rig.segments.size());
  std::vector<Eigen::Vector3d> markers(rig.marker_names.size());
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    const Segment& s = rig.segments[n];
    world[n] =
        s.parent < 0 ? root : world[s.parent] * about(q[n], t[n], parent_centroid(rig, int(n)));
    for (int m : s.markers) markers[m] = world[n] * rig.reference_mm[m];
  }
  return markers;
}

inline Eigen::Quaterniond random_rotation(std::mt19937& rng, double max_angle_rad = M_PI) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-max_angle_rad, max_angle_rad);
  const Eigen::Vector3d axis = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(uniform(rng), axis));
}

inline Eigen::Vector3d random_vector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> uniform(-scale, scale);
  return {uniform(rng), uniform(rng), uniform(rng)};
}

inline Eigen::Isometry3d random_placement(std::mt19937& rng) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.translate(random_vector(rng, 500.0));
  m.rotate(random_rotation(rng));
  return m;
}

/// Per segment, q_raw(φ) = a φ + b (normalised for the rotation) and t(φ) = c φ + d, φ the
/// segment's driving sensor: the motion model that method 2 (linear) fits exactly.
struct LinearTruth {
  std::vector<Eigen::Vector4d> a, b;  // (w, x, y, z)
  std::vector<Eigen::Vector3d> c, d;

  Eigen::Quaterniond q(int n, double phi) const {
    const Eigen::Vector4d v = a[n] * phi + b[n];
    return Eigen::Quaterniond(v[0], v[1], v[2], v[3]).normalized();
  }
  Eigen::Vector3d t(int n, double phi) const { return c[n] * phi + d[n]; }
};

/// q_raw through unit q1 at φ1 and unit q2 at φ2 (the chord, so both ends are unit), t random.
inline LinearTruth chord_truth(const HandRig& rig, std::mt19937& rng, double phi1, double phi2) {
  LinearTruth truth;
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    const Eigen::Quaterniond q1 = random_rotation(rng, 0.8), q2 = random_rotation(rng, 0.8);
    Eigen::Vector4d v1(q1.w(), q1.x(), q1.y(), q1.z()), v2(q2.w(), q2.x(), q2.y(), q2.z());
    if (v1.dot(v2) < 0) v2 = -v2;
    const Eigen::Vector4d a = (v2 - v1) / (phi2 - phi1);
    truth.a.push_back(a);
    truth.b.push_back(v1 - a * phi1);
    truth.c.push_back(random_vector(rng, 0.1));
    truth.d.push_back(random_vector(rng, 3.0));
  }
  return truth;
}

/// A posture from the truth at glove vector phi, placed by root.
inline PostureExample truth_example(const HandRig& rig, const LinearTruth& truth,
                                    const std::string& name, const std::vector<double>& phi,
                                    const Eigen::Isometry3d& root) {
  std::vector<Eigen::Quaterniond> q(rig.segments.size(), Eigen::Quaterniond::Identity());
  std::vector<Eigen::Vector3d> t(rig.segments.size(), Eigen::Vector3d::Zero());
  for (std::size_t n = 1; n < rig.segments.size(); ++n) {
    const double x = phi[rig.segments[n].sensor];
    q[n] = truth.q(int(n), x);
    t[n] = truth.t(int(n), x);
  }
  return {name, phi, posed(rig, q, t, root), {}};
}

inline Eigen::Isometry3d to_isometry(const RigidMotion& motion) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.translate(motion.translation_mm);
  m.rotate(motion.rotation);
  return m;
}

/// Angle between two rotations, radians (sign-blind).
inline double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.normalized().angularDistance(b.normalized());
}

}  // namespace glovebake::test
