#include "posing/select_completion.h"

#include <cassert>
#include <cmath>
#include <limits>

#include "posing/fit_kinematic.h"

namespace glovebake {

std::vector<CompletionCandidate> completion_candidates(CompletionMethod method) {
  std::vector<CompletionCandidate> out;
  if (method == CompletionMethod::automatic) {
    out.push_back({CompletionMethod::linear, -1});
  }
  if (method == CompletionMethod::automatic || method == CompletionMethod::kinematic) {
    for (int v = 0; v < int(kinematic_variants().size()); ++v) out.push_back({CompletionMethod::kinematic, v});
    return out;
  }
  out.push_back({method, -1});
  return out;
}

double motion_distance_mm(const LocalMotion& a, const LocalMotion& b, const Eigen::Vector3d& origin_mm,
                          std::span<const Eigen::Vector3d> probe_mm) {
  if (probe_mm.empty()) return 0.0;
  const Eigen::Matrix3d ra = a.q.normalized().toRotationMatrix();
  const Eigen::Matrix3d rb = b.q.normalized().toRotationMatrix();
  double sum = 0.0;
  for (const Eigen::Vector3d& p : probe_mm) {
    const Eigen::Vector3d d = (ra - rb) * (p - origin_mm) + a.t_mm - b.t_mm;
    sum += d.squaredNorm();
  }
  return std::sqrt(sum / double(probe_mm.size()));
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
    const LocalMotion predicted = complete_segment(model, table.examples[k].phi);
    const LocalMotion measured{table.examples[k].q, table.examples[k].t_mm};
    out[k] = motion_distance_mm(predicted, measured, table.origin_mm, probe_mm);
  }
  return out;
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
    const std::vector<double> errors = leave_one_out_errors(table, c, probe_mm);
    double sum = 0.0, weight = 0.0;
    for (std::size_t k = 0; k < errors.size(); ++k) {
      if (!std::isfinite(errors[k])) continue;
      sum += table.examples[k].weight * errors[k];
      weight += table.examples[k].weight;
    }
    const double mean = weight > 0.0 ? sum / weight : std::numeric_limits<double>::infinity();
    if (mean < best_error) {
      best_error = mean;
      best = {c, mean};
    }
  }
  return best;
}

}  // namespace glovebake
