#include "evaluation/evaluate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "core/errors.h"
#include "tests/posing/helpers.h"

namespace glovebake {
namespace {

using test::chain_rig;

const EvaluateOptions kAll;  // idw1, idw2, linear

TEST(Evaluate, ChordTruthIsReproducedByLinearAndInsideTheRangeByIdw1) {
  // Two examples on the truth's chord: the regression line through them is the truth, so
  // `linear` reproduces every unseen posture; with two examples idw1's weights are the linear
  // interpolation weights between them, so idw1 is exact inside [φ1, φ2] and idw2 is not.
  const HandRig rig = chain_rig();
  std::mt19937 rng(40);
  const test::LinearTruth truth = test::chord_truth(rig, rng, 0.2, 0.8);
  const std::vector<PostureExample> examples = {
      test::truth_example(rig, truth, "e1", {0.2, 0.2, 0.0}, test::random_placement(rng)),
      test::truth_example(rig, truth, "e2", {0.8, 0.8, 0.0}, test::random_placement(rng))};
  const std::vector<PostureExample> inside = {
      test::truth_example(rig, truth, "h1", {0.5, 0.45, 0.0}, test::random_placement(rng)),
      test::truth_example(rig, truth, "h2", {0.3, 0.7, 0.0}, test::random_placement(rng))};
  const std::vector<PostureExample> outside = {
      test::truth_example(rig, truth, "h3", {1.3, -0.2, 0.0}, test::random_placement(rng))};

  const std::vector<MethodEvaluation> in = evaluate(rig, examples, inside, kAll);
  ASSERT_EQ(in.size(), 3u);
  EXPECT_EQ(in[0].method, CompletionMethod::idw1);
  EXPECT_EQ(in[2].method, CompletionMethod::linear);
  EXPECT_EQ(in[2].error.count, 20u);
  EXPECT_LT(in[2].error.max_mm, 1e-6);
  EXPECT_LT(in[0].error.max_mm, 1e-6);
  EXPECT_GT(in[1].error.mean_mm, 1e-3);
  ASSERT_EQ(in[1].posture_mean_mm.size(), 2u);
  ASSERT_EQ(in[1].segment_mean_mm.size(), 3u);
  EXPECT_LT(in[1].segment_mean_mm[0], 1e-9);  // the root is placed from its own markers

  const std::vector<MethodEvaluation> out = evaluate(rig, examples, outside, kAll);
  EXPECT_LT(out[2].error.max_mm, 1e-6);
  EXPECT_GT(out[0].error.mean_mm, 1e-3);

  // Held-out postures equal to the examples: exact for every method.
  for (const MethodEvaluation& m : evaluate(rig, examples, examples, kAll)) {
    EXPECT_LT(m.error.max_mm, 1e-9) << method_name(m.method);
  }
}

TEST(Evaluate, StatisticsAreOverAllComparedMarkers) {
  // One held-out posture whose distal markers are displaced by known amounts.
  const HandRig rig = chain_rig();
  std::mt19937 rng(41);
  const test::LinearTruth truth = test::chord_truth(rig, rng, 0.0, 1.0);
  const std::vector<PostureExample> examples = {
      test::truth_example(rig, truth, "e1", {0.0, 0.0, 0.0}, Eigen::Isometry3d::Identity()),
      test::truth_example(rig, truth, "e2", {1.0, 1.0, 0.0}, Eigen::Isometry3d::Identity())};
  PostureExample h =
      test::truth_example(rig, truth, "h", {0.25, 0.75, 0.0}, test::random_placement(rng));
  h.markers_mm[7] += Eigen::Vector3d(3, 0, 0);
  h.markers_mm[8] += Eigen::Vector3d(0, 0, -1);
  h.markers_mm[9] = Eigen::Vector3d::Constant(std::nan(""));  // skipped
  EvaluateOptions linear_only;
  linear_only.methods = {CompletionMethod::linear};
  const std::vector<MethodEvaluation> r = evaluate(rig, examples, std::vector{h}, linear_only);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].error.count, 9u);
  EXPECT_NEAR(r[0].error.mean_mm, 4.0 / 9.0, 1e-6);
  EXPECT_NEAR(r[0].error.median_mm, 0.0, 1e-6);
  EXPECT_NEAR(r[0].error.max_mm, 3.0, 1e-6);
  EXPECT_NEAR(r[0].segment_mean_mm[2], 2.0, 1e-6);
  EXPECT_NEAR(r[0].segment_mean_mm[1], 0.0, 1e-6);
}

// Slide truth: constant rotation per segment, t linear in φ, so `linear` is exact for any
// number of examples.
struct SlideData {
  HandRig rig = chain_rig();
  test::LinearTruth truth;
  std::vector<PostureExample> examples;
  std::mt19937 rng{42};

  SlideData() {
    for (int n = 0; n < 3; ++n) {
      const Eigen::Quaterniond q = test::random_rotation(rng, 0.7);
      truth.a.push_back(Eigen::Vector4d::Zero());
      truth.b.push_back(Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()));
      truth.c.push_back(Eigen::Vector3d(1.0, -0.5, 0.8));
      truth.d.push_back(test::random_vector(rng, 2.0));
    }
    for (int k = 0; k < 6; ++k) {
      const double phi = 0.2 * k;
      examples.push_back(test::truth_example(rig, truth, "k" + std::to_string(k),
                                             {phi, 1.0 - phi, 0.0}, test::random_placement(rng)));
    }
  }

  // Example k with its distal turned 5° further (a rigid change: zero fit residual).
  void perturb(int k) {
    std::vector<Eigen::Quaterniond> q(3);
    std::vector<Eigen::Vector3d> t(3);
    const std::vector<double>& phi = examples[k].phi;
    for (int n = 0; n < 3; ++n) {
      const double x = n ? phi[rig.segments[n].sensor] : 0.0;
      q[n] = truth.q(n, x);
      t[n] = truth.t(n, x);
    }
    q[2] = q[2] * Eigen::Quaterniond(Eigen::AngleAxisd(5 * M_PI / 180, Eigen::Vector3d::UnitZ()));
    examples[k].markers_mm = test::posed(rig, q, t, test::random_placement(rng));
  }
};

TEST(Evaluate, LeaveOneOutOnExactDataIsExactForLinear) {
  SlideData data;
  const std::vector<MethodEvaluation> r = evaluate_leave_one_out(data.rig, data.examples, kAll);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_LT(r[2].error.max_mm, 1e-6);
  ASSERT_EQ(r[2].posture_mean_mm.size(), 6u);
  EXPECT_EQ(r[2].error.count, 60u);
  // idw cannot reproduce a linear slide from neighbours on one side (the end examples).
  EXPECT_GT(r[0].error.max_mm, 1e-3);
}

TEST(Evaluate, PerturbedExampleStandsOutAndOrdersTheMethods) {
  SlideData data;
  data.perturb(2);  // φ = 0.4
  // Leave-one-out, linear: the perturbed example is predicted from exact ones, so its error is
  // the full perturbation; elsewhere it enters only with its leverage (< 1).
  const std::vector<MethodEvaluation> loo = evaluate_leave_one_out(data.rig, data.examples, kAll);
  const std::vector<double>& per_posture = loo[2].posture_mean_mm;
  EXPECT_EQ(std::max_element(per_posture.begin(), per_posture.end()) - per_posture.begin(), 2);
  EXPECT_GT(per_posture[2], 0.5);
  EXPECT_LT(loo[2].segment_mean_mm[1], 1e-6);  // only the distal was perturbed

  // A held-out posture right next to the perturbed example: idw2 leans on it most (weight
  // ≈ 0.97), idw1 less (≈ 0.75), the regression least (leverage ≈ 0.18).
  const PostureExample near = test::truth_example(data.rig, data.truth, "near", {0.42, 0.58, 0.0},
                                                  test::random_placement(data.rng));
  const std::vector<MethodEvaluation> r =
      evaluate(data.rig, data.examples, std::vector{near}, kAll);
  EXPECT_GT(r[1].error.mean_mm, r[0].error.mean_mm);
  EXPECT_GT(r[0].error.mean_mm, r[2].error.mean_mm);
  EXPECT_GT(r[2].error.mean_mm, 1e-3);
}

TEST(Evaluate, RejectsTooFewExamplesAndBadHeldOutPostures) {
  SlideData data;
  EXPECT_THROW(evaluate_leave_one_out(data.rig, std::span(data.examples).first(1), kAll),
               SettingsError);
  PostureExample bad = data.examples[0];
  bad.name = "held";
  bad.phi[0] = std::nan("");
  try {
    evaluate(data.rig, data.examples, std::vector{bad}, kAll);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "held");
    EXPECT_EQ(e.place(), "sensor s_prox");
  }
}

}  // namespace
}  // namespace glovebake
