#include "evaluation/evaluate.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/errors.h"
#include "posing/example_transforms.h"
#include "posing/pose.h"

namespace glovebake {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Error sums of one method while the held-out postures are visited.
struct Accumulator {
  std::vector<double> errors_mm;  // every compared marker
  std::vector<double> segment_sum_mm, segment_count;
  std::vector<double> posture_mean_mm;
};

void check_posture(const HandRig& rig, const PostureExample& posture) {
  if (posture.phi.size() != rig.sensors.size()) {
    throw InputError(posture.name, "",
                     "glove vector has " + std::to_string(posture.phi.size()) +
                         " values, the rig has " + std::to_string(rig.sensors.size()) + " sensors");
  }
  if (posture.markers_mm.size() != rig.marker_names.size()) {
    throw InputError(posture.name, "",
                     "posture has " + std::to_string(posture.markers_mm.size()) +
                         " markers, the rig has " + std::to_string(rig.marker_names.size()));
  }
  for (const Segment& s : rig.segments) {
    if (s.sensor >= 0 && !std::isfinite(posture.phi[s.sensor])) {
      throw InputError(posture.name, "sensor " + rig.sensors[s.sensor],
                       "glove value is not finite; segment " + s.name + " is driven by it");
    }
  }
}

// Root placement: reference root markers registered onto the posture's root markers.
RigidMotion root_motion(const HandRig& rig, const PostureExample& posture,
                        const RegisterOptions& options) {
  const Segment& root = rig.segments[0];
  std::vector<Eigen::Vector3d> from, to;
  for (int m : root.markers) {
    from.push_back(rig.reference_mm[m]);
    to.push_back(posture.markers_mm[m]);
  }
  const std::string rig_name = rig.name.empty() ? "hand rig" : rig.name;
  return register_points(from, to, {rig_name, posture.name, "segment " + root.name}, options)
      .motion;
}

void predict(const HandRig& rig, const CompletionModel& model, const PostureExample& posture,
             const RigidMotion& root, Accumulator& acc) {
  std::vector<RigidMotion> world(rig.segments.size());
  pose_frame(model, posture.phi, world, root);
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    for (int m : rig.segments[n].markers) {
      const Eigen::Vector3d& measured = posture.markers_mm[m];
      const Eigen::Vector3d& reference = rig.reference_mm[m];
      if (!measured.allFinite() || !reference.allFinite()) continue;
      const double e = (world[n].apply(reference) - measured).norm();
      acc.errors_mm.push_back(e);
      acc.segment_sum_mm[n] += e;
      acc.segment_count[n] += 1.0;
      sum += e;
      ++count;
    }
  }
  acc.posture_mean_mm.push_back(count ? sum / double(count) : kNaN);
}

MethodEvaluation method_evaluation(CompletionMethod method, const Accumulator& acc) {
  MethodEvaluation out;
  out.method = method;
  out.error = summarise(acc.errors_mm);
  out.posture_mean_mm = acc.posture_mean_mm;
  out.segment_mean_mm.resize(acc.segment_sum_mm.size());
  for (std::size_t n = 0; n < acc.segment_sum_mm.size(); ++n) {
    out.segment_mean_mm[n] =
        acc.segment_count[n] > 0 ? acc.segment_sum_mm[n] / acc.segment_count[n] : kNaN;
  }
  return out;
}

Accumulator make_accumulator(const HandRig& rig) {
  Accumulator acc;
  acc.segment_sum_mm.assign(rig.segments.size(), 0.0);
  acc.segment_count.assign(rig.segments.size(), 0.0);
  return acc;
}

}  // namespace

std::vector<MethodEvaluation> evaluate(const HandRig& rig, std::span<const PostureExample> examples,
                                       std::span<const PostureExample> held_out,
                                       const EvaluateOptions& options) {
  const std::vector<SegmentExamples> tables =
      example_transforms(rig, examples, options.registration);
  std::vector<RigidMotion> roots;
  for (const PostureExample& posture : held_out) {
    check_posture(rig, posture);
    roots.push_back(root_motion(rig, posture, options.registration));
  }
  std::vector<MethodEvaluation> out;
  for (CompletionMethod method : options.methods) {
    const CompletionModel model = build_completion_model(rig, tables, method);
    Accumulator acc = make_accumulator(rig);
    for (std::size_t h = 0; h < held_out.size(); ++h)
      predict(rig, model, held_out[h], roots[h], acc);
    out.push_back(method_evaluation(method, acc));
  }
  return out;
}

MethodEvaluation evaluate_model(const HandRig& rig, const CompletionModel& model,
                                std::span<const PostureExample> postures,
                                const RegisterOptions& registration) {
  Accumulator acc = make_accumulator(rig);
  for (const PostureExample& posture : postures) {
    check_posture(rig, posture);
    predict(rig, model, posture, root_motion(rig, posture, registration), acc);
  }
  return method_evaluation(model.method, acc);
}

std::vector<MethodEvaluation> evaluate_leave_one_out(const HandRig& rig,
                                                     std::span<const PostureExample> examples,
                                                     const EvaluateOptions& options) {
  if (examples.size() < 2) {
    throw SettingsError("leave-one-out needs at least 2 posture examples");
  }
  // Transforms once over all examples; each round drops one column (build_segment_model
  // re-applies the hemisphere rule to what is left).
  const std::vector<SegmentExamples> tables =
      example_transforms(rig, examples, options.registration);
  std::vector<RigidMotion> roots;
  for (const PostureExample& posture : examples) {
    roots.push_back(root_motion(rig, posture, options.registration));
  }
  std::vector<Accumulator> acc(options.methods.size(), make_accumulator(rig));
  std::vector<SegmentExamples> rest = tables;
  for (std::size_t k = 0; k < examples.size(); ++k) {
    for (std::size_t n = 0; n < tables.size(); ++n) {
      rest[n].examples.clear();
      for (std::size_t j = 0; j < examples.size(); ++j) {
        if (j != k) rest[n].examples.push_back(tables[n].examples[j]);
      }
    }
    for (std::size_t i = 0; i < options.methods.size(); ++i) {
      const CompletionModel model = build_completion_model(rig, rest, options.methods[i]);
      predict(rig, model, examples[k], roots[k], acc[i]);
    }
  }
  std::vector<MethodEvaluation> out;
  for (std::size_t i = 0; i < options.methods.size(); ++i) {
    out.push_back(method_evaluation(options.methods[i], acc[i]));
  }
  return out;
}

}  // namespace glovebake
