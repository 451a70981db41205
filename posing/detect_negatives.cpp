#include "posing/detect_negatives.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "posing/fit_kinematic.h"
#include "posing/select_completion.h"

namespace glovebake {
namespace {

constexpr double kHuber = 1.345;   // Huber's constant: 95 % efficiency for normal residuals
constexpr int kRobustVariant = 1;  // kinematic_variants()[1]: one axis, quadratic, linear slide

double median(std::vector<double> v) {
  std::erase_if(v, [](double x) { return !std::isfinite(x); });
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

std::vector<NegativeFinding> detect_negatives(const HandRig& rig,
                                              std::span<const SegmentExamples> tables,
                                              const DetectOptions& options) {
  assert(tables.size() == rig.segments.size());
  std::vector<NegativeFinding> findings;
  const CompletionCandidate robust{CompletionMethod::kinematic, kRobustVariant};
  for (std::size_t n = 0; n < tables.size(); ++n) {
    const SegmentExamples& table = tables[n];
    if (table.sensor < 0) continue;
    const std::vector<Eigen::Vector3d> probes = present_reference_mm(rig, int(n));
    const std::size_t count = table.examples.size();
    int used = 0;
    for (const ExampleTransform& e : table.examples) used += e.weight > 0.0;
    if (used < 4) continue;  // too few to tell an outlier from the rest

    // IRLS: Huber weights from the in-sample residuals, scale = 1.4826 × their median.
    SegmentExamples weighted = table;
    for (int iteration = 0; iteration < options.irls_iterations; ++iteration) {
      const SegmentModel model = build_candidate_model(weighted, -1, robust);
      std::vector<double> residual(count, std::nan(""));
      for (std::size_t k = 0; k < count; ++k) {
        if (!(table.examples[k].weight > 0.0)) continue;
        const LocalMotion measured = table.examples[k].motion;
        residual[k] = motion_distance_mm(complete_segment(model, table.examples[k].phi), measured,
                                         table.origin_mm, probes);
      }
      const double scale = std::max(1.4826 * median(residual), 1e-6);
      for (std::size_t k = 0; k < count; ++k) {
        if (!(table.examples[k].weight > 0.0)) continue;
        const double r = residual[k] / scale;
        weighted.examples[k].weight = table.examples[k].weight * (r <= kHuber ? 1.0 : kHuber / r);
      }
    }

    // Leave-one-out under the robust weights (the left-out example's own weight is irrelevant),
    // an end example predicted along the others' end tangent.
    std::vector<double> weights(count);
    for (std::size_t k = 0; k < count; ++k) weights[k] = weighted.examples[k].weight;
    const auto predict_without = [&](std::size_t k) {
      std::vector<double> rest = weights;
      rest[k] = 0.0;
      return complete_kinematic_tangent(fit_kinematic(table.examples, rest, kRobustVariant),
                                        table.examples[k].phi);
    };
    std::vector<double> loo(count, std::nan(""));
    std::vector<LocalMotion> predicted(count);
    for (std::size_t k = 0; k < count; ++k) {
      if (!(table.examples[k].weight > 0.0)) continue;
      predicted[k] = predict_without(k);
      const LocalMotion measured = table.examples[k].motion;
      loo[k] = motion_distance_mm(predicted[k], measured, table.origin_mm, probes);
    }
    const double threshold = std::max(options.factor * median(loo), options.floor_mm);
    for (std::size_t k = 0; k < count; ++k) {
      if (!std::isfinite(loo[k]) || loo[k] <= threshold) continue;
      NegativeFinding f;
      f.example = k;
      f.example_name = table.examples[k].name;
      f.segment = int(n);
      f.loo_error_mm = loo[k];
      f.rotation_deg = predicted[k].rotation.angularDistance(table.examples[k].motion.rotation) *
                       180.0 / std::numbers::pi;
      f.threshold_mm = threshold;
      findings.push_back(f);
    }
  }
  return findings;
}

}  // namespace glovebake
