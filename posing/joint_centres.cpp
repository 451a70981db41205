#include "posing/joint_centres.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace glovebake {

std::vector<JointCentre> joint_centres(const HandRig& rig, std::span<const SegmentExamples> tables,
                                       std::span<const Eigen::Vector3d> prior_mm,
                                       double prior_weight) {
  std::vector<Eigen::Vector3d> own_markers_mm(rig.segments.size(), Eigen::Vector3d::Zero());
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    const std::vector<Eigen::Vector3d> present = present_reference_mm(rig, int(n));
    for (const Eigen::Vector3d& p : present) own_markers_mm[n] += p;
    own_markers_mm[n] =
        present.empty() ? prior_mm[n] : Eigen::Vector3d(own_markers_mm[n] / double(present.size()));
  }
  std::vector<JointCentre> out(rig.segments.size());
  const double min_turn = kMinJointTurnDeg * std::numbers::pi / 180.0;
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    out[n].centre_mm = prior_mm[n];
    if (rig.segments[n].parent < 0) continue;
    const SegmentExamples& table = tables[n];
    const Eigen::Vector3d& origin = table.origin_mm;
    // Unknown y = c − O:  (I − R_k) y = t_k for every example (normal equations
    // motion_only · y = motion_rhs), and √w (y − y_prior) = 0 for the pull toward the prior.
    Eigen::Matrix3d motion_only = Eigen::Matrix3d::Zero();
    Eigen::Vector3d motion_rhs = Eigen::Vector3d::Zero();
    for (const ExampleTransform& e : table.examples) {
      if (Eigen::AngleAxisd(e.motion.rotation).angle() < min_turn) continue;
      const Eigen::Matrix3d a = Eigen::Matrix3d::Identity() - e.motion.rotation.toRotationMatrix();
      motion_only += a.transpose() * a;
      motion_rhs += a.transpose() * e.motion.translation_mm;
      ++out[n].examples;
    }
    if (out[n].examples == 0) continue;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(motion_only);
    const Eigen::Vector3d ev = eigen.eigenvalues().cwiseMax(0.0);
    out[n].observed = ev(2) > 0.0 ? std::sqrt(ev(0) / ev(2)) : 0.0;
    Eigen::Vector3d y;
    if (out[n].observed >= kObservedJoint) {
      y = (motion_only + prior_weight * Eigen::Matrix3d::Identity())
              .ldlt()
              .solve(motion_rhs + prior_weight * (prior_mm[n] - origin));
    } else {
      // A hinge: the least-squares centre across its axis; along the axis, where it passes
      // closest to the way from the parent's joint to the segment's own markers (a finger's
      // middle for its hinges, the carpus for the palm arch, whose axis runs along the palm).
      y = Eigen::Vector3d::Zero();
      for (int i = 1; i < 3; ++i) {
        const Eigen::Vector3d e = eigen.eigenvectors().col(i);
        y += e.dot(motion_rhs) / ev(i) * e;
      }
      const int parent = rig.segments[n].parent;
      const Eigen::Vector3d from = out[std::size_t(parent)].centre_mm;
      const Eigen::Vector3d way = own_markers_mm[n] - from;
      const Eigen::Vector3d axis = eigen.eigenvectors().col(0);
      out[n].hinge_axis = axis;
      const Eigen::Vector3d w = origin + y - from;
      const double b = axis.dot(way), c = way.squaredNorm(), d = axis.dot(w), e = way.dot(w);
      const double denom = c - b * b;
      const double u = denom > 1e-12 * c ? std::clamp((e - b * d) / denom, 0.0, 1.0) : 0.0;
      y += (b * u - d) * axis;
    }
    out[n].centre_mm = origin + y;
    double sum = 0.0;
    for (const ExampleTransform& e : table.examples) {
      if (Eigen::AngleAxisd(e.motion.rotation).angle() < min_turn) continue;
      sum += (e.motion.rotation * y + e.motion.translation_mm - y).squaredNorm();
    }
    out[n].residual_mm = std::sqrt(sum / out[n].examples);
  }
  return out;
}

}  // namespace glovebake
