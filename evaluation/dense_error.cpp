#include "evaluation/dense_error.h"

#include <algorithm>
#include <cassert>
#include <limits>

#include "core/motion.h"
#include "posing/pose.h"
#include "samples/sample_random.h"

namespace glovebake {

std::vector<DensePosture> dense_postures(const SampleHand& hand, int count, std::uint64_t seed,
                                         std::uint64_t stream, PostureDraw draw) {
  assert(count >= 0);
  auto rng = sample_random::stream(seed, stream);
  std::vector<DensePosture> out(static_cast<std::size_t>(count));
  for (DensePosture& p : out) {
    const HandPosture posture =
        draw == PostureDraw::free ? hand.free_posture(rng) : hand.random_posture(rng);
    const std::vector<double> approach = hand.random_approach(rng);
    p.phi = hand.glove_counts(posture, rng, approach);
    p.truth_mm = hand.true_markers_mm(posture);
  }
  return out;
}

DenseError dense_error(const HandRig& rig, const CompletionModel& model,
                       std::span<const DensePosture> postures) {
  assert(model.segments.size() == rig.segments.size());
  const std::size_t segments = rig.segments.size();
  std::vector<RigidMotion> world(segments);
  std::vector<double> errors_mm;
  errors_mm.reserve(postures.size() * rig.marker_names.size());
  DenseError out;
  out.segment_mean_mm.assign(segments, 0.0);
  out.segment_max_mm.assign(segments, 0.0);
  std::vector<double> segment_count(segments, 0.0);
  for (const DensePosture& p : postures) {
    pose_frame(model, p.phi, world);  // root = identity: the forearm stays in the rig frame
    for (std::size_t n = 0; n < segments; ++n) {
      for (int m : rig.segments[n].markers) {
        const double e = (world[n].apply(rig.reference_mm[m]) - p.truth_mm[m]).norm();
        errors_mm.push_back(e);
        out.segment_mean_mm[n] += e;
        out.segment_max_mm[n] = std::max(out.segment_max_mm[n], e);
        segment_count[n] += 1.0;
      }
    }
  }
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t n = 0; n < segments; ++n) {
    if (segment_count[n] > 0) {
      out.segment_mean_mm[n] /= segment_count[n];
    } else {
      out.segment_mean_mm[n] = out.segment_max_mm[n] = kNaN;
    }
  }
  out.all = summarise(errors_mm);
  return out;
}

}  // namespace glovebake
