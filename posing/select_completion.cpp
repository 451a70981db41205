#include "posing/select_completion.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "posing/fit_coupled.h"
#include "posing/fit_kinematic.h"

namespace glovebake {

CompletionCandidate candidate_of(const SegmentModel& m) {
  CompletionCandidate c{m.method(), -1, {-1, -1}};
  if (const auto* kinematic = std::get_if<KinematicModel>(&m.fit)) c.variant = kinematic->variant;
  if (const CoupledModel* coupled = m.coupled()) {
    c.variant = coupled->variant;
    for (int j = 0; j < coupled->inputs; ++j) c.coupled_slots[std::size_t(j)] = coupled->slot[j];
  }
  return c;
}

std::vector<CompletionCandidate> completion_candidates(CompletionMethod method) {
  std::vector<CompletionCandidate> out;
  if (method == CompletionMethod::automatic) {
    out.push_back({CompletionMethod::linear, -1});
  }
  if (method == CompletionMethod::automatic || method == CompletionMethod::kinematic ||
      method == CompletionMethod::coupled) {
    for (int v = 0; v < int(kinematic_variants().size()); ++v)
      out.push_back({CompletionMethod::kinematic, v});
    return out;
  }
  out.push_back({method, -1});
  return out;
}

double motion_distance_mm(const LocalMotion& a, const LocalMotion& b,
                          const Eigen::Vector3d& origin_mm,
                          std::span<const Eigen::Vector3d> probe_mm) {
  if (probe_mm.empty()) return 0.0;
  const Eigen::Matrix3d ra = a.rotation.normalized().toRotationMatrix();
  const Eigen::Matrix3d rb = b.rotation.normalized().toRotationMatrix();
  double sum = 0.0;
  for (const Eigen::Vector3d& p : probe_mm) {
    const Eigen::Vector3d d = (ra - rb) * (p - origin_mm) + a.translation_mm - b.translation_mm;
    sum += d.squaredNorm();
  }
  return std::sqrt(sum / double(probe_mm.size()));
}

LocalMotion complete_at_example(const SegmentModel& model, const ExampleTransform& e) {
  double psi[CoupledModel::kMaxInputs] = {NAN, NAN};
  if (const CoupledModel* coupled = model.coupled()) {
    for (int j = 0; j < coupled->inputs; ++j) psi[j] = e.coupled_phi[std::size_t(coupled->slot[j])];
  }
  return complete_segment(model, e.phi, psi);
}

std::vector<double> leave_one_out_errors(const SegmentExamples& table,
                                         const CompletionCandidate& candidate,
                                         std::span<const Eigen::Vector3d> probe_mm) {
  const std::size_t count = table.examples.size();
  std::vector<double> out(count, std::numeric_limits<double>::quiet_NaN());
  int used = 0;
  for (const ExampleTransform& e : table.examples) used += e.weight > 0.0;
  SegmentExamples rest = table;
  for (std::size_t k = 0; k < count; ++k) {
    if (!(table.examples[k].weight > 0.0) || used < 2) continue;
    rest.examples[k].weight = 0.0;
    const SegmentModel model = build_candidate_model(rest, -1, candidate);
    rest.examples[k].weight = table.examples[k].weight;
    const LocalMotion predicted = complete_at_example(model, table.examples[k]);
    const LocalMotion measured = table.examples[k].motion;
    out[k] = motion_distance_mm(predicted, measured, table.origin_mm, probe_mm);
  }
  return out;
}

namespace {

double mean_loo_error(const SegmentExamples& table, const CompletionCandidate& c,
                      std::span<const Eigen::Vector3d> probe_mm) {
  const std::vector<double> errors = leave_one_out_errors(table, c, probe_mm);
  double sum = 0.0, weight = 0.0;
  for (std::size_t k = 0; k < errors.size(); ++k) {
    if (!std::isfinite(errors[k])) continue;
    sum += table.examples[k].weight * errors[k];
    weight += table.examples[k].weight;
  }
  return weight > 0.0 ? sum / weight : std::numeric_limits<double>::infinity();
}

}  // namespace

SelectedCandidate select_coupled(const SegmentExamples& table,
                                 std::span<const Eigen::Vector3d> probe_mm) {
  constexpr double kNone = std::numeric_limits<double>::infinity();
  SelectedCandidate best{{CompletionMethod::coupled, 0, {-1, -1}}, kNone};
  int used = 0;
  for (const ExampleTransform& e : table.examples) used += e.weight > 0.0;
  if (used < kMinCoupledExamples) return best;
  // Coupled sensors that vary over the used examples.
  std::vector<int> slots;
  for (std::size_t s = 0; s < table.coupled_sensors.size(); ++s) {
    double lo = INFINITY, hi = -INFINITY;
    for (const ExampleTransform& e : table.examples) {
      if (!(e.weight > 0.0) || s >= e.coupled_phi.size()) continue;
      lo = std::min(lo, e.coupled_phi[s]);
      hi = std::max(hi, e.coupled_phi[s]);
    }
    if (hi > lo) slots.push_back(int(s));
  }
  const auto consider = [&](const CompletionCandidate& c) {
    const double error = mean_loo_error(table, c, probe_mm);
    if (error < best.loo_error_mm) best = {c, error};
  };
  for (int s : slots) consider({CompletionMethod::coupled, 0, {s, -1}});
  if (!std::isfinite(best.loo_error_mm)) return best;
  const int first = best.candidate.coupled_slots[0];
  const SelectedCandidate single = best;
  for (int s : slots) {
    if (s != first) consider({CompletionMethod::coupled, 0, {first, s}});
  }
  if (best.loo_error_mm >= (1.0 - kCoupledMargin) * single.loo_error_mm) best = single;
  const std::array<int, CoupledModel::kMaxInputs> chosen = best.candidate.coupled_slots;
  for (int v = 1; v < int(coupled_variants().size()); ++v)
    consider({CompletionMethod::coupled, v, chosen});
  return best;
}

SelectedCandidate select_candidate(const SegmentExamples& table,
                                   std::span<const CompletionCandidate> candidates,
                                   std::span<const Eigen::Vector3d> probe_mm) {
  assert(!candidates.empty());
  int used = 0;
  for (const ExampleTransform& e : table.examples) used += e.weight > 0.0;
  SelectedCandidate best{candidates[0], std::numeric_limits<double>::quiet_NaN()};
  if (used < 3) return best;
  double best_error = std::numeric_limits<double>::infinity();
  for (const CompletionCandidate& c : candidates) {
    const double mean = mean_loo_error(table, c, probe_mm);
    if (mean < best_error) {
      best_error = mean;
      best = {c, mean};
    }
  }
  return best;
}

}  // namespace glovebake
