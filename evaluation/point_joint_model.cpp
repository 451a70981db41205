#include "evaluation/point_joint_model.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <vector>

namespace glovebake {

// Point joint (after Kirk et al. 2005): per segment a fixed joint centre, least squares from
// the examples' motions ((I − R_k)(C − O) = t_k), a fixed axis (principal direction of the
// examples' rotation vectors) and an angle linear in the sensor; no slide, no mean offset.
CompletionModel point_joint_model(const HandRig& rig, std::span<const SegmentExamples> tables) {
  assert(tables.size() == rig.segments.size());
  CompletionModel model = build_completion_model(rig, tables, CompletionMethod::linear);
  model.method = CompletionMethod::kinematic;
  for (std::size_t n = 0; n < tables.size(); ++n) {
    const SegmentExamples& table = tables[n];
    if (table.sensor < 0) continue;
    assert(!table.examples.empty());
    SegmentModel& s = model.segments[n];
    KinematicModel k;
    std::vector<Eigen::Vector3d> r;
    Eigen::Matrix3d moment = Eigen::Matrix3d::Zero(), normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    double lo = INFINITY, hi = -INFINITY;
    for (const ExampleTransform& e : table.examples) {
      Eigen::AngleAxisd aa(e.motion.rotation);
      double angle = aa.angle();
      if (angle > M_PI) angle -= 2 * M_PI;
      r.push_back(angle * aa.axis());
      moment += r.back() * r.back().transpose();
      const Eigen::Matrix3d a = Eigen::Matrix3d::Identity() - e.motion.rotation.toRotationMatrix();
      normal += a.transpose() * a;
      rhs += a.transpose() * e.motion.translation_mm;
      lo = std::min(lo, e.phi);
      hi = std::max(hi, e.phi);
    }
    const Eigen::Vector3d axis =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(moment).eigenvectors().col(2);
    k.phi_centre = 0.5 * (lo + hi);
    k.phi_scale = hi > lo ? 0.5 * (hi - lo) : 1.0;
    k.u_min = (lo - k.phi_centre) / k.phi_scale;
    k.u_max = (hi - k.phi_centre) / k.phi_scale;
    double su = 0, sv = 0, suu = 0, suv = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      const double u = (table.examples[i].phi - k.phi_centre) / k.phi_scale, v = axis.dot(r[i]);
      su += u, sv += v, suu += u * u, suv += u * v;
    }
    const double cnt = double(r.size());
    const double var = suu - su * su / cnt;
    const double slope = var > 1e-12 ? (suv - su * sv / cnt) / var : 0.0;
    k.rot[0] = (sv / cnt - slope * su / cnt) * axis;
    k.rot[1] = slope * axis;
    normal += 1e-6 * Eigen::Matrix3d::Identity();
    k.centre_mm = normal.ldlt().solve(rhs);
    s.fit = k;
    s.phi_min = lo;
    s.phi_max = hi;
  }
  return model;
}

}  // namespace glovebake
