#include "posing/coverage.h"

#include <cassert>
#include <cmath>

#include "posing/select_completion.h"

namespace glovebake {

SpreadModel spread_model(const HandModel& model) {
  const HandRig& rig = model.rig;
  SpreadModel out;
  out.segments.resize(rig.segments.size());
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    const SegmentExamples& table = model.tables[n];
    SegmentSpread& s = out.segments[n];
    s.sensor = table.sensor;
    s.origin_mm = table.origin_mm;
    s.coupled_sensors = table.coupled_sensors;
    if (table.sensor < 0) continue;
    s.probes = present_reference_mm(rig, int(n));
    const SegmentModel& full = model.completion.segments[n];
    const CompletionCandidate candidate = candidate_of(full);
    int used = 0;
    for (const ExampleTransform& e : table.examples) used += e.weight > 0.0;
    if (used < 2) continue;
    SegmentExamples rest = table;
    for (std::size_t k = 0; k < table.examples.size(); ++k) {
      if (!(table.examples[k].weight > 0.0)) continue;
      rest.examples[k].weight = 0.0;
      s.without.push_back(build_candidate_model(rest, full.parent, candidate, full.extrapolation));
      rest.examples[k].weight = table.examples[k].weight;
    }
  }
  return out;
}

void completion_spread_mm(const SpreadModel& spread, const HandModel& model,
                          std::span<const double> phi, std::span<double> out) {
  const HandRig& rig = model.rig;
  assert(spread.segments.size() == rig.segments.size() && out.size() == rig.segments.size());
  std::vector<double> squared(rig.segments.size(), 0.0);  // parents come first
  ExampleTransform at;
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    const SegmentSpread& s = spread.segments[n];
    double local = 0.0;
    if (s.sensor >= 0 && s.without.size() >= 2) {
      at.phi = phi[std::size_t(s.sensor)];
      at.coupled_phi.clear();
      for (int c : s.coupled_sensors) at.coupled_phi.push_back(phi[std::size_t(c)]);
      const LocalMotion full = complete_at_example(model.completion.segments[n], at);
      for (const SegmentModel& m : s.without) {
        const double d =
            motion_distance_mm(complete_at_example(m, at), full, s.origin_mm, s.probes);
        local += d * d;
      }
      const double k = double(s.without.size());
      local *= (k - 1.0) / k;
    }
    const int parent = rig.segments[n].parent;
    squared[n] = local + (parent >= 0 ? squared[std::size_t(parent)] : 0.0);
    out[n] = std::sqrt(squared[n]);
  }
}

}  // namespace glovebake
