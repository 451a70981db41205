#include "evaluation/plan_examples.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "core/grasp_library.h"
#include "evaluation/dense_error.h"
#include "importers/read_glove_csv.h"
#include "samples/sample_hand.h"
#include "tests/posing/helpers.h"

namespace glovebake {
namespace {

// The chain rig named as the template's index finger, so library grasps can be placed on it:
// palm → index_prox (s_prox) → index_mid (s_dist).
HandRig index_chain() {
  HandRig rig = test::chain_rig();
  rig.segments[1].name = "index_prox";
  rig.segments[2].name = "index_mid";
  return rig;
}

// A hinge about the rig's z axis through each segment's parent centroid, turning 90°·φ² (deg):
// curved, so the regression line's leave-one-out errors are not zero.
PostureExample hinge_example(const HandRig& rig, const std::string& name, double phi,
                             std::mt19937& rng) {
  const double angle = 0.5 * M_PI * phi * phi;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
  const std::vector<Eigen::Quaterniond> rotations = {Eigen::Quaterniond::Identity(), q, q};
  const std::vector<Eigen::Vector3d> shifts(3, Eigen::Vector3d::Zero());
  return {
      name, {phi, phi, 0.0}, test::posed(rig, rotations, shifts, test::random_placement(rng)), {}};
}

HandModel calibrated(const HandRig& rig, const std::vector<PostureExample>& examples,
                     CompletionMethod method = CompletionMethod::linear) {
  CalibrateOptions options;
  options.method = method;
  return calibrate(rig, examples, options);
}

// Hinge examples at `phis` (named e0, e1, ...), calibrated with `method`.
HandModel hinge_model(const HandRig& rig, const std::vector<double>& phis, unsigned seed,
                      CompletionMethod method = CompletionMethod::linear) {
  std::mt19937 rng(seed);
  std::vector<PostureExample> examples;
  for (double phi : phis)
    examples.push_back(hinge_example(rig, "e" + std::to_string(examples.size()), phi, rng));
  return calibrated(rig, examples, method);
}

// A take sweeping both flexion sensors evenly over [lo, hi].
GloveTake sweep(const HandRig& rig, double lo, double hi, int frames) {
  GloveTake take;
  take.sensors = rig.sensors;
  for (int f = 0; f < frames; ++f) take.times_s.push_back(f * 0.01);
  take.values.resize(3 * std::size_t(frames), 0.0);
  for (int f = 0; f < frames; ++f) {
    const double phi = lo + (hi - lo) * f / (frames - 1);
    take.values[std::size_t(f)] = phi;
    take.values[std::size_t(frames + f)] = phi;
  }
  return take;
}

TEST(PlanExamples, AsksForTheRangeTheExamplesMiss) {
  // Examples over [0, 0.5] of a take that sweeps [0, 1]: half of the take is beyond them, the
  // widest gap is [0.5, 1], and the grasp to record next lies there.
  const HandRig rig = index_chain();
  const HandModel model = hinge_model(rig, {0.0, 0.1, 0.2, 0.3, 0.4, 0.5}, 7);
  const std::vector<GloveTake> takes = {sweep(rig, 0.0, 1.0, 1001)};
  const ExamplePlan plan = plan_examples(model, takes);

  ASSERT_EQ(plan.sensors.size(), 2u);  // s_spare drives nothing
  const SensorPlan& prox = plan.sensors[0];
  EXPECT_EQ(prox.name, "s_prox");
  EXPECT_EQ(prox.segments, std::vector<int>{1});
  EXPECT_EQ(prox.samples, 1001u);
  EXPECT_DOUBLE_EQ(prox.reach_min, 0.0);
  EXPECT_DOUBLE_EQ(prox.reach_max, 1.0);
  ASSERT_EQ(prox.examples.size(), 6u);
  EXPECT_NEAR(prox.examples.back(), 0.5, 1e-12);
  EXPECT_NEAR(prox.outside_fraction, 0.5, 1e-3);  // 500 of the 1001 samples are above 0.5
  EXPECT_NEAR(prox.widest_gap.lo, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(prox.widest_gap.hi, 1.0);
  EXPECT_NEAR(prox.widest_gap.frame_fraction, 0.5, 0.01);
  EXPECT_GT(prox.rate_outside_mm, 0.0);
  EXPECT_GT(prox.expected_mm, 0.0);
  EXPECT_GT(prox.wanted, 0.5);  // the one best new example is beyond the examples
  EXPECT_GT(prox.wanted_gain_mm, 0.0);
  EXPECT_LE(prox.wanted_gain_mm, prox.expected_mm);

  // Nothing in the library was recorded; the first suggestion reads above 0.5 on s_prox and
  // lowers the expected error, and each later one lowers it less.
  EXPECT_TRUE(plan.recorded.empty());
  ASSERT_FALSE(plan.suggestions.empty());
  EXPECT_GT(plan.suggestions[0].values[0], 0.5);
  EXPECT_LT(plan.expected_after_mm, plan.expected_mm);
  double sum = 0.0;
  for (std::size_t k = 0; k < plan.suggestions.size(); ++k) {
    const GraspSuggestion& s = plan.suggestions[k];
    EXPECT_GT(s.gain_mm, 0.0);
    if (k > 0) {
      EXPECT_LE(s.gain_mm, plan.suggestions[k - 1].gain_mm + 1e-12);
    }
    double parts = 0.0;
    for (double g : s.gains_mm) parts += g;
    EXPECT_NEAR(parts, s.gain_mm, 1e-12);
    sum += s.gain_mm;
  }
  EXPECT_NEAR(plan.expected_mm - plan.expected_after_mm, sum, 1e-9);
  // The after curve never lies above the current one.
  for (std::size_t b = 0; b < prox.grid.size(); ++b)
    EXPECT_LE(prox.error_after_mm[b], prox.error_mm[b] + 1e-12) << b;
}

TEST(PlanExamples, PlacesAGraspWhereTheModelsJointReachesItsAngle) {
  // The hinge turns 90°·φ²; the fitted joint (auto) crosses a library angle where the truth
  // does.
  const HandRig rig = index_chain();
  std::vector<double> phis;
  for (int k = 0; k <= 10; ++k) phis.push_back(0.1 * k);
  const HandModel model = hinge_model(rig, phis, 8, CompletionMethod::automatic);
  const ExamplePlan plan = plan_examples(model, {});
  ASSERT_EQ(plan.placed.size(), reference_grasps().size());  // none recorded, all placed
  int checked = 0;
  for (const GraspSuggestion& s : plan.placed) {
    const auto g = std::find_if(reference_grasps().begin(), reference_grasps().end(),
                                [&](const ReferenceGrasp& r) { return r.name == s.name; });
    ASSERT_NE(g, reference_grasps().end());
    const double angle = g->angles_deg[5];  // index_prox
    if (!(angle > 5.0 && angle < 85.0)) continue;
    EXPECT_NEAR(s.values[0], std::sqrt(angle / 90.0), 0.01) << s.name;
    ++checked;
  }
  EXPECT_GE(checked, 15);
}

TEST(PlanExamples, ExamplesThatExplainEveryValueAskForNothing) {
  // The regression line's truth (up to the normalisation of q): leave-one-out errors of a few
  // micrometres, so no grasp lowers the expected error by kMinPlanGainMm.
  const HandRig rig = index_chain();
  std::mt19937 rng(9);
  const test::LinearTruth truth = test::chord_truth(rig, rng, 0.0, 1.0);
  std::vector<PostureExample> examples;
  for (int k = 0; k <= 4; ++k) {
    const double phi = 0.25 * k;
    examples.push_back(test::truth_example(rig, truth, "e" + std::to_string(k), {phi, phi, 0.0},
                                           test::random_placement(rng)));
  }
  const HandModel model = calibrated(rig, examples);
  const std::vector<GloveTake> takes = {sweep(rig, 0.0, 1.0, 101)};
  const ExamplePlan plan = plan_examples(model, takes);
  EXPECT_GT(plan.expected_mm, 0.0);
  EXPECT_LT(plan.expected_mm, kMinPlanGainMm);
  EXPECT_TRUE(plan.suggestions.empty());
}

TEST(PlanExamples, WithoutTakesOnlyTheGapsBetweenExamplesCount) {
  const HandRig rig = index_chain();
  const ExamplePlan plan = plan_examples(hinge_model(rig, {0.0, 0.1, 0.2, 0.8, 0.9, 1.0}, 10), {});
  EXPECT_FALSE(plan.from_takes);
  const SensorPlan& prox = plan.sensors[0];
  EXPECT_EQ(prox.samples, 0u);
  EXPECT_DOUBLE_EQ(prox.outside_fraction, 0.0);
  EXPECT_NEAR(prox.reach_min, 0.0, 1e-12);
  EXPECT_NEAR(prox.reach_max, 1.0, 1e-12);
  EXPECT_NEAR(prox.widest_gap.lo, 0.2, 1e-12);
  EXPECT_NEAR(prox.widest_gap.hi, 0.8, 1e-12);
  EXPECT_NEAR(prox.widest_gap.frame_fraction, 0.6, 0.01);  // the reach's span, uniformly
  EXPECT_NEAR(prox.wanted, 0.5, 0.01);                     // the gap's middle halves it
}

TEST(PlanExamples, OnTheSampleHandRemovedHighFlexionGraspsAreAskedFor) {
  // The sample calibrated without its four most flexed grasps: the index PIP's examples stop
  // well short of what fist_to_open reaches, and plan asks first for a grasp that flexes it
  // beyond them. Where it places the removed grasps is close to where they were recorded.
  const SampleHand hand{SampleOptions{}};
  const std::set<std::string> removed = {"fist", "cylinder_30_power", "lateral_pinch", "hook"};
  std::vector<PostureExample> kept;
  std::vector<const SampleExample*> left_out;
  for (const SampleExample& e : hand.examples()) {
    if (removed.count(e.example.name)) {
      left_out.push_back(&e);
    } else {
      kept.push_back(e.example);
    }
  }
  ASSERT_EQ(left_out.size(), 4u);
  CalibrateOptions options;  // auto, rejecting negatives: what calibrate does by default
  options.reject = RejectMode::automatic;
  const HandModel full = calibrate(
      hand.rig(),
      [&] {
        std::vector<PostureExample> all;
        for (const SampleExample& e : hand.examples()) all.push_back(e.example);
        return all;
      }(),
      options);
  const HandModel model = calibrate(hand.rig(), kept, options);
  const std::vector<GloveTake> takes = {
      select_sensors(hand.fist_to_open().glove, hand.rig().sensors, "fist_to_open")};

  const ExamplePlan plan = plan_examples(model, takes);
  const ExamplePlan full_plan = plan_examples(full, takes);
  const int index_pip = hand.rig().find_sensor("index_pip");
  const auto at = [&](const ExamplePlan& p) {
    for (std::size_t i = 0; i < p.sensors.size(); ++i)
      if (p.sensors[i].sensor == index_pip) return i;
    return p.sensors.size();
  };
  const std::size_t i = at(plan);
  ASSERT_LT(i, plan.sensors.size());
  const SensorPlan& pip = plan.sensors[i];
  EXPECT_GT(pip.outside_fraction, full_plan.sensors[at(full_plan)].outside_fraction);
  EXPECT_GT(pip.expected_mm, full_plan.sensors[at(full_plan)].expected_mm);
  EXPECT_GT(pip.wanted, pip.examples.back());

  ASSERT_FALSE(plan.suggestions.empty());
  const GraspSuggestion& first = plan.suggestions[0];
  EXPECT_GT(first.values[i], pip.examples.back()) << first.name;
  const auto grasp = std::find_if(reference_grasps().begin(), reference_grasps().end(),
                                  [&](const ReferenceGrasp& g) { return g.name == first.name; });
  ASSERT_NE(grasp, reference_grasps().end());
  EXPECT_GE(grasp->angles_deg[6], 80.0) << first.name;  // index_mid: a strongly flexed PIP

  // The removed grasps are library grasps, no longer recorded: those suggested are placed on
  // the index PIP within a tenth of the sensor's reach of where the sample recorded them.
  const double span = pip.reach_max - pip.reach_min;
  int checked = 0;
  for (const GraspSuggestion& s : plan.suggestions) {
    for (const SampleExample* e : left_out) {
      if (e->example.name != s.name) continue;
      EXPECT_NEAR(s.values[i], e->example.phi[std::size_t(index_pip)], 0.1 * span) << s.name;
      ++checked;
    }
  }
  EXPECT_GE(checked, 1);
  for (const std::string& name : removed)
    EXPECT_EQ(std::count(plan.recorded.begin(), plan.recorded.end(), name), 0) << name;
  EXPECT_EQ(full_plan.recorded.size(), 16u);
}

// The plan against the sample's truth: each of the four removed grasps, recorded again, lowers
// the true error over fist_to_open, and plan counts each as worth recording and places it beyond
// the index PIP examples left. The figures (docs/method.md, "Choosing the next grasps") are
// printed: how the plan's expected gains compare with the true ones.
TEST(PlanExamples, OnTheSampleHandEveryRemovedGraspLowersTheTrueError) {
  const SampleHand hand{SampleOptions{}};
  const std::vector<std::string> removed = {"cylinder_30_power", "fist", "hook", "lateral_pinch"};
  std::vector<PostureExample> kept;
  std::map<std::string, PostureExample> left_out;
  for (const SampleExample& e : hand.examples()) {
    if (std::count(removed.begin(), removed.end(), e.example.name)) {
      left_out[e.example.name] = e.example;
    } else {
      kept.push_back(e.example);
    }
  }
  CalibrateOptions options;
  options.reject = RejectMode::automatic;
  const HandModel base = calibrate(hand.rig(), kept, options);
  const SampleTake& take = hand.fist_to_open();
  const GloveTake glove = select_sensors(take.glove, hand.rig().sensors, "fist_to_open");
  std::vector<DensePosture> frames(glove.frame_count());
  for (std::size_t f = 0; f < frames.size(); ++f) {
    for (std::size_t s = 0; s < glove.sensor_count(); ++s) frames[f].phi.push_back(glove.at(f, s));
    for (std::size_t m = 0; m < hand.rig().marker_names.size(); ++m)
      frames[f].truth_mm.push_back(take.true_markers.at(f, m));
  }
  const ExamplePlan plan = plan_examples(base, std::vector<GloveTake>{glove});
  const DenseError before = dense_error(hand.rig(), base.completion, frames);
  const double before_mm = before.all.mean_mm;
  const std::vector<double>& segment_before = before.segment_mean_mm;
  const int index_pip = hand.rig().find_sensor("index_pip");
  std::size_t pip = 0;
  while (plan.sensors[pip].sensor != index_pip) ++pip;

  std::printf("fist_to_open without %zu grasps: true mean error %.2f mm, expected %.2f mm\n",
              removed.size(), before_mm, plan.expected_mm);
  for (const std::string& name : removed) {
    std::vector<PostureExample> with = kept;
    with.push_back(left_out.at(name));
    const HandModel model = calibrate(hand.rig(), with, options);
    const DenseError after = dense_error(hand.rig(), model.completion, frames);
    const double true_gain_mm = before_mm - after.all.mean_mm;
    std::size_t most = 1;  // the segment whose true error fell most
    for (std::size_t n = 1; n < after.segment_mean_mm.size(); ++n)
      if (segment_before[n] - after.segment_mean_mm[n] >
          segment_before[most] - after.segment_mean_mm[most])
        most = n;
    const auto placed = std::find_if(plan.placed.begin(), plan.placed.end(),
                                     [&](const GraspSuggestion& g) { return g.name == name; });
    ASSERT_NE(placed, plan.placed.end()) << name;
    std::printf(
        "  %-18s true gain %.2f mm (most on %s: %.1f mm), expected gain %.2f mm, index_pip %.1f "
        "(recorded %.1f)\n",
        name.c_str(), true_gain_mm, hand.rig().segments[most].name.c_str(),
        segment_before[most] - after.segment_mean_mm[most], placed->gain_mm, placed->values[pip],
        left_out.at(name).phi[std::size_t(index_pip)]);
    EXPECT_GT(true_gain_mm, 0.0) << name;
    EXPECT_GE(placed->gain_mm, kMinPlanGainMm) << name;
    EXPECT_GT(placed->values[pip], plan.sensors[pip].examples.back()) << name;
  }
}

}  // namespace
}  // namespace glovebake
