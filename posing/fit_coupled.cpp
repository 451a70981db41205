#include "posing/fit_coupled.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <vector>

#include "posing/fit_kinematic.h"
#include "posing/rotation_vector.h"
#include "posing/used_phi.h"

namespace glovebake {
namespace {

// Ridge weights relative to the total example weight, as in fit_kinematic.cpp: tiny on the
// terms the data fix well, larger on the curvature terms.
constexpr double kRidgeLow = 1e-8;
constexpr double kRidgeCurve = 1e-6;
constexpr int kMaxIterations = 40;

// Cubic and sensor-crosstalk variants (u' = u + γ v) were tried on the sample hand: they
// lowered the leave-one-out error a little and raised the dense max error (docs/fidelity.md).
constexpr CoupledVariant kVariants[] = {{2, 2, true}, {2, 2, false}, {1, 1, true}};

constexpr int kMaxInputs = CoupledModel::kMaxInputs;

using rotation_vector::exp_rotation;
using rotation_vector::log_rotation;
using rotation_vector::power;

// Polynomial Σ c[i] uⁱ (first `terms` coefficients) and its derivative.
template <std::size_t N>
void polynomial(const std::array<Eigen::Vector3d, N>& c, int terms, double u,
                Eigen::Vector3d& value, Eigen::Vector3d& slope) {
  value.setZero();
  slope.setZero();
  for (int i = terms - 1; i >= 0; --i) {
    slope = slope * u + value;
    value = value * u + c[std::size_t(i)];
  }
}

// The rotation parameters packed as a vector: c (3; q_centre = exp(c) ⊗ q_mean), rot[1..d]
// (3 each), then axis_rot[j] (3 each).
struct Layout {
  int rot_terms = 0, inputs = 0;  // rot_terms = d + 1, counting the centre c
  int size() const { return 3 * rot_terms + 3 * inputs; }
  int axis(int j) const { return 3 * rot_terms + 3 * j; }
};

Eigen::Quaterniond rotation_at(const Eigen::VectorXd& x, const Layout& l, bool outer,
                               const Eigen::Quaterniond& q_mean, double u, const double* v) {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  for (int i = l.rot_terms - 1; i >= 1; --i) a = (a + x.segment<3>(3 * i)) * u;
  for (int j = 0; j < l.inputs; ++j) b += v[j] * x.segment<3>(l.axis(j));
  const Eigen::Quaterniond centre = exp_rotation(x.head<3>()) * q_mean;
  return outer ? exp_rotation(b) * centre * exp_rotation(a)
               : exp_rotation(a) * centre * exp_rotation(b);
}

}  // namespace

std::span<const CoupledVariant> coupled_variants() { return kVariants; }

CoupledModel fit_coupled(const SegmentExamples& table, std::span<const double> weights,
                         std::span<const int> slots, int variant_index) {
  const std::span<const ExampleTransform> examples = table.examples;
  assert(examples.size() == weights.size());
  assert(variant_index >= 0 && variant_index < int(std::size(kVariants)));
  assert(!slots.empty() && slots.size() <= std::size_t(kMaxInputs));
  const CoupledVariant& variant = kVariants[variant_index];
  CoupledModel model;
  model.variant = variant_index;
  model.outer = variant.outer;
  model.inputs = int(slots.size());

  // Normalised inputs: u on the driving sensor, v_j on the coupled ones (centre and half range
  // of the used examples).
  const UsedPhi range = used_phi(examples, weights);
  const double lo = range.lo, hi = range.hi, w_sum = range.weight_sum;
  const std::vector<double>& distinct = range.distinct;
  std::array<double, kMaxInputs> v_lo{INFINITY, INFINITY}, v_hi{-INFINITY, -INFINITY};
  for (std::size_t k = 0; k < examples.size(); ++k) {
    if (!(weights[k] > 0.0)) continue;
    for (int j = 0; j < model.inputs; ++j) {
      const double psi = examples[k].coupled_phi[std::size_t(slots[j])];
      v_lo[j] = std::min(v_lo[j], psi);
      v_hi[j] = std::max(v_hi[j], psi);
    }
  }
  assert(w_sum > 0.0);
  model.phi_centre = 0.5 * (lo + hi);
  model.phi_scale = hi > lo ? 0.5 * (hi - lo) : 1.0;
  std::array<bool, kMaxInputs> varies{false, false};
  for (int j = 0; j < model.inputs; ++j) {
    model.slot[j] = slots[j];
    model.sensor[j] = table.coupled_sensors[std::size_t(slots[j])];
    model.v_centre[j] = 0.5 * (v_lo[j] + v_hi[j]);
    varies[j] = v_hi[j] > v_lo[j];
    model.v_scale[j] = varies[j] ? 0.5 * (v_hi[j] - v_lo[j]) : 1.0;
    model.v_min[j] = (v_lo[j] - model.v_centre[j]) / model.v_scale[j];
    model.v_max[j] = (v_hi[j] - model.v_centre[j]) / model.v_scale[j];
  }
  const int cap = int(distinct.size()) - 1;
  Layout layout;
  layout.rot_terms = std::min(variant.rot_degree, cap) + 1;
  layout.inputs = model.inputs;
  const int slide_degree = std::min(variant.slide_degree, cap);

  // Weighted mean rotation (Markley), the centre's starting point.
  const Eigen::Quaterniond q_mean = weighted_mean_rotation(examples, weights);

  std::vector<double> u(examples.size(), 0.0), v(examples.size() * kMaxInputs, 0.0);
  std::vector<Eigen::Vector3d> r(examples.size(), Eigen::Vector3d::Zero());
  for (std::size_t k = 0; k < examples.size(); ++k) {
    if (!(weights[k] > 0.0)) continue;
    u[k] = (examples[k].phi - model.phi_centre) / model.phi_scale;
    for (int j = 0; j < model.inputs; ++j) {
      v[k * kMaxInputs + j] =
          (examples[k].coupled_phi[std::size_t(slots[j])] - model.v_centre[j]) / model.v_scale[j];
    }
    r[k] = log_rotation(q_mean.conjugate() * examples[k].motion.rotation);  // body side of the mean
  }

  // Start: linear least squares of the rotation vectors on 1, u, .. uᵈ, v_1, v_2 (exact when
  // the axes commute), the world-side terms turned out of the mean's frame; the Gauss-Newton
  // steps then account for the product of rotations.
  const int nb = layout.rot_terms + layout.inputs;
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(nb, nb);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nb, 3);
  for (std::size_t k = 0; k < examples.size(); ++k) {
    if (!(weights[k] > 0.0)) continue;
    Eigen::VectorXd basis(nb);
    for (int i = 0; i < layout.rot_terms; ++i) basis[i] = power(u[k], i);
    for (int j = 0; j < layout.inputs; ++j) basis[layout.rot_terms + j] = v[k * kMaxInputs + j];
    normal += weights[k] * basis * basis.transpose();
    rhs += weights[k] * basis * r[k].transpose();
  }
  const auto ridge_of = [&](int parameter) {  // per packed rotation parameter
    if (parameter < 3 * layout.rot_terms) return parameter / 3 >= 2 ? kRidgeCurve : kRidgeLow;
    return kRidgeLow;
  };
  for (int i = 0; i < nb; ++i)
    normal(i, i) += w_sum * (i >= 2 && i < layout.rot_terms ? kRidgeCurve : kRidgeLow);
  const Eigen::MatrixXd start = normal.ldlt().solve(rhs);
  const Eigen::Matrix3d mean_rotation = q_mean.toRotationMatrix();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(layout.size());
  x.head<3>() = mean_rotation * start.row(0).transpose();
  for (int i = 1; i < layout.rot_terms; ++i) {
    const Eigen::Vector3d body = start.row(i).transpose();
    x.segment<3>(3 * i) = model.outer ? body : Eigen::Vector3d(mean_rotation * body);
  }
  for (int j = 0; j < layout.inputs; ++j) {
    const Eigen::Vector3d body = start.row(layout.rot_terms + j).transpose();
    if (varies[j])
      x.segment<3>(layout.axis(j)) = model.outer ? Eigen::Vector3d(mean_rotation * body) : body;
  }

  // Damped Gauss-Newton (Levenberg-Marquardt) with a forward-difference Jacobian; the ridge
  // rows keep it regular (e.g. the axis of a coupled sensor that does not vary).
  const int p = layout.size();
  std::vector<std::size_t> used;
  for (std::size_t k = 0; k < examples.size(); ++k) {
    if (weights[k] > 0.0) used.push_back(k);
  }
  const int m = 3 * int(used.size()) + p;
  auto residuals = [&](const Eigen::VectorXd& params, Eigen::VectorXd& out) {
    out.resize(m);
    for (std::size_t i = 0; i < used.size(); ++i) {
      const std::size_t k = used[i];
      const Eigen::Quaterniond q =
          rotation_at(params, layout, model.outer, q_mean, u[k], &v[k * kMaxInputs]);
      out.segment<3>(3 * int(i)) =
          std::sqrt(weights[k]) * log_rotation(q.conjugate() * examples[k].motion.rotation);
    }
    for (int i = 0; i < p; ++i) {
      const bool frozen = i >= layout.axis(0) && !varies[std::size_t((i - layout.axis(0)) / 3)];
      const double lambda = frozen ? 1e6 : ridge_of(i);
      out[3 * int(used.size()) + i] = std::sqrt(w_sum * lambda) * params[i];
    }
  };
  Eigen::VectorXd res, trial_res;
  residuals(x, res);
  double cost = res.squaredNorm();
  double mu = 1e-6;
  Eigen::MatrixXd jacobian(m, p);
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    for (int i = 0; i < p; ++i) {
      const double h = 1e-7 * std::max(1.0, std::abs(x[i]));
      Eigen::VectorXd shifted = x;
      shifted[i] += h;
      Eigen::VectorXd column;
      residuals(shifted, column);
      jacobian.col(i) = (column - res) / h;
    }
    const Eigen::MatrixXd jtj = jacobian.transpose() * jacobian;
    const Eigen::VectorXd jtr = jacobian.transpose() * res;
    bool accepted = false;
    for (int attempt = 0; attempt < 8 && !accepted; ++attempt) {
      Eigen::MatrixXd damped = jtj;
      damped.diagonal() += mu * (jtj.diagonal().array() + 1e-12).matrix();
      const Eigen::VectorXd step = -damped.ldlt().solve(jtr);
      const Eigen::VectorXd trial = x + step;
      residuals(trial, trial_res);
      const double trial_cost = trial_res.squaredNorm();
      if (trial_cost < cost) {
        const bool converged = cost - trial_cost < 1e-14 * (1.0 + cost) || step.norm() < 1e-12;
        x = trial;
        res = trial_res;
        cost = trial_cost;
        mu = std::max(mu / 4.0, 1e-12);
        accepted = true;
        if (converged) iteration = kMaxIterations;
      } else {
        mu *= 8.0;
      }
    }
    if (!accepted) break;
  }
  model.q_centre = (exp_rotation(x.head<3>()) * q_mean).normalized();
  for (int i = 1; i < layout.rot_terms; ++i) model.rot[std::size_t(i)] = x.segment<3>(3 * i);
  for (int j = 0; j < layout.inputs; ++j) {
    model.axis_rot[std::size_t(j)] = x.segment<3>(layout.axis(j));
  }

  model.u_min = (lo - model.phi_centre) / model.phi_scale;
  model.u_max = (hi - model.phi_centre) / model.phi_scale;

  // Translation: t_k = (I − R_k) c + Σ s_i u_kⁱ + Σ e_j v_kj, linear in (c, s, e).
  const int nt = 3 + 3 * (slide_degree + 1) + 3 * layout.inputs;
  Eigen::MatrixXd tn = Eigen::MatrixXd::Zero(nt, nt);
  Eigen::VectorXd tr = Eigen::VectorXd::Zero(nt);
  for (std::size_t k : used) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(3, nt);
    a.leftCols<3>() = Eigen::Matrix3d::Identity() - examples[k].motion.rotation.toRotationMatrix();
    for (int i = 0; i <= slide_degree; ++i)
      a.block<3, 3>(0, 3 + 3 * i) = power(u[k], i) * Eigen::Matrix3d::Identity();
    for (int j = 0; j < layout.inputs; ++j) {
      a.block<3, 3>(0, 3 + 3 * (slide_degree + 1) + 3 * j) =
          v[k * kMaxInputs + j] * Eigen::Matrix3d::Identity();
    }
    tn += weights[k] * a.transpose() * a;
    tr += weights[k] * a.transpose() * examples[k].motion.translation_mm;
  }
  for (int j = 0; j < nt; ++j) {
    const int term = j < 3 ? -1 : (j - 3) / 3;  // slide terms 0..d, then the coupled ones
    const bool curve = term >= 2 && term <= slide_degree;
    const bool frozen = term > slide_degree && !varies[std::size_t(term - slide_degree - 1)];
    tn(j, j) += w_sum * (frozen ? 1e6 : curve ? kRidgeCurve : kRidgeLow);
  }
  const Eigen::VectorXd t = tn.ldlt().solve(tr);
  model.centre_mm = t.head<3>();
  for (int i = 0; i <= slide_degree; ++i) model.slide_mm[std::size_t(i)] = t.segment<3>(3 + 3 * i);
  for (int j = 0; j < layout.inputs; ++j) {
    model.coupled_slide_mm[std::size_t(j)] = t.segment<3>(3 + 3 * (slide_degree + 1) + 3 * j);
  }
  return model;
}

LocalMotion complete_coupled(const CoupledModel& model, double phi, std::span<const double> psi,
                             Extrapolation extrapolation) {
  assert(psi.size() >= std::size_t(model.inputs));
  double v[kMaxInputs] = {0.0, 0.0};
  double u = (phi - model.phi_centre) / model.phi_scale;
  for (int j = 0; j < model.inputs; ++j) {
    const double value = psi[std::size_t(j)];
    if (!std::isfinite(value)) continue;  // missing: the examples' centre
    v[j] = (value - model.v_centre[j]) / model.v_scale[j];
    if (extrapolation == Extrapolation::clamp)
      v[j] = std::clamp(v[j], model.v_min[j], model.v_max[j]);
  }
  // Beyond the examples' range as kinematic: the primary rotation on at its mean rate over the
  // range, the slide held at the range's end.
  const double u_end = std::clamp(u, model.u_min, model.u_max);
  Eigen::Vector3d a, da, s, ds;
  polynomial(model.rot, 4, u_end, a, da);
  polynomial(model.slide_mm, 3, u_end, s, ds);
  if (u != u_end) a += (u - u_end) * mean_turn_rate(model.rot, model.u_min, model.u_max);
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (int j = 0; j < model.inputs; ++j) {
    b += v[j] * model.axis_rot[std::size_t(j)];
    s += v[j] * model.coupled_slide_mm[std::size_t(j)];
  }
  const Eigen::Quaterniond q = model.outer ? exp_rotation(b) * model.q_centre * exp_rotation(a)
                                           : exp_rotation(a) * model.q_centre * exp_rotation(b);
  return RigidMotion::about(q.normalized(), s, model.centre_mm);
}

}  // namespace glovebake
