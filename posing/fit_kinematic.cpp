#include "posing/fit_kinematic.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <vector>

#include "posing/rotation_vector.h"
#include "posing/used_phi.h"

namespace glovebake {
namespace {

// Ridge weights, relative to the total example weight. Tiny on the terms the data fix well
// (they only keep the normal equations regular, e.g. the hinge centre along its axis, which
// no motion shows), larger on the curvature terms, so that with 8 examples a cubic does not
// chase one example's noise.
constexpr double kRidgeLow = 1e-8;
constexpr double kRidgeCurve = 1e-6;

constexpr KinematicVariant kVariants[] = {
    {1, 1, true}, {2, 1, true},  {1, 2, true},  {2, 2, true},  {3, 2, true},
    {2, 0, true}, {1, 1, false}, {2, 1, false}, {2, 2, false}, {3, 2, false},
};

using rotation_vector::exp_rotation;
using rotation_vector::log_rotation;
using rotation_vector::power;

// Polynomial Σ c[i] uⁱ and its derivative, evaluated by Horner.
template <typename T, std::size_t N>
void polynomial(const std::array<T, N>& c, double u, T& value, T& slope) {
  value = c[N - 1];
  slope = c[N - 1] * 0.0;
  for (int i = int(N) - 2; i >= 0; --i) {
    slope = slope * u + value;
    value = value * u + c[i];
  }
}

// The motion of rotation vector r (about q_mean) and slide s: a turn about the fitted centre.
LocalMotion motion_at(const KinematicModel& model, const Eigen::Vector3d& r,
                      const Eigen::Vector3d& s) {
  const Eigen::Quaterniond q = exp_rotation(r) * model.q_mean;
  return RigidMotion::about(q.normalized(), s, model.centre_mm);
}

}  // namespace

std::span<const KinematicVariant> kinematic_variants() { return kVariants; }

KinematicModel fit_kinematic(std::span<const ExampleTransform> examples,
                             std::span<const double> weights, int variant_index) {
  assert(examples.size() == weights.size());
  assert(variant_index >= 0 && variant_index < int(std::size(kVariants)));
  const KinematicVariant& variant = kVariants[variant_index];
  KinematicModel model;
  model.variant = variant_index;

  // φ range and distinct values of the used examples.
  const UsedPhi range = used_phi(examples, weights);
  const double lo = range.lo, hi = range.hi, w_sum = range.weight_sum;
  const std::vector<double>& distinct = range.distinct;
  assert(w_sum > 0.0);
  const int cap = int(distinct.size()) - 1;
  const int rot_degree = std::min(variant.rot_degree, cap);
  const int slide_degree = std::min(variant.slide_degree, cap);
  model.phi_centre = 0.5 * (lo + hi);
  model.phi_scale = hi > lo ? 0.5 * (hi - lo) : 1.0;
  model.u_min = (lo - model.phi_centre) / model.phi_scale;
  model.u_max = (hi - model.phi_centre) / model.phi_scale;

  model.q_mean = weighted_mean_rotation(examples, weights);

  // Rotation vectors about the mean and the normalised sensor values.
  std::vector<Eigen::Vector3d> r(examples.size(), Eigen::Vector3d::Zero());
  std::vector<double> u(examples.size(), 0.0);
  for (std::size_t k = 0; k < examples.size(); ++k) {
    if (!(weights[k] > 0.0)) continue;
    r[k] = log_rotation(examples[k].motion.rotation * model.q_mean.conjugate());
    u[k] = (examples[k].phi - model.phi_centre) / model.phi_scale;
  }

  // Rotation: ridge least squares of r (or of its component along one axis) on 1, u, ... uᵈ.
  const int nr = rot_degree + 1;
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(nr, nr);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nr, 3);
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  if (variant.one_axis) {
    Eigen::Matrix3d moment = Eigen::Matrix3d::Zero();
    for (std::size_t k = 0; k < examples.size(); ++k) {
      if (weights[k] > 0.0) moment += weights[k] * r[k] * r[k].transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> axis_solver(moment);
    axis = axis_solver.eigenvectors().col(2);
  }
  for (std::size_t k = 0; k < examples.size(); ++k) {
    if (!(weights[k] > 0.0)) continue;
    Eigen::VectorXd basis(nr);
    for (int i = 0; i < nr; ++i) basis[i] = power(u[k], i);
    normal += weights[k] * basis * basis.transpose();
    const Eigen::Vector3d target = variant.one_axis ? Eigen::Vector3d(axis.dot(r[k]) * axis) : r[k];
    rhs += weights[k] * basis * target.transpose();
  }
  for (int i = 0; i < nr; ++i) normal(i, i) += w_sum * (i >= 2 ? kRidgeCurve : kRidgeLow);
  const Eigen::MatrixXd rot = normal.ldlt().solve(rhs);
  for (int i = 0; i < nr; ++i) model.rot[i] = rot.row(i).transpose();

  // Translation: t_k = (I − R_k) c + Σ s_i u_kⁱ, linear in (c, s_0 .. s_d).
  const int nt = 3 + 3 * (slide_degree + 1);
  Eigen::MatrixXd tn = Eigen::MatrixXd::Zero(nt, nt);
  Eigen::VectorXd tr = Eigen::VectorXd::Zero(nt);
  for (std::size_t k = 0; k < examples.size(); ++k) {
    if (!(weights[k] > 0.0)) continue;
    Eigen::MatrixXd a(3, nt);
    a.leftCols<3>() = Eigen::Matrix3d::Identity() - examples[k].motion.rotation.toRotationMatrix();
    for (int i = 0; i <= slide_degree; ++i)
      a.block<3, 3>(0, 3 + 3 * i) = power(u[k], i) * Eigen::Matrix3d::Identity();
    tn += weights[k] * a.transpose() * a;
    tr += weights[k] * a.transpose() * examples[k].motion.translation_mm;
  }
  for (int j = 0; j < nt; ++j) {
    const int term = j < 3 ? -1 : (j - 3) / 3;
    tn(j, j) += w_sum * (term >= 2 ? kRidgeCurve : kRidgeLow);
  }
  const Eigen::VectorXd x = tn.ldlt().solve(tr);
  model.centre_mm = x.head<3>();
  for (int i = 0; i <= slide_degree; ++i) model.slide_mm[i] = x.segment<3>(3 + 3 * i);
  return model;
}

LocalMotion complete_kinematic_tangent(const KinematicModel& model, double phi) {
  const double u = (phi - model.phi_centre) / model.phi_scale;
  const double u_end = std::clamp(u, model.u_min, model.u_max);
  Eigen::Vector3d r, dr, s, ds;
  polynomial(model.rot, u_end, r, dr);
  polynomial(model.slide_mm, u_end, s, ds);
  r += (u - u_end) * dr;
  s += (u - u_end) * ds;
  return motion_at(model, r, s);
}

Eigen::Vector3d mean_turn_rate(const std::array<Eigen::Vector3d, 4>& rot, double u_min,
                               double u_max) {
  if (!(u_max > u_min)) return Eigen::Vector3d::Zero();
  Eigen::Vector3d lo, hi, slope;
  polynomial(rot, u_min, lo, slope);
  polynomial(rot, u_max, hi, slope);
  return (hi - lo) / (u_max - u_min);
}

LocalMotion complete_kinematic(const KinematicModel& model, double phi,
                               Extrapolation extrapolation) {
  double u = (phi - model.phi_centre) / model.phi_scale;
  const double u_end = std::clamp(u, model.u_min, model.u_max);
  if (extrapolation == Extrapolation::clamp) u = u_end;
  Eigen::Vector3d r, dr, s, ds;
  polynomial(model.rot, u_end, r, dr);
  polynomial(model.slide_mm, u_end, s, ds);
  // extend: on at the joint's mean rate over the range; the slide stays where the range ends.
  if (u != u_end) r += (u - u_end) * mean_turn_rate(model.rot, model.u_min, model.u_max);
  return motion_at(model, r, s);
}

}  // namespace glovebake
