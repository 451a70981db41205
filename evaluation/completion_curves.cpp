#include "evaluation/completion_curves.h"

#include <Eigen/Core>
#include <algorithm>
#include <cassert>
#include <limits>

namespace glovebake {
namespace {

std::array<double, 4> wxyz_in_hemisphere(const Eigen::Quaterniond& q,
                                         const Eigen::Vector4d& reference) {
  Eigen::Vector4d c = q.coeffs();  // x y z w
  if (c.dot(reference) < 0) c = -c;
  return {c[3], c[0], c[1], c[2]};
}

SegmentCurves segment_curves(const HandRig& rig, const SegmentExamples& table,
                             std::span<const CompletionModel> models, int n,
                             const CurveOptions& options) {
  SegmentCurves out;
  out.segment = n;
  out.sensor = rig.segments[n].sensor;
  // [lo, hi]: the used examples' range; the shown range also covers the rejected ones.
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, all_lo = lo, all_hi = hi;
  Eigen::Vector4d reference = Eigen::Vector4d::Zero();
  for (const ExampleTransform& e : table.examples) {
    all_lo = std::min(all_lo, e.phi);
    all_hi = std::max(all_hi, e.phi);
    if (e.weight == 0.0) {
      ++out.rejected;
      continue;
    }
    lo = std::min(lo, e.phi);
    hi = std::max(hi, e.phi);
    reference += e.motion.rotation.coeffs();
  }
  const double span = all_hi > all_lo ? all_hi - all_lo : 1.0;
  const double x0 = all_lo - options.margin * span, x1 = all_hi + options.margin * span;
  out.phi_min = x0;
  out.phi_max = x1;
  out.used_min = lo;
  out.used_max = hi;

  for (const CompletionModel& model : models) {
    const SegmentModel& sm = model.segments[n];
    CompletionCurve curve;
    curve.method = model.method;
    curve.segment_method = sm.method();
    curve.phi.reserve(std::size_t(options.samples));
    curve.q_wxyz.reserve(std::size_t(options.samples));
    for (int i = 0; i < options.samples; ++i) {
      const double phi = x0 + (x1 - x0) * i / (options.samples - 1);
      curve.phi.push_back(phi);
      curve.q_wxyz.push_back(wxyz_in_hemisphere(complete_segment(sm, phi).rotation, reference));
    }
    out.curves.push_back(std::move(curve));
  }
  for (const ExampleTransform& e : table.examples) {
    out.examples.push_back(
        {e.name, e.phi, wxyz_in_hemisphere(e.motion.rotation, reference), e.weight == 0.0});
  }
  return out;
}

}  // namespace

std::vector<SegmentCurves> completion_curves(const HandRig& rig,
                                             std::span<const SegmentExamples> tables,
                                             std::span<const CompletionModel> models,
                                             const CurveOptions& options) {
  assert(tables.size() == rig.segments.size() && options.samples >= 2);
  std::vector<SegmentCurves> out;
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    if (rig.segments[n].sensor < 0) continue;
    out.push_back(segment_curves(rig, tables[n], models, int(n), options));
  }
  return out;
}

}  // namespace glovebake
