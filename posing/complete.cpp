#include "posing/complete.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numeric>

#include "posing/fit_coupled.h"
#include "posing/fit_kinematic.h"
#include "posing/select_completion.h"

namespace glovebake {
namespace {

constexpr int kRow = WeightedMeanModel::kRow;
// Below this squared length a combined quaternion is treated as zero (see fallback_q).
constexpr double kMinSquaredNorm = 1e-24;

constexpr int kChunk = WeightedMeanModel::kChunk;

// Above this squared length (|q| > 1e150: linear far outside the examples) q is scaled before
// normalising, since |q|² would overflow.
constexpr double kMaxSquaredNorm = 1e300;

inline LocalMotion from_components(const double* c, const Eigen::Quaterniond& fallback_q) {
  LocalMotion out;
  const double n2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2] + c[3] * c[3];
  if (n2 > kMinSquaredNorm && n2 <= kMaxSquaredNorm) [[likely]] {
    const double inv = 1.0 / std::sqrt(n2);
    out.rotation = Eigen::Quaterniond(c[0] * inv, c[1] * inv, c[2] * inv, c[3] * inv);
  } else if (n2 > kMaxSquaredNorm) {
    const double m = std::max({std::fabs(c[0]), std::fabs(c[1]), std::fabs(c[2]), std::fabs(c[3])});
    out.rotation = Eigen::Quaterniond(c[0] / m, c[1] / m, c[2] / m, c[3] / m).normalized();
  } else {
    out.rotation = fallback_q;
  }
  out.translation_mm = Eigen::Vector3d(c[4], c[5], c[6]);
  return out;
}

// Fixed-width inner loops over kChunk examples: the compiler turns them into SIMD at -O2, and
// the padding (φ = +∞, count 0) keeps them free of remainders.
template <bool kSquared>
LocalMotion complete_idw(const WeightedMeanModel& model, double phi_s) {
  const std::size_t k_count = model.phi.size();
  const double* phi = model.phi.data();
  const double* count = model.count.data();
  const double* rows = model.rows.data();

  // Scale the weights by the nearest distance so the nearest example weighs `count` and no
  // 1/d overflows for a near hit; normalising afterwards makes this exactly eq. 9.
  double lane_min[kChunk];
  for (int j = 0; j < kChunk; ++j) lane_min[j] = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < k_count; k += kChunk) {
    for (int j = 0; j < kChunk; ++j) {
      const double d = std::fabs(phi_s - phi[k + j]);
      lane_min[j] = d < lane_min[j] ? d : lane_min[j];
    }
  }
  double d_min = lane_min[0];
  for (int j = 1; j < kChunk; ++j) d_min = lane_min[j] < d_min ? lane_min[j] : d_min;
  if (d_min == 0.0) [[unlikely]] {  // exact hit: that example (the mean of its ties)
    std::size_t k = 0;
    while (phi[k] != phi_s) ++k;
    return from_components(rows + k * kRow, model.fallback_q);
  }

  double acc[kRow] = {};
  for (std::size_t k = 0; k < k_count; k += kChunk) {
    double w[kChunk];
    for (int j = 0; j < kChunk; ++j) {
      const double r = d_min / std::fabs(phi_s - phi[k + j]);  // padding: d_min / ∞ = 0
      w[j] = count[k + j] * (kSquared ? r * r : r);
    }
    const double* row = rows + k * kRow;
    for (int j = 0; j < kChunk; ++j) {
      for (int c = 0; c < kRow; ++c) acc[c] += w[j] * row[j * kRow + c];
    }
  }
  const double inv_sum = 1.0 / acc[7];
  for (int c = 4; c < 7; ++c) acc[c] *= inv_sum;  // q is normalised anyway
  return from_components(acc, model.fallback_q);
}

// idw weights, Markley's weighted average for the rotation. The rows hold hemisphere-aligned
// q (ties merged to their normalised mean), but Σ w q qᵀ does not depend on those signs.
template <bool kSquared>
LocalMotion complete_markley(const WeightedMeanModel& model, double phi_s) {
  const std::size_t k_count = std::size_t(model.distinct);
  const double* phi = model.phi.data();
  const double* rows = model.rows.data();
  double d_min = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < k_count; ++k) d_min = std::min(d_min, std::fabs(phi_s - phi[k]));
  if (d_min == 0.0) [[unlikely]] {
    std::size_t k = 0;
    while (phi[k] != phi_s) ++k;
    return from_components(rows + k * kRow, model.fallback_q);
  }
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double w_sum = 0.0;
  for (std::size_t k = 0; k < k_count; ++k) {
    const double r = d_min / std::fabs(phi_s - phi[k]);
    const double w = model.count[k] * (kSquared ? r * r : r);
    const double* row = rows + k * kRow;
    Eigen::Vector4d q(row[0], row[1], row[2], row[3]);
    const double n = q.norm();
    if (n > 0) q /= n;
    m.noalias() += w * q * q.transpose();
    t += w * Eigen::Vector3d(row[4], row[5], row[6]);
    w_sum += w;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(m);
  Eigen::Vector4d q = eigen.eigenvectors().col(3);  // largest eigenvalue (ascending order)
  if (q[0] < 0) q = -q;                             // w >= 0, as the tables
  LocalMotion out;
  out.rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  out.translation_mm = t / w_sum;
  return out;
}

LocalMotion complete_linear(const LinearModel& model, double phi_s) {
  double c[7];
  for (int i = 0; i < 7; ++i) c[i] = model.slope[i] * phi_s + model.intercept[i];
  return from_components(c, model.fallback_q);
}

}  // namespace

bool selects_per_segment(CompletionMethod method) {
  return method == CompletionMethod::kinematic || method == CompletionMethod::automatic ||
         method == CompletionMethod::coupled;
}

std::string_view method_name(CompletionMethod method) {
  switch (method) {
    case CompletionMethod::idw1:
      return "idw1";
    case CompletionMethod::idw2:
      return "idw2";
    case CompletionMethod::linear:
      return "linear";
    case CompletionMethod::kinematic:
      return "kinematic";
    case CompletionMethod::automatic:
      return "auto";
    case CompletionMethod::coupled:
      return "coupled";
    case CompletionMethod::markley1:
      return "markley1";
    case CompletionMethod::markley2:
      return "markley2";
  }
  return "?";
}

std::optional<CompletionMethod> parse_completion_method(std::string_view text) {
  for (CompletionMethod m :
       {CompletionMethod::idw1, CompletionMethod::idw2, CompletionMethod::linear,
        CompletionMethod::kinematic, CompletionMethod::automatic, CompletionMethod::coupled,
        CompletionMethod::markley1, CompletionMethod::markley2}) {
    if (text == method_name(m)) return m;
  }
  return std::nullopt;
}

std::string_view extrapolation_name(Extrapolation e) {
  return e == Extrapolation::clamp ? "clamp" : "extend";
}

std::optional<Extrapolation> parse_extrapolation(std::string_view text) {
  if (text == "extend") return Extrapolation::extend;
  if (text == "clamp") return Extrapolation::clamp;
  return std::nullopt;
}

namespace {

// The paper's methods (and Markley's) on a table whose examples are all used.
SegmentModel build_paper_model(const SegmentExamples& table, int parent, CompletionMethod method) {
  SegmentModel model;
  model.parent = parent;
  model.sensor = table.sensor;
  model.origin_mm = table.origin_mm;
  if (table.sensor < 0) return model;  // root: identity, no tables
  const std::size_t k_count = table.examples.size();
  assert(k_count > 0);

  std::vector<Eigen::Quaterniond> q(k_count);
  for (std::size_t k = 0; k < k_count; ++k) q[k] = table.examples[k].motion.rotation;
  align_hemisphere(q);
  auto component = [&](std::size_t k, int c) {
    return c < 4 ? (c == 0 ? q[k].w() : q[k].vec()[c - 1])
                 : table.examples[k].motion.translation_mm[c - 4];
  };

  Eigen::Quaterniond fallback_q = Eigen::Quaterniond::Identity();
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  for (const Eigen::Quaterniond& r : q) q_sum += r.coeffs();
  if (q_sum.squaredNorm() > kMinSquaredNorm) fallback_q = Eigen::Quaterniond(q_sum.normalized());

  if (method != CompletionMethod::linear) {
    // idw, Markley: sort by φ (stable, so ties keep input order), merge equal φ into their mean.
    WeightedMeanModel& fit = model.fit.emplace<WeightedMeanModel>();
    fit.power = method == CompletionMethod::idw2 || method == CompletionMethod::markley2 ? 2 : 1;
    fit.markley = method == CompletionMethod::markley1 || method == CompletionMethod::markley2;
    fit.fallback_q = fallback_q;
    std::vector<std::size_t> order(k_count);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return table.examples[a].phi < table.examples[b].phi;
    });
    for (std::size_t i = 0; i < k_count;) {
      const double phi = table.examples[order[i]].phi;
      assert(std::isfinite(phi));
      std::size_t j = i;
      double sum[7] = {};
      for (; j < k_count && table.examples[order[j]].phi == phi; ++j) {
        for (int c = 0; c < 7; ++c) sum[c] += component(order[j], c);
      }
      const double n = double(j - i);
      fit.phi.push_back(phi);
      fit.count.push_back(n);
      for (int c = 0; c < 7; ++c) fit.rows.push_back(sum[c] / n);
      fit.rows.push_back(1.0);
      i = j;
    }
    fit.distinct = int(fit.phi.size());
    while (fit.phi.size() % kChunk) {
      fit.phi.push_back(std::numeric_limits<double>::infinity());
      fit.count.push_back(0.0);
      for (int c = 0; c < kRow; ++c) fit.rows.push_back(0.0);
    }
    return model;
  }

  // linear: least-squares line per component, y = a φ + b.
  LinearModel& fit = model.fit.emplace<LinearModel>();
  fit.fallback_q = fallback_q;
  double phi_mean = 0.0;
  for (const ExampleTransform& e : table.examples) phi_mean += e.phi;
  phi_mean /= double(k_count);
  double sxx = 0.0;
  for (const ExampleTransform& e : table.examples) sxx += (e.phi - phi_mean) * (e.phi - phi_mean);
  const bool one_phi =  // all examples at the same φ (or only one)
      std::all_of(table.examples.begin(), table.examples.end(),
                  [&](const ExampleTransform& e) { return e.phi == table.examples[0].phi; });
  for (int c = 0; c < 7; ++c) {
    double y_mean = 0.0;
    for (std::size_t k = 0; k < k_count; ++k) y_mean += component(k, c);
    y_mean /= double(k_count);
    double sxy = 0.0;
    for (std::size_t k = 0; k < k_count; ++k) {
      sxy += (table.examples[k].phi - phi_mean) * (component(k, c) - y_mean);
    }
    const double slope = one_phi ? 0.0 : sxy / sxx;
    fit.slope[c] = slope;
    fit.intercept[c] = y_mean - slope * phi_mean;
  }
  return model;
}

std::vector<Eigen::Vector3d> default_probes(const Eigen::Vector3d& origin) {
  std::vector<Eigen::Vector3d> probes;
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {-1.0, 1.0})
      probes.push_back(origin + sign * 30.0 * Eigen::Vector3d::Unit(axis));
  }
  return probes;
}

}  // namespace

SegmentModel build_candidate_model(const SegmentExamples& table, int parent,
                                   const CompletionCandidate& candidate,
                                   Extrapolation extrapolation) {
  SegmentModel model;
  if (table.sensor < 0) {
    model.parent = parent;
    model.origin_mm = table.origin_mm;
    return model;
  }
  const bool all_used = std::all_of(table.examples.begin(), table.examples.end(),
                                    [](const ExampleTransform& e) { return e.weight != 0.0; });
  if (candidate.method == CompletionMethod::coupled) {
    model.parent = parent;
    model.sensor = table.sensor;
    model.origin_mm = table.origin_mm;
    SegmentExamples aligned = table;
    std::vector<Eigen::Quaterniond> q(aligned.examples.size());
    std::vector<double> weights(aligned.examples.size());
    for (std::size_t k = 0; k < aligned.examples.size(); ++k) {
      q[k] = aligned.examples[k].motion.rotation;
      weights[k] = std::max(0.0, aligned.examples[k].weight);
    }
    align_hemisphere(q);
    for (std::size_t k = 0; k < aligned.examples.size(); ++k)
      aligned.examples[k].motion.rotation = q[k];
    int slots[CoupledModel::kMaxInputs];
    int inputs = 0;
    for (int s : candidate.coupled_slots) {
      if (s >= 0) slots[inputs++] = s;
    }
    assert(inputs > 0);
    model.fit = fit_coupled(aligned, weights, std::span<const int>(slots, std::size_t(inputs)),
                            candidate.variant);
  } else if (candidate.method == CompletionMethod::kinematic) {
    model.parent = parent;
    model.sensor = table.sensor;
    model.origin_mm = table.origin_mm;
    std::vector<ExampleTransform> examples = table.examples;
    std::vector<Eigen::Quaterniond> q(examples.size());
    std::vector<double> weights(examples.size());
    for (std::size_t k = 0; k < examples.size(); ++k) {
      q[k] = examples[k].motion.rotation;
      weights[k] = std::max(0.0, examples[k].weight);
    }
    align_hemisphere(q);
    for (std::size_t k = 0; k < examples.size(); ++k) examples[k].motion.rotation = q[k];
    model.fit = fit_kinematic(examples, weights, candidate.variant);
  } else if (all_used) {
    model = build_paper_model(table, parent, candidate.method);
  } else {
    SegmentExamples used = table;
    used.examples.clear();
    for (const ExampleTransform& e : table.examples) {
      if (e.weight != 0.0) used.examples.push_back(e);
    }
    model = build_paper_model(used, parent, candidate.method);
  }
  double lo = INFINITY, hi = -INFINITY;
  for (const ExampleTransform& e : table.examples) {
    if (e.weight == 0.0) continue;
    lo = std::min(lo, e.phi);
    hi = std::max(hi, e.phi);
  }
  model.phi_min = lo;
  model.phi_max = hi;
  model.extrapolation = extrapolation;
  return model;
}

SegmentModel build_segment_model(const SegmentExamples& table, int parent, CompletionMethod method,
                                 Extrapolation extrapolation,
                                 std::span<const Eigen::Vector3d> probe_mm) {
  if (method != CompletionMethod::kinematic && method != CompletionMethod::automatic &&
      method != CompletionMethod::coupled) {
    return build_candidate_model(table, parent, {method, -1}, extrapolation);
  }
  if (table.sensor < 0) return build_candidate_model(table, parent, {method, -1}, extrapolation);
  const std::vector<Eigen::Vector3d> fallback =
      probe_mm.empty() ? default_probes(table.origin_mm) : std::vector<Eigen::Vector3d>();
  const std::span<const Eigen::Vector3d> probes = probe_mm.empty() ? std::span(fallback) : probe_mm;
  SelectedCandidate best;
  if (method == CompletionMethod::coupled) {
    best = select_coupled(table, probes);  // falls back to kinematic without coupled candidates
    if (!std::isfinite(best.loo_error_mm))
      best = select_candidate(table, completion_candidates(method), probes);
  } else {
    best = select_candidate(table, completion_candidates(method), probes);
    if (method == CompletionMethod::automatic && std::isfinite(best.loo_error_mm)) {
      const SelectedCandidate coupled = select_coupled(table, probes);
      // No margin (see kCoupledMargin); and a segment on the root (the wrist) with one coupled
      // sensor named for it (wrist_abd on the standard glove) always takes it: both of the
      // wrist's DOFs are measured, and every other segment inherits its error.
      const bool wrist =
          parent == 0 && table.coupled_sensors.size() == 1 && std::isfinite(coupled.loo_error_mm);
      if (wrist || coupled.loo_error_mm < best.loo_error_mm) best = coupled;
    }
  }
  SegmentModel model = build_candidate_model(table, parent, best.candidate, extrapolation);
  model.loo_error_mm = best.loo_error_mm;
  return model;
}

CompletionModel build_completion_model(const HandRig& rig, std::span<const SegmentExamples> tables,
                                       CompletionMethod method, Extrapolation extrapolation) {
  assert(tables.size() == rig.segments.size());
  CompletionModel model;
  model.method = method;
  model.extrapolation = extrapolation;
  model.sensor_count = rig.sensors.size();
  model.segments.reserve(tables.size());
  for (std::size_t n = 0; n < tables.size(); ++n) {
    const std::vector<Eigen::Vector3d> probes = present_reference_mm(rig, int(n));
    model.segments.push_back(
        build_segment_model(tables[n], rig.segments[n].parent, method, extrapolation, probes));
  }
  return model;
}

CompletionMethod SegmentModel::method() const {
  struct Name {
    CompletionMethod operator()(std::monostate) const { return CompletionMethod::linear; }
    CompletionMethod operator()(const WeightedMeanModel& m) const {
      if (m.markley) return m.power == 2 ? CompletionMethod::markley2 : CompletionMethod::markley1;
      return m.power == 2 ? CompletionMethod::idw2 : CompletionMethod::idw1;
    }
    CompletionMethod operator()(const LinearModel&) const { return CompletionMethod::linear; }
    CompletionMethod operator()(const KinematicModel&) const { return CompletionMethod::kinematic; }
    CompletionMethod operator()(const CoupledModel&) const { return CompletionMethod::coupled; }
  };
  return std::visit(Name{}, fit);
}

LocalMotion complete_segment(const SegmentModel& model, double phi) {
  const double centre[CoupledModel::kMaxInputs] = {NAN, NAN};  // the examples' centre
  return complete_segment(model, phi, centre);
}

LocalMotion complete_segment(const SegmentModel& model, double phi,
                             std::span<const double, CoupledModel::kMaxInputs> psi) {
  if (model.sensor < 0) return {};
  if (model.extrapolation == Extrapolation::clamp)
    phi = std::clamp(phi, model.phi_min, model.phi_max);
  struct Complete {
    double phi;
    std::span<const double, CoupledModel::kMaxInputs> psi;
    Extrapolation extrapolation;
    LocalMotion operator()(std::monostate) const { return {}; }
    LocalMotion operator()(const WeightedMeanModel& m) const {
      if (m.markley)
        return m.power == 2 ? complete_markley<true>(m, phi) : complete_markley<false>(m, phi);
      return m.power == 2 ? complete_idw<true>(m, phi) : complete_idw<false>(m, phi);
    }
    LocalMotion operator()(const LinearModel& m) const { return complete_linear(m, phi); }
    LocalMotion operator()(const KinematicModel& m) const {
      return complete_kinematic(m, phi, extrapolation);
    }
    LocalMotion operator()(const CoupledModel& m) const {
      return complete_coupled(m, phi, psi, extrapolation);
    }
  };
  return std::visit(Complete{phi, psi, model.extrapolation}, model.fit);
}

LocalMotion complete_segment(const SegmentModel& model, std::span<const double> glove) {
  if (model.sensor < 0) return {};
  double psi[CoupledModel::kMaxInputs] = {NAN, NAN};
  if (const CoupledModel* coupled = model.coupled()) {
    for (int j = 0; j < coupled->inputs; ++j) psi[j] = glove[std::size_t(coupled->sensor[j])];
  }
  return complete_segment(model, glove[std::size_t(model.sensor)], psi);
}

void complete(const CompletionModel& model, std::span<const double> phi,
              std::span<LocalMotion> local) {
  assert(phi.size() == model.sensor_count);
  assert(local.size() == model.segments.size());
  for (std::size_t n = 0; n < model.segments.size(); ++n) {
    const SegmentModel& segment = model.segments[n];
    local[n] = segment.sensor < 0 ? LocalMotion{} : complete_segment(segment, phi);
  }
}

}  // namespace glovebake
