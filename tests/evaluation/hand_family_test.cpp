#include "evaluation/hand_family.h"

#include <gtest/gtest.h>

#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "evaluation/dense_error.h"
#include "posing/calibrate.h"
#include "posing/select_completion.h"

namespace glovebake {
namespace {

TEST(HandFamily, EveryVariableVariesWithinAFamilyAndTheFamilysDesignsHold) {
  const std::vector<HandFamily> families = hand_families();
  ASSERT_GE(families.size(), 6u);
  for (std::size_t f = 0; f < families.size(); ++f) {
    SCOPED_TRACE(families[f].name);
    std::set<int> joints, sensors, negatives;
    std::set<bool> left;
    std::set<double> sizes, lengths, dips, coupling, hysteresis, range, grasp, regrasp, glove,
        marker, tremor;
    std::set<std::uint64_t> seeds;
    for (int h = 0; h < 30; ++h) {
      const SampleOptions o = draw_family_hand(families[f], f, h);
      EXPECT_EQ(o.seed, draw_family_hand(families[f], f, h).seed);  // deterministic
      const HandDesign& d = o.design;
      joints.insert(int(d.joints));
      sensors.insert(int(d.sensors));
      EXPECT_EQ(d.joints, families[f].joints.value_or(d.joints));
      EXPECT_EQ(d.sensors, families[f].sensors.value_or(d.sensors));
      left.insert(d.left);
      sizes.insert(d.size_scale);
      lengths.insert(d.digit_length_scale[0]);
      dips.insert(d.dip_variation_deg);
      coupling.insert(d.cross_coupling);
      hysteresis.insert(d.hysteresis_counts);
      range.insert(d.range_use_min);
      grasp.insert(d.grasp_variation_deg);
      regrasp.insert(o.reproduction_error_deg);
      glove.insert(o.glove_noise_counts);
      marker.insert(o.marker_noise_mm);
      tremor.insert(o.tremor_deg);
      negatives.insert(o.negative_examples);
      seeds.insert(o.seed);
      EXPECT_TRUE(d.thumb_negatives);
      EXPECT_GE(o.reproduction_error_deg, 1.0);
      EXPECT_LE(o.reproduction_error_deg, 5.0);
      EXPECT_GE(o.negative_examples, 0);
      EXPECT_LE(o.negative_examples, 4);
      EXPECT_LE(o.marker_noise_mm, 1.0);
      EXPECT_LT(d.range_use_min, d.range_use_max);
      EXPECT_LE(d.range_use_max, 0.95);
    }
    EXPECT_EQ(seeds.size(), 30u);
    EXPECT_EQ(joints.size(), families[f].joints ? 1u : 3u);
    EXPECT_EQ(sensors.size(), families[f].sensors ? 1u : 3u);
    EXPECT_EQ(left.size(), 2u);
    EXPECT_GE(negatives.size(), 4u);
    for (const auto* values : {&sizes, &lengths, &dips, &coupling, &hysteresis, &range, &grasp,
                               &regrasp, &glove, &marker, &tremor})
      EXPECT_EQ(values->size(), 30u);
  }
}

TEST(HandFamily, ResultsAreTheSameOnAnyNumberOfThreads) {
  FamilyOptions options{1, 12, 8, 1};
  const std::vector<FamilyResult> one = compute_families(options);
  options.threads = 2;
  const std::vector<FamilyResult> two = compute_families(options);
  ASSERT_EQ(one.size(), hand_families().size());
  ASSERT_EQ(two.size(), one.size());
  for (std::size_t f = 0; f < one.size(); ++f) {
    ASSERT_EQ(one[f].hands.size(), 1u);
    const FamilyHand& a = one[f].hands[0];
    const FamilyHand& b = two[f].hands[0];
    EXPECT_EQ(a.sample.seed, b.sample.seed);
    for (std::size_t m = 0; m < kFamilyMethods.size(); ++m) {
      SCOPED_TRACE(kFamilyMethods[m]);
      EXPECT_EQ(a.methods[m].all.mean_mm, b.methods[m].all.mean_mm);
      EXPECT_EQ(a.methods[m].all.max_mm, b.methods[m].all.max_mm);
      EXPECT_EQ(a.methods[m].max_segment, b.methods[m].max_segment);
      // Every marker sample is in range or out of it.
      EXPECT_EQ(a.methods[m].all.count, 54u * 12u);
      EXPECT_EQ(a.methods[m].in_range.count + a.methods[m].out_of_range.count,
                a.methods[m].all.count);
      EXPECT_GT(a.methods[m].all.mean_mm, 0.0);
    }
    EXPECT_EQ(a.spread_rank_correlation, b.spread_rank_correlation);
    EXPECT_GE(a.spread_rank_correlation, -1.0);
    EXPECT_LE(a.spread_rank_correlation, 1.0);
    EXPECT_GT(a.spread_quartile_ratio, 0.0);
    EXPECT_GE(a.postures_out_of_range, 0.0);
    EXPECT_LE(a.postures_out_of_range, 1.0);
    EXPECT_LE(a.hits, a.flagged);
    EXPECT_LE(a.hits, a.true_pairs);
    // Each negative example's digit: three finger segments, or the thumb's two.
    EXPECT_GE(a.true_pairs, 2 * a.negatives);
    EXPECT_LE(a.true_pairs, 3 * a.negatives);
  }
}

TEST(HandFamily, MarkdownNamesEveryFamilyAndTheWorstCase) {
  const FamilyOptions options{1, 6, 8, 2};
  const std::vector<FamilyResult> families = compute_families(options);
  const std::string text = format_families_markdown(families, options, 0.46, 0.47);
  for (const HandFamily& f : hand_families())
    EXPECT_NE(text.find("| " + f.name + " | 1 |"), std::string::npos) << f.name;
  EXPECT_NE(text.find("**Worst case over all 7 hands:**"), std::string::npos);
  EXPECT_NE(text.find("– / 0.46 | – | – / 0.47"), std::string::npos);  // the sample's row
  EXPECT_NE(text.find("| linear | 1.00 / 1.00 | 1.00 / 1.00 |"), std::string::npos);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  EXPECT_EQ(text, format_families_markdown(families, options, 0.46, 0.47));
}

// Every hand that misses the goal is counted once under one limit.
TEST(HandFamily, EachHandThatMissesTheGoalIsGivenOneLimit) {
  const FamilyOptions options{2, 12, 8, 2};
  const std::vector<FamilyResult> families = compute_families(options);
  std::size_t missing = 0;
  for (const FamilyResult& f : families) {
    for (const FamilyHand& h : f.hands) {
      const double mean = h.methods[2].all.mean_mm / h.methods[0].all.mean_mm;
      const double max = h.methods[2].all.max_mm / h.methods[0].all.max_mm;
      missing += mean > 0.5 || max > 0.5;
    }
  }
  ASSERT_GT(missing, 0u);  // 12 postures, 8 exact examples: some hand misses
  const std::string text = format_families_markdown(families, options, 0.46, 0.47);
  EXPECT_NE(text.find("Each of the " + std::to_string(missing) + " hands that miss the goal"),
            std::string::npos);
  const std::size_t table = text.find("| limit | hands |");
  ASSERT_NE(table, std::string::npos);
  std::istringstream rows(text.substr(table));
  std::string line;
  std::getline(rows, line);  // header
  std::getline(rows, line);  // rule
  std::size_t sum = 0;
  for (int row = 0; row < 4 && std::getline(rows, line); ++row) {
    const std::size_t bar = line.find(" | ", 2);
    ASSERT_NE(bar, std::string::npos) << line;
    sum += std::stoul(line.substr(bar + 3));
  }
  EXPECT_EQ(sum, missing);
}

// Two hands whose abduction the grasps hid: with a margin against the coupled models, `auto`
// posed the palm (seed 7011) and the fingers' MCPs (seed 1001) from flexion alone, at 0.90 and
// 0.82 of the paper's line (docs/fidelity.md before the change); the wrist's and the digits'
// abduction sensors bring both to about half.
TEST(HandFamily, AutoTakesTheAbductionSensorsThatTakesNeed) {
  const std::vector<HandFamily> families = hand_families();
  for (const auto& [family, hand] : {std::pair{6, 11}, std::pair{0, 1}}) {
    const SampleOptions options = draw_family_hand(families[family], std::size_t(family), hand);
    SCOPED_TRACE("seed " + std::to_string(options.seed));
    const SampleHand sample(options);
    std::vector<PostureExample> examples;
    for (const SampleExample& e : sample.examples()) examples.push_back(e.example);
    const std::vector<DensePosture> dense =
        dense_postures(sample, 150, options.seed, 302, PostureDraw::free);
    CalibrateOptions paper;
    paper.method = CompletionMethod::linear;
    const HandModel line = calibrate(sample.rig(), examples, paper);
    CalibrateOptions defaults;
    defaults.reject = RejectMode::automatic;
    const HandModel model = calibrate(sample.rig(), examples, defaults);
    EXPECT_EQ(candidate_of(model.completion.segments[1]).method, CompletionMethod::coupled)
        << sample.rig().segments[1].name;
    const double ratio = dense_error(sample.rig(), model.completion, dense).all.mean_mm /
                         dense_error(sample.rig(), line.completion, dense).all.mean_mm;
    EXPECT_LT(ratio, 0.6);
  }
}

}  // namespace
}  // namespace glovebake
