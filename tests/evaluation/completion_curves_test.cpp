#include "evaluation/completion_curves.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "posing/example_transforms.h"
#include "tests/posing/helpers.h"

namespace glovebake {
namespace {

using test::chain_rig;

struct Case {
  HandRig rig = chain_rig();
  test::LinearTruth truth;
  std::vector<SegmentExamples> tables;
};

// Two examples on the chord truth (linear reproduces it at every φ) and a third, beyond them,
// rejected (weight 0) on the proximal segment and left out on the distal one.
Case chord_case() {
  Case c;
  std::mt19937 rng(70);
  c.truth = test::chord_truth(c.rig, rng, 0.2, 0.8);
  std::vector<PostureExample> examples = {
      test::truth_example(c.rig, c.truth, "e1", {0.2, 0.2, 0.0}, test::random_placement(rng)),
      test::truth_example(c.rig, c.truth, "e2", {0.8, 0.8, 0.0}, test::random_placement(rng)),
      test::truth_example(c.rig, c.truth, "e3", {1.2, 0.5, 0.0}, test::random_placement(rng))};
  c.tables = example_transforms(c.rig, examples);
  c.tables[1].examples[2].weight = 0.0;
  c.tables[2].examples.pop_back();  // distal: the two chord examples only
  return c;
}

TEST(CompletionCurves, SamplesEachModelOverTheExamplesRangeAndMargin) {
  Case c = chord_case();
  c.tables[1].examples.pop_back();  // here: proximal on the chord examples only, too
  const std::vector<CompletionModel> models = {
      build_completion_model(c.rig, c.tables, CompletionMethod::linear),
      build_completion_model(c.rig, c.tables, CompletionMethod::idw2)};
  CurveOptions options;
  options.samples = 61;
  const std::vector<SegmentCurves> curves = completion_curves(c.rig, c.tables, models, options);
  ASSERT_EQ(curves.size(), 2u);  // the driven segments; the palm has no sensor
  for (const SegmentCurves& s : curves) {
    SCOPED_TRACE(c.rig.segments[s.segment].name);
    EXPECT_EQ(s.sensor, c.rig.segments[s.segment].sensor);
    EXPECT_DOUBLE_EQ(s.used_min, 0.2);
    EXPECT_DOUBLE_EQ(s.used_max, 0.8);
    EXPECT_DOUBLE_EQ(s.phi_min, 0.2 - 0.08 * 0.6);
    EXPECT_DOUBLE_EQ(s.phi_max, 0.8 + 0.08 * 0.6);
    EXPECT_EQ(s.rejected, 0u);
    ASSERT_EQ(s.curves.size(), 2u);
    EXPECT_EQ(s.curves[0].method, CompletionMethod::linear);
    EXPECT_EQ(s.curves[1].method, CompletionMethod::idw2);
    for (const CompletionCurve& curve : s.curves) {
      ASSERT_EQ(curve.phi.size(), 61u);
      ASSERT_EQ(curve.q_wxyz.size(), 61u);
      EXPECT_EQ(curve.phi.front(), s.phi_min);
      EXPECT_DOUBLE_EQ(curve.phi.back(), s.phi_max);
      for (std::size_t i = 1; i < curve.phi.size(); ++i) EXPECT_GT(curve.phi[i], curve.phi[i - 1]);
    }
    // linear is the truth at every sample, extrapolated margins included (sign-blind compare:
    // the curve is in the examples' hemisphere).
    const CompletionCurve& linear = s.curves[0];
    for (std::size_t i = 0; i < linear.phi.size(); ++i) {
      const auto& q = linear.q_wxyz[i];
      const Eigen::Quaterniond truth = c.truth.q(s.segment, linear.phi[i]);
      EXPECT_LT(test::angle_between(Eigen::Quaterniond(q[0], q[1], q[2], q[3]), truth), 1e-9);
    }
    // The examples, in the table's order, at their φ and in the curves' hemisphere.
    ASSERT_EQ(s.examples.size(), 2u);
    EXPECT_EQ(s.examples[0].name, "e1");
    EXPECT_EQ(s.examples[1].phi, 0.8);
    for (const CurveExample& e : s.examples) {
      const auto& q0 = linear.q_wxyz.front();
      const double dot =
          q0[0] * e.q_wxyz[0] + q0[1] * e.q_wxyz[1] + q0[2] * e.q_wxyz[2] + q0[3] * e.q_wxyz[3];
      EXPECT_GT(dot, 0.0);
      EXPECT_FALSE(e.rejected);
    }
  }
}

TEST(CompletionCurves, RejectedExamplesWidenTheRangeButNotTheUsedOne) {
  const Case c = chord_case();
  const std::vector<CompletionModel> models = {
      build_completion_model(c.rig, c.tables, CompletionMethod::linear)};
  const std::vector<SegmentCurves> curves = completion_curves(c.rig, c.tables, models);
  const SegmentCurves& proximal = curves[0];
  EXPECT_EQ(proximal.segment, 1);
  EXPECT_EQ(proximal.rejected, 1u);
  ASSERT_EQ(proximal.examples.size(), 3u);
  EXPECT_TRUE(proximal.examples[2].rejected);
  EXPECT_DOUBLE_EQ(proximal.used_max, 0.8);              // the fit's range
  EXPECT_DOUBLE_EQ(proximal.phi_max, 1.2 + 0.08 * 1.0);  // the axis shows the rejected one
  EXPECT_EQ(proximal.curves[0].phi.size(), 481u);        // the default
}

// q and −q are one rotation: negating every example flips the picture as a whole (the curves
// follow the examples' hemisphere), so curves and examples keep their relation.
TEST(CompletionCurves, NegatedExamplesNegateThePictureAsAWhole) {
  Case c = chord_case();
  const std::vector<CompletionModel> models = {
      build_completion_model(c.rig, c.tables, CompletionMethod::idw1)};
  const std::vector<SegmentCurves> a = completion_curves(c.rig, c.tables, models);
  for (SegmentExamples& t : c.tables) {
    for (ExampleTransform& e : t.examples) e.motion.rotation.coeffs() = -e.motion.rotation.coeffs();
  }
  const std::vector<CompletionModel> flipped = {
      build_completion_model(c.rig, c.tables, CompletionMethod::idw1)};
  const std::vector<SegmentCurves> b = completion_curves(c.rig, c.tables, flipped);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t s = 0; s < a.size(); ++s) {
    for (std::size_t i = 0; i < a[s].curves[0].q_wxyz.size(); ++i) {
      for (int k = 0; k < 4; ++k)
        EXPECT_NEAR(a[s].curves[0].q_wxyz[i][k], -b[s].curves[0].q_wxyz[i][k], 1e-12);
    }
    for (std::size_t e = 0; e < a[s].examples.size(); ++e) {
      for (int k = 0; k < 4; ++k)
        EXPECT_NEAR(a[s].examples[e].q_wxyz[k], -b[s].examples[e].q_wxyz[k], 1e-12);
    }
  }
}

}  // namespace
}  // namespace glovebake
