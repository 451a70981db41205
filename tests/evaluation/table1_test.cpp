#include "evaluation/table1.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "posing/example_transforms.h"
#include "posing/pose.h"
#include "posing/register_points.h"

namespace glovebake {
namespace {

const SampleHand& default_hand() {
  static const SampleHand hand{SampleOptions{}};
  return hand;
}

const Table1Report& default_report() {
  static const Table1Report report = compute_table1(default_hand());
  return report;
}

const Table1Configuration& config(const Table1Report& report, const std::string& key) {
  for (const Table1Configuration& c : report.configurations) {
    if (c.key == key) return c;
  }
  ADD_FAILURE() << "no configuration " << key;
  return report.configurations.front();
}

constexpr std::size_t kLinear = 2;  // index of CompletionMethod::linear in report.methods

TEST(Table1, ConfigurationsHoldTheDocumentedExamples) {
  const SampleHand& hand = default_hand();
  const Table1Report& report = default_report();
  ASSERT_EQ(report.methods,
            (std::vector<CompletionMethod>{CompletionMethod::idw1, CompletionMethod::idw2,
                                           CompletionMethod::linear}));
  ASSERT_EQ(report.configurations.size(), 4u);
  const auto& a = config(report, "a").examples;
  const auto& b = config(report, "b").examples;
  const auto& c = config(report, "c").examples;
  const auto& d = config(report, "d").examples;
  const std::size_t total = hand.examples().size();
  ASSERT_EQ(total, 16u);
  auto is_negative = [&](std::size_t k) { return hand.examples()[k].negative; };
  for (const auto* set : {&a, &b, &c, &d}) {
    EXPECT_TRUE(std::is_sorted(set->begin(), set->end()));
    EXPECT_EQ(std::set<std::size_t>(set->begin(), set->end()).size(), set->size());  // distinct
    for (std::size_t k : *set) EXPECT_LT(k, total);
  }
  EXPECT_EQ(a.size(), 8u);
  EXPECT_EQ(b.size(), 8u);
  EXPECT_EQ(c.size(), total);
  // (b) and (d): no negative example; (d) is every positive.
  for (std::size_t k : b) EXPECT_FALSE(is_negative(k)) << report.example_names[k];
  std::size_t negatives = 0;
  for (std::size_t k = 0; k < total; ++k) negatives += is_negative(k);
  EXPECT_EQ(negatives, std::size_t(hand.options().negative_examples));
  EXPECT_EQ(d.size(), total - negatives);
  for (std::size_t k : d) EXPECT_FALSE(is_negative(k));
  // (b) keeps every positive of (a): it differs only where (a) holds a negative.
  for (std::size_t k : a) {
    if (!is_negative(k)) {
      EXPECT_TRUE(std::binary_search(b.begin(), b.end(), k)) << k;
    }
  }
  // With the default seed (a) does hold a negative, so (a) vs (b) compares something.
  EXPECT_TRUE(std::any_of(a.begin(), a.end(), is_negative));
  // The report's ground truth is the sample's.
  for (std::size_t k = 0; k < total; ++k) {
    EXPECT_EQ(report.negative[k], is_negative(k));
    EXPECT_EQ(report.example_names[k], hand.examples()[k].example.name);
  }
}

TEST(Table1, EveryErrorIsFiniteAndNonNegative) {
  const Table1Report& report = default_report();
  const std::size_t markers = default_hand().rig().marker_names.size();
  for (const Table1Configuration& c : report.configurations) {
    ASSERT_EQ(c.held_out.size(), report.methods.size());
    ASSERT_EQ(c.dense.size(), report.methods.size());
    ASSERT_EQ(c.dense_segment_mean_mm.size(), report.methods.size());
    for (std::size_t m = 0; m < report.methods.size(); ++m) {
      SCOPED_TRACE(c.key + " " + std::string(method_name(report.methods[m])));
      const MethodEvaluation& h = c.held_out[m];
      EXPECT_EQ(h.error.count, markers);
      for (double v : {h.error.mean_mm, h.error.median_mm, h.error.max_mm}) {
        EXPECT_TRUE(std::isfinite(v));
        EXPECT_GE(v, 0.0);
      }
      EXPECT_LE(h.error.median_mm, h.error.max_mm);
      EXPECT_LE(h.error.mean_mm, h.error.max_mm);
      const ErrorSummary& e = c.dense[m];
      EXPECT_EQ(e.count, markers * std::size_t(report.options.dense_postures));
      for (double v : {e.mean_mm, e.median_mm, e.p95_mm, e.max_mm}) {
        EXPECT_TRUE(std::isfinite(v));
        EXPECT_GE(v, 0.0);
      }
      EXPECT_LE(e.median_mm, e.p95_mm);
      EXPECT_LE(e.p95_mm, e.max_mm);
      EXPECT_LE(e.mean_mm, e.max_mm);
      for (double v : c.dense_segment_mean_mm[m]) {
        EXPECT_TRUE(std::isfinite(v));
        EXPECT_GE(v, 0.0);
      }
    }
  }
}

// Noise-free sample: every capture is an exact rigid image of pose 0, so the registrations
// are exact and idw at an example's own glove value must return that example's transforms.
// An exact hit on a φ that another example shares returns the mean of the ties instead, so a
// segment is checked only if no segment on its chain to the root ties. The 8-bit counts tie
// often; the examples carry their unquantised glove values (true_phi) here, which tie only
// where two grasps really share a sensor's joint angles (e.g. the same wrist flexion).
TEST(Table1, NoiseFreeExamplesAreReproducedByIdwAtTheirOwnGloveVectors) {
  SampleOptions options;
  options.reproduction_error_deg = 0.0;
  options.marker_noise_mm = 0.0;
  options.glove_noise_counts = 0.0;
  options.tremor_deg = 0.0;
  options.negative_examples = 0;
  const SampleHand hand(options);
  const HandRig& rig = hand.rig();
  std::vector<PostureExample> examples;
  for (const SampleExample& e : hand.examples()) {
    examples.push_back(e.example);
    examples.back().phi = e.true_phi;
  }
  auto tied = [&](std::size_t k, int segment) {
    const int s = rig.segments[segment].sensor;
    for (std::size_t j = 0; j < examples.size(); ++j) {
      if (j != k && examples[j].phi[s] == examples[k].phi[s]) return true;
    }
    return false;
  };
  const std::vector<SegmentExamples> tables = example_transforms(rig, examples);

  double max_residual_mm = 0.0;
  for (const SegmentExamples& t : tables) {
    for (const ExampleTransform& e : t.examples)
      max_residual_mm = std::max(max_residual_mm, e.residual_mm);
  }
  EXPECT_LT(max_residual_mm, 1e-6);  // exact up to rounding: the data is noise-free

  for (CompletionMethod method :
       {CompletionMethod::idw1, CompletionMethod::idw2, CompletionMethod::linear}) {
    SCOPED_TRACE(std::string(method_name(method)));
    const CompletionModel model = build_completion_model(rig, tables, method);
    double worst_mm = 0.0;
    std::size_t checked = 0, total = 0;
    for (std::size_t k = 0; k < examples.size(); ++k) {
      // Root: reference root markers registered onto the example's (as evaluate() does).
      std::vector<Eigen::Vector3d> from, to;
      for (int m : rig.segments[0].markers) {
        from.push_back(rig.reference_mm[m]);
        to.push_back(examples[k].markers_mm[m]);
      }
      const RigidFit fit = register_points(from, to, {"reference", examples[k].name, "root"});
      RigidMotion root;
      root = fit.motion;
      std::vector<RigidMotion> world(rig.segments.size());
      pose_frame(model, examples[k].phi, world, root);

      for (std::size_t n = 0; n < rig.segments.size(); ++n) {
        ++total;
        bool clean = true;
        for (int s = int(n); s > 0; s = rig.segments[s].parent) clean = clean && !tied(k, s);
        if (!clean) continue;
        ++checked;
        // Tolerance: the registration residuals along the chain (≈ 0 here) plus rounding.
        double tolerance_mm = 1e-6 + fit.rms_mm;
        for (int s = int(n); s > 0; s = rig.segments[s].parent) {
          tolerance_mm += tables[s].examples[k].residual_mm;
        }
        for (int m : rig.segments[n].markers) {
          const double e = (world[n].apply(rig.reference_mm[m]) - examples[k].markers_mm[m]).norm();
          worst_mm = std::max(worst_mm, e);
          if (method != CompletionMethod::linear) {
            EXPECT_LE(e, tolerance_mm) << examples[k].name << " " << rig.marker_names[m];
          }
        }
      }
    }
    // Most segments are checked (244 of 288 with the default seed): the test is not vacuous.
    EXPECT_GE(checked, total * 3 / 4) << checked << " of " << total;
    // The regression line does not pass through the examples: the same check must fail there.
    if (method == CompletionMethod::linear) {
      EXPECT_GT(worst_mm, 1.0);
    }
  }
}

// Whether removing the negatives lowers the dense error is not an invariant of the sample: its
// negatives (20-30° at one finger) are small beside the single-sensor model error (≈ 8 mm mean
// even without any noise), and leaving out an example also loses its good segments. For the
// default seed linear (b) < (a) holds but linear (d) < (c) does not, and across seeds (b) vs (a)
// goes either way. With grossly wrong negatives (60-80°) removing them must help linear where
// they act (the finger they got wrong) and overall. For seeds 1-12 (d) < (c) held with margins
// of >= 1.4 mm on those fingers and >= 0.27 mm overall, and (b) < (a) wherever (a) held a
// negative; the test checks the default seed.
TEST(Table1, RemovingGrossNegativesHelpsTheRegression) {
  SampleOptions options;
  options.negative_min_deg = 60.0;
  options.negative_max_deg = 80.0;
  const SampleHand hand(options);
  const Table1Report report = compute_table1(hand);
  const std::vector<std::size_t> affected = negative_segments(report);
  ASSERT_FALSE(affected.empty());
  for (std::size_t n : affected) {
    const std::string& name = report.segment_names[n];
    EXPECT_TRUE(name.ends_with("_prox") || name.ends_with("_mid") || name.ends_with("_dist"))
        << name;
  }
  const Table1Configuration& a = config(report, "a");
  const Table1Configuration& b = config(report, "b");
  const Table1Configuration& c = config(report, "c");
  const Table1Configuration& d = config(report, "d");
  ASSERT_TRUE(std::any_of(a.examples.begin(), a.examples.end(),
                          [&](std::size_t k) { return report.negative[k]; }));
  EXPECT_LT(mean_over_segments(d, kLinear, affected), mean_over_segments(c, kLinear, affected));
  EXPECT_LT(mean_over_segments(b, kLinear, affected), mean_over_segments(a, kLinear, affected));
  EXPECT_LT(d.dense[kLinear].mean_mm, c.dense[kLinear].mean_mm);
  EXPECT_LT(b.dense[kLinear].mean_mm, a.dense[kLinear].mean_mm);
}

TEST(Table1, TwoRunsGiveIdenticalReports) {
  const std::string command = "glovebake-table1 --seed 1 --postures 300 -o docs/table1.md";
  const std::string first = format_table1_markdown(default_report(), command);
  const SampleHand again{SampleOptions{}};
  const std::string second = format_table1_markdown(compute_table1(again), command);
  EXPECT_EQ(first, second);
  // Another seed gives another report (the seed is really used).
  SampleOptions other_options;
  other_options.seed = 2;
  Table1Options other_table;
  other_table.seed = 2;
  const std::string other =
      format_table1_markdown(compute_table1(SampleHand(other_options), other_table), command);
  EXPECT_NE(first, other);
}

TEST(Table1, MarkdownQuotesCommandAndPaperFigures) {
  const std::string command = "glovebake-table1 --seed 1 --postures 300 -o docs/table1.md";
  const std::string text = format_table1_markdown(default_report(), command);
  EXPECT_NE(text.find("```sh\n" + command + "\n```"), std::string::npos);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  // Spot checks against the paper's Table 1 (mean row of (a), max row of (c)).
  EXPECT_NE(text.find("| 8.87 | 7.71 | 18.2 |"), std::string::npos);
  EXPECT_NE(text.find("| 30.0 | 20.2 | 18.1 |"), std::string::npos);
  EXPECT_DOUBLE_EQ(paper_table1(1, 2).mean_mm, 6.69);
  EXPECT_DOUBLE_EQ(paper_table1(1, 2).median_mm, 5.87);
}

}  // namespace
}  // namespace glovebake
