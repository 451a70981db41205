#include "evaluation/plan_examples.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include "core/grasp_library.h"
#include "posing/complete.h"
#include "posing/rotation_vector.h"
#include "posing/select_completion.h"

namespace glovebake {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kBins = 256;            // the reach's histogram
constexpr int kCurveSteps = 512;      // the joint curve a grasp's angle is looked up on
constexpr double kCurveMargin = 0.5;  // ... beyond the reach and the examples, times their span

// One driven segment: its examples' values and how fast its error grows away from them.
struct SegmentCoverage {
  std::vector<double> examples;  // used, ascending
  double rate_inside = 0.0, rate_outside = 0.0;
  std::vector<double> loo_mm;  // finite leave-one-out errors
};

double expected_error(const SegmentCoverage& s, std::span<const double> examples, double phi) {
  if (examples.empty()) return 0.0;
  const auto above = std::lower_bound(examples.begin(), examples.end(), phi);
  double d = std::numeric_limits<double>::infinity();
  if (above != examples.end()) d = *above - phi;
  if (above != examples.begin()) d = std::min(d, phi - *(above - 1));
  const bool inside = phi >= examples.front() && phi <= examples.back();
  return (inside ? s.rate_inside : s.rate_outside) * d;
}

// Least squares through the origin of error against distance: Σ e·d / Σ d².
double rate_through_origin(std::span<const double> e, std::span<const double> d) {
  double ed = 0.0, dd = 0.0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    ed += e[i] * d[i];
    dd += d[i] * d[i];
  }
  return dd > 0.0 ? ed / dd : kNaN;
}

SegmentCoverage segment_coverage(const HandModel& model, int n) {
  const SegmentExamples& table = model.tables[std::size_t(n)];
  const std::vector<Eigen::Vector3d> probes = present_reference_mm(model.rig, n);
  const std::vector<double> loo =
      leave_one_out_errors(table, candidate_of(model.completion.segments[std::size_t(n)]), probes);

  SegmentCoverage out;
  std::vector<double> e_in, d_in, e_out, d_out;
  for (std::size_t k = 0; k < table.examples.size(); ++k) {
    const ExampleTransform& ek = table.examples[k];
    if (!(ek.weight > 0.0)) continue;
    out.examples.push_back(ek.phi);
    if (!std::isfinite(loo[k])) continue;
    out.loo_mm.push_back(loo[k]);
    // Where example k lies among the others: the gap its leave-one-out fit had to bridge.
    double below = -std::numeric_limits<double>::infinity();
    double above = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < table.examples.size(); ++j) {
      const ExampleTransform& ej = table.examples[j];
      if (j == k || !(ej.weight > 0.0)) continue;
      if (ej.phi <= ek.phi) below = std::max(below, ej.phi);
      if (ej.phi >= ek.phi) above = std::min(above, ej.phi);
    }
    const double d = std::min(ek.phi - below, above - ek.phi);
    if (!(d > 0.0) || !std::isfinite(d)) continue;  // a tie tells nothing of the rate
    const bool inside = std::isfinite(below) && std::isfinite(above);
    (inside ? e_in : e_out).push_back(loo[k]);
    (inside ? d_in : d_out).push_back(d);
  }
  std::sort(out.examples.begin(), out.examples.end());
  out.rate_inside = rate_through_origin(e_in, d_in);
  out.rate_outside = rate_through_origin(e_out, d_out);
  if (!std::isfinite(out.rate_inside)) out.rate_inside = out.rate_outside;
  if (!std::isfinite(out.rate_outside)) out.rate_outside = out.rate_inside;
  if (!std::isfinite(out.rate_inside)) out.rate_inside = out.rate_outside = 0.0;
  return out;
}

// A sensor while the plan is built: its segments, its reach as a histogram, and the values of
// the grasps chosen so far.
struct SensorState {
  std::vector<SegmentCoverage> segments;
  std::vector<double> centres, weights;  // bins of the reach
  std::vector<double> added;             // suggested values so far

  // Per bin, Σ over segments of the expected error, with `extra` (NaN: none) recorded too.
  std::vector<double> errors(double extra) const {
    std::vector<double> out(centres.size(), 0.0);
    std::vector<double> examples;
    for (const SegmentCoverage& s : segments) {
      examples = s.examples;
      examples.insert(examples.end(), added.begin(), added.end());
      if (std::isfinite(extra)) examples.push_back(extra);
      std::sort(examples.begin(), examples.end());
      for (std::size_t b = 0; b < centres.size(); ++b)
        out[b] += expected_error(s, examples, centres[b]);
    }
    return out;
  }
  // The same weighted by the samples and summed.
  double cost(double extra) const {
    const std::vector<double> e = errors(extra);
    double total = 0.0;
    for (std::size_t b = 0; b < e.size(); ++b) total += weights[b] * e[b];
    return total;
  }
};

// The axis the primary segment turns about over its examples, signed so that it agrees with
// the library's angles of the examples named after library grasps (else so that the examples
// turn positive on average), or zero when the examples do not turn.
Eigen::Vector3d flexion_axis(const SegmentExamples& table, std::size_t joint) {
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  std::vector<Eigen::Vector3d> turns;
  std::vector<double> library_deg;
  for (const ExampleTransform& e : table.examples) {
    if (!(e.weight > 0.0)) continue;
    const Eigen::Vector3d r = rotation_vector::log_rotation(e.motion.rotation);
    scatter += r * r.transpose();
    turns.push_back(r);
    double angle = kNaN;
    for (const ReferenceGrasp& g : reference_grasps())
      if (g.name == e.name) angle = g.angles_deg[joint];
    library_deg.push_back(angle);
  }
  if (!(scatter.trace() > 1e-12)) return Eigen::Vector3d::Zero();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  const Eigen::Vector3d axis = eigen.eigenvectors().col(2);
  double sa = 0.0, sp = 0.0, saa = 0.0, sap = 0.0, mean_turn = 0.0;
  int named = 0;
  for (std::size_t k = 0; k < turns.size(); ++k) {
    const double p = turns[k].dot(axis);
    mean_turn += p;
    if (!std::isfinite(library_deg[k])) continue;
    ++named;
    sa += library_deg[k];
    sp += p;
    saa += library_deg[k] * library_deg[k];
    sap += library_deg[k] * p;
  }
  double sign = mean_turn < 0.0 ? -1.0 : 1.0;
  if (named >= 2) {
    const double covariance = sap - sa * sp / named;
    const double spread = saa - sa * sa / named;
    if (spread > 0.0 && covariance != 0.0) sign = covariance < 0.0 ? -1.0 : 1.0;
  }
  return sign * axis;
}

// A sensor's joint as the model turns it: the angle about its flexion axis (degrees) at evenly
// spaced glove values from half the span below [lo, hi] (the reach and the examples) to half
// above, sampled once for every grasp placed on it.
struct JointCurve {
  std::vector<double> phi, angle_deg;
  double middle = 0.0;  // the examples' mean value
};

JointCurve joint_curve(const SegmentModel& model, const Eigen::Vector3d& axis, double lo, double hi,
                       double middle) {
  const double span = hi > lo ? hi - lo : 1.0;
  const double from = lo - kCurveMargin * span, to = hi + kCurveMargin * span;
  JointCurve curve;
  curve.middle = middle;
  for (int i = 0; i <= kCurveSteps; ++i) {
    const double phi = from + (to - from) * i / kCurveSteps;
    const LocalMotion motion = complete_segment(model, phi);
    curve.phi.push_back(phi);
    curve.angle_deg.push_back(rotation_vector::log_rotation(motion.rotation).dot(axis) * 180.0 /
                              std::numbers::pi);
  }
  return curve;
}

// Where on the sensor the joint reaches `angle_deg`: the crossing of the curve nearest the
// examples' middle; NaN when the curve never gets there (a clamped model beyond its range, or
// an angle past what it extrapolates to).
double place_angle(const JointCurve& curve, double angle_deg) {
  double best = kNaN;
  for (std::size_t i = 1; i < curve.phi.size(); ++i) {
    const double a = curve.angle_deg[i - 1], b = curve.angle_deg[i];
    if (!std::isfinite(a) || b == a || !((a - angle_deg) * (b - angle_deg) <= 0.0)) continue;
    const double at =
        curve.phi[i - 1] + (angle_deg - a) / (b - a) * (curve.phi[i] - curve.phi[i - 1]);
    if (!std::isfinite(best) || std::abs(at - curve.middle) < std::abs(best - curve.middle))
      best = at;
  }
  return best;
}

}  // namespace

ExamplePlan plan_examples(const HandModel& model, std::span<const GloveTake> takes,
                          const PlanOptions& options) {
  const HandRig& rig = model.rig;
  ExamplePlan plan;
  plan.from_takes = !takes.empty();

  std::set<std::string> recorded;
  for (const SegmentExamples& table : model.tables)
    for (const ExampleTransform& e : table.examples) recorded.insert(e.name);

  // A segment's error moves the markers of every segment below it too: errors add along the
  // chain (at most: they may partly cancel), so the hand's mean over its driven segments counts
  // segment n's error once for itself and once for each segment below it.
  std::vector<int> moved(rig.segments.size(), 0);
  int driven_segments = 0;
  for (std::size_t m = 1; m < rig.segments.size(); ++m) {
    if (rig.segments[m].sensor < 0) continue;
    ++driven_segments;
    for (int a = int(m); a > 0; a = rig.segments[std::size_t(a)].parent) ++moved[std::size_t(a)];
  }
  if (driven_segments == 0) return plan;
  const double to_hand = 1.0 / driven_segments;

  std::vector<SensorState> states;
  for (std::size_t s = 0; s < rig.sensors.size(); ++s) {
    SensorPlan sp;
    sp.sensor = int(s);
    sp.name = rig.sensors[s];
    for (std::size_t n = 1; n < rig.segments.size(); ++n)
      if (rig.segments[n].sensor == int(s)) sp.segments.push_back(int(n));
    if (sp.segments.empty()) continue;
    sp.joint_segment = sp.segments.front();
    SensorState state;
    for (int n : sp.segments) {
      SegmentCoverage c = segment_coverage(model, n);
      sp.rate_inside_mm += c.rate_inside;
      sp.rate_outside_mm += c.rate_outside;
      c.rate_inside *= moved[std::size_t(n)] * to_hand;
      c.rate_outside *= moved[std::size_t(n)] * to_hand;
      state.segments.push_back(std::move(c));
    }
    const SegmentCoverage& joint = state.segments.front();
    sp.examples = joint.examples;
    if (sp.examples.empty()) continue;  // calibrate refuses such a model; nothing to plan on

    std::vector<double> values;
    for (const GloveTake& take : takes)
      for (double v : take.channel(s))
        if (std::isfinite(v)) values.push_back(v);
    sp.samples = values.size();
    sp.reach_min =
        values.empty() ? sp.examples.front() : *std::min_element(values.begin(), values.end());
    sp.reach_max =
        values.empty() ? sp.examples.back() : *std::max_element(values.begin(), values.end());

    const int bins = sp.reach_max > sp.reach_min ? kBins : 1;
    const double width = (sp.reach_max - sp.reach_min) / bins;
    state.centres.resize(std::size_t(bins));
    state.weights.assign(std::size_t(bins), values.empty() ? 1.0 / bins : 0.0);
    for (int b = 0; b < bins; ++b) state.centres[std::size_t(b)] = sp.reach_min + (b + 0.5) * width;
    for (double v : values) {
      const int b = width > 0.0 ? std::clamp(int((v - sp.reach_min) / width), 0, bins - 1) : 0;
      state.weights[std::size_t(b)] += 1.0 / double(values.size());
    }
    std::size_t outside = 0;
    for (double v : values) outside += v < sp.examples.front() || v > sp.examples.back();
    sp.outside_fraction = values.empty() ? 0.0 : double(outside) / double(values.size());

    double loo_sum = 0.0;
    int loo_count = 0;
    for (const SegmentCoverage& c : state.segments)
      for (double e : c.loo_mm) loo_sum += e, ++loo_count;
    sp.loo_mm = loo_count > 0 ? loo_sum / loo_count : kNaN;
    const double before = state.cost(kNaN);
    sp.expected_mm = before;

    // The widest stretch of the reach without an example, and its share of the samples.
    std::vector<double> edges = {sp.reach_min};
    for (double x : sp.examples)
      if (x > sp.reach_min && x < sp.reach_max) edges.push_back(x);
    edges.push_back(sp.reach_max);
    for (std::size_t i = 0; i + 1 < edges.size(); ++i) {
      if (edges[i + 1] - edges[i] > sp.widest_gap.hi - sp.widest_gap.lo)
        sp.widest_gap = {edges[i], edges[i + 1], 0.0};
    }
    for (int b = 0; b < bins; ++b) {
      const double c = state.centres[std::size_t(b)];
      if (c > sp.widest_gap.lo && c < sp.widest_gap.hi)
        sp.widest_gap.frame_fraction += state.weights[std::size_t(b)];
    }

    sp.wanted = sp.reach_min;
    for (double c : state.centres) {
      const double gain = before - state.cost(c);
      if (gain > sp.wanted_gain_mm) sp.wanted = c, sp.wanted_gain_mm = gain;
    }
    sp.grid = state.centres;
    sp.density = state.weights;
    sp.error_mm = state.errors(kNaN);
    plan.sensors.push_back(std::move(sp));
    states.push_back(std::move(state));
  }
  // Per sensor, the library joint it measures and the model's curve of it (none: no library
  // angle, or a joint its examples do not turn).
  const auto joints = grasp_joints();
  std::vector<std::size_t> joint_of(plan.sensors.size(), joints.size());
  std::vector<JointCurve> curves(plan.sensors.size());
  for (std::size_t i = 0; i < plan.sensors.size(); ++i) {
    const SensorPlan& sp = plan.sensors[i];
    const std::string& segment = rig.segments[std::size_t(sp.joint_segment)].name;
    const auto j = std::find(joints.begin(), joints.end(), segment);
    if (j == joints.end()) continue;
    const std::size_t joint = std::size_t(j - joints.begin());
    const Eigen::Vector3d axis = flexion_axis(model.tables[std::size_t(sp.joint_segment)], joint);
    if (axis.isZero()) continue;
    joint_of[i] = joint;
    double middle = 0.0;
    for (double x : sp.examples) middle += x;
    middle /= double(sp.examples.size());
    curves[i] = joint_curve(model.completion.segments[std::size_t(sp.joint_segment)], axis,
                            std::min(sp.reach_min, sp.examples.front()),
                            std::max(sp.reach_max, sp.examples.back()), middle);
  }

  // Every library grasp not yet recorded, placed on each sensor.
  struct Candidate {
    const ReferenceGrasp* grasp;
    std::vector<double> values;
  };
  std::vector<Candidate> candidates;
  for (const ReferenceGrasp& g : reference_grasps()) {
    if (recorded.count(std::string(g.name))) {
      plan.recorded.emplace_back(g.name);
      continue;
    }
    Candidate c{&g, std::vector<double>(plan.sensors.size(), kNaN)};
    bool placed = false;
    for (std::size_t i = 0; i < plan.sensors.size(); ++i) {
      if (joint_of[i] == joints.size()) continue;
      c.values[i] = place_angle(curves[i], g.angles_deg[joint_of[i]]);
      placed = placed || std::isfinite(c.values[i]);
    }
    if (placed) {
      candidates.push_back(std::move(c));
    } else {
      plan.unplaced.emplace_back(g.name);
    }
  }

  // Greedy: the grasp that lowers the expected error most, recorded, then the next.
  std::vector<double> cost(states.size());
  for (std::size_t i = 0; i < states.size(); ++i) cost[i] = states[i].cost(kNaN);
  double total = 0.0;
  for (double c : cost) total += c;
  plan.expected_mm = total;
  std::vector<bool> taken(candidates.size(), false);
  const auto evaluate = [&](const Candidate& c) {
    GraspSuggestion s;
    s.name = c.grasp->name;
    s.object = c.grasp->object;
    s.values = c.values;
    s.gains_mm.assign(states.size(), 0.0);
    for (std::size_t i = 0; i < states.size(); ++i) {
      if (!std::isfinite(s.values[i])) continue;
      s.gains_mm[i] = cost[i] - states[i].cost(s.values[i]);
      s.gain_mm += s.gains_mm[i];
    }
    return s;
  };
  for (const Candidate& c : candidates) plan.placed.push_back(evaluate(c));
  for (int round = 0; round < options.suggestions; ++round) {
    int best = -1;
    GraspSuggestion best_suggestion;
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      if (taken[k]) continue;
      GraspSuggestion s = evaluate(candidates[k]);
      if (s.gain_mm >= kMinPlanGainMm && (best < 0 || s.gain_mm > best_suggestion.gain_mm)) {
        best = int(k);
        best_suggestion = std::move(s);
      }
    }
    if (best < 0) break;
    taken[std::size_t(best)] = true;
    for (std::size_t i = 0; i < states.size(); ++i) {
      if (!std::isfinite(best_suggestion.values[i])) continue;
      states[i].added.push_back(best_suggestion.values[i]);
      cost[i] = states[i].cost(kNaN);
    }
    plan.suggestions.push_back(std::move(best_suggestion));
  }
  total = 0.0;
  for (double c : cost) total += c;
  plan.expected_after_mm = total;
  for (std::size_t i = 0; i < states.size(); ++i)
    plan.sensors[i].error_after_mm = states[i].errors(kNaN);
  return plan;
}

}  // namespace glovebake
