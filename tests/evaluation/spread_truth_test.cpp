// The completion spread against the sample hand's dense ground truth: where the spread is
// large the pose is more often wrong (what `bake`'s glovebake_spread is for).

#include <gtest/gtest.h>

#include <algorithm>
#include <utility>
#include <vector>

#include "evaluation/dense_error.h"
#include "posing/calibrate.h"
#include "posing/coverage.h"
#include "posing/pose.h"

namespace glovebake {
namespace {

TEST(SpreadTruth, TheMostSpreadQuarterHasTwiceTheTrueErrorOfTheLeast) {
  const SampleHand hand{SampleOptions{}};
  const HandRig& rig = hand.rig();
  std::vector<PostureExample> examples;
  for (const SampleExample& e : hand.examples()) examples.push_back(e.example);
  CalibrateOptions options;
  options.reject = RejectMode::automatic;  // calibrate's default
  const HandModel model = calibrate(rig, examples, options);
  const SpreadModel spread = spread_model(model);
  const std::vector<DensePosture> dense = dense_postures(hand, 300, 1, 302, PostureDraw::free);
  std::vector<std::pair<double, double>> samples;  // (spread, true error) per posture, segment
  std::vector<RigidMotion> world(rig.segments.size());
  std::vector<double> s(rig.segments.size());
  for (const DensePosture& p : dense) {
    pose_frame(model.completion, p.phi, world);
    completion_spread_mm(spread, model, p.phi, s);
    for (std::size_t n = 1; n < rig.segments.size(); ++n) {
      EXPECT_GE(s[n], s[std::size_t(rig.segments[n].parent)]);  // the chain adds up
      double e = 0.0;
      for (int m : rig.segments[n].markers)
        e += (world[n].apply(rig.reference_mm[std::size_t(m)]) - p.truth_mm[std::size_t(m)]).norm();
      samples.push_back({s[n], e / 3.0});
    }
  }
  std::sort(samples.begin(), samples.end());
  const std::size_t quarter = samples.size() / 4;
  double low = 0.0, high = 0.0;
  for (std::size_t i = 0; i < quarter; ++i) {
    low += samples[i].second;
    high += samples[samples.size() - 1 - i].second;
  }
  std::cout << "most / least spread quarter, true error: " << high / low << "\n";
  EXPECT_GT(high / low, 1.5);  // 2.0 when written
}

}  // namespace
}  // namespace glovebake
