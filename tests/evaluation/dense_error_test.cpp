#include "evaluation/dense_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "posing/example_transforms.h"
#include "tests/posing/helpers.h"

namespace glovebake {
namespace {

using test::chain_rig;

// A dense posture of the chord truth: glove vector phi, true markers with the root at the
// identity (dense_error poses the root there).
DensePosture truth_posture(const HandRig& rig, const test::LinearTruth& truth,
                           const std::vector<double>& phi) {
  return {phi, test::truth_example(rig, truth, "p", phi, Eigen::Isometry3d::Identity()).markers_mm};
}

struct ChordCase {
  HandRig rig = chain_rig();
  test::LinearTruth truth;
  std::vector<PostureExample> examples;
  std::vector<SegmentExamples> tables;
};

// Two examples on the truth's chord, each captured at its own placement: the regression line
// through them is the truth (linear is exact everywhere), and idw at an example's own glove
// vector returns that example.
ChordCase chord_case() {
  ChordCase c;
  std::mt19937 rng(50);
  c.truth = test::chord_truth(c.rig, rng, 0.2, 0.8);
  c.examples = {
      test::truth_example(c.rig, c.truth, "e1", {0.2, 0.2, 0.0}, test::random_placement(rng)),
      test::truth_example(c.rig, c.truth, "e2", {0.8, 0.8, 0.0}, test::random_placement(rng))};
  c.tables = example_transforms(c.rig, c.examples);
  return c;
}

TEST(DenseError, ZeroForAModelOnItsOwnExamples) {
  const ChordCase c = chord_case();
  std::vector<DensePosture> own;
  for (const PostureExample& e : c.examples) own.push_back(truth_posture(c.rig, c.truth, e.phi));
  for (CompletionMethod method :
       {CompletionMethod::idw1, CompletionMethod::idw2, CompletionMethod::linear}) {
    const DenseError error =
        dense_error(c.rig, build_completion_model(c.rig, c.tables, method), own);
    EXPECT_EQ(error.all.count, own.size() * c.rig.marker_names.size());
    EXPECT_LT(error.all.max_mm, 1e-9) << method_name(method);
    ASSERT_EQ(error.segment_mean_mm.size(), c.rig.segments.size());
    ASSERT_EQ(error.segment_max_mm.size(), c.rig.segments.size());
    for (std::size_t n = 0; n < c.rig.segments.size(); ++n)
      EXPECT_LT(error.segment_max_mm[n], 1e-9);
  }
}

TEST(DenseError, LinearIsExactOnTheChordAndIdw2IsNot) {
  const ChordCase c = chord_case();
  std::vector<DensePosture> postures;
  for (double u : {0.25, 0.4, 0.55, 0.7}) {
    postures.push_back(truth_posture(c.rig, c.truth, {u, 1.0 - u, 0.0}));
  }
  const DenseError linear = dense_error(
      c.rig, build_completion_model(c.rig, c.tables, CompletionMethod::linear), postures);
  EXPECT_LT(linear.all.max_mm, 1e-9);
  const DenseError idw2 =
      dense_error(c.rig, build_completion_model(c.rig, c.tables, CompletionMethod::idw2), postures);
  EXPECT_GT(idw2.all.mean_mm, 1e-3);
  EXPECT_LT(idw2.segment_max_mm[0], 1e-12);  // the root: identity in both
  // Per segment the mean and max are over that segment's markers; the summary over all.
  double max_mm = 0.0;
  for (std::size_t n = 0; n < c.rig.segments.size(); ++n) {
    EXPECT_LE(idw2.segment_mean_mm[n], idw2.segment_max_mm[n]);
    max_mm = std::max(max_mm, idw2.segment_max_mm[n]);
  }
  EXPECT_EQ(max_mm, idw2.all.max_mm);
}

TEST(DenseError, ASegmentWithoutMarkersIsNaN) {
  ChordCase c = chord_case();
  const CompletionModel model = build_completion_model(c.rig, c.tables, CompletionMethod::linear);
  c.rig.segments[2].markers.clear();  // distal: nothing to compare
  const std::vector<DensePosture> postures = {truth_posture(c.rig, c.truth, {0.5, 0.5, 0.0})};
  const DenseError error = dense_error(c.rig, model, postures);
  EXPECT_EQ(error.all.count, 7u);
  EXPECT_TRUE(std::isnan(error.segment_mean_mm[2]));
  EXPECT_TRUE(std::isnan(error.segment_max_mm[2]));
  EXPECT_LT(error.segment_max_mm[1], 1e-9);
}

TEST(DensePostures, DeterministicPerSeedAndStream) {
  const SampleHand hand{SampleOptions{}};
  const std::vector<DensePosture> a = dense_postures(hand, 5, 1, 201);
  const std::vector<DensePosture> b = dense_postures(hand, 5, 1, 201);
  const std::vector<DensePosture> other = dense_postures(hand, 5, 1, 301);
  ASSERT_EQ(a.size(), 5u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].phi.size(), hand.rig().sensors.size());
    ASSERT_EQ(a[i].truth_mm.size(), hand.rig().marker_names.size());
    EXPECT_EQ(a[i].phi, b[i].phi);
    EXPECT_EQ(a[i].truth_mm, b[i].truth_mm);
    for (double v : a[i].phi) {
      EXPECT_GE(v, 0.0);  // raw 8-bit counts
      EXPECT_LE(v, 255.0);
      EXPECT_EQ(v, std::round(v));
    }
  }
  EXPECT_NE(a[0].truth_mm, other[0].truth_mm);  // another stream, other postures
  // A longer set starts with the shorter one: one stream, posture after posture.
  const std::vector<DensePosture> longer = dense_postures(hand, 7, 1, 201);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].phi, longer[i].phi);
  EXPECT_TRUE(dense_postures(hand, 0, 1, 201).empty());
}

}  // namespace
}  // namespace glovebake
