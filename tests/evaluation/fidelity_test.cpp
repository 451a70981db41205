#include "evaluation/fidelity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace glovebake {
namespace {

constexpr int kPostures = 20;  // enough for the invariants, quick

const FidelitySetting& first_setting() {
  static const FidelitySetting setting =
      compute_fidelity_setting(fidelity_settings().front(), kPostures);
  return setting;
}

TEST(Fidelity, SettingsAreTheDocumentedSix) {
  const std::vector<SampleOptions> settings = fidelity_settings();
  ASSERT_EQ(settings.size(), 6u);
  for (std::size_t i = 0; i < settings.size(); ++i) EXPECT_EQ(settings[i].seed, i + 1);
  EXPECT_EQ(settings[0].negative_examples, 2);
  EXPECT_EQ(settings[5].negative_examples, 0);
}

TEST(Fidelity, RowsInTheDocumentedOrderWithTheirDenseErrors) {
  const FidelitySetting& s = first_setting();
  const std::vector<std::string> labels = {"linear",
                                           "idw1",
                                           "idw2",
                                           "markley1",
                                           "markley2",
                                           "kinematic",
                                           "coupled",
                                           "auto",
                                           "linear --reject auto",
                                           "auto --reject auto",
                                           "linear, negatives removed by hand",
                                           "point joint (Kirk et al. 2005)"};
  ASSERT_EQ(s.rows.size(), labels.size());
  const std::size_t markers = 54 * std::size_t(kPostures);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    SCOPED_TRACE(labels[i]);
    EXPECT_EQ(s.rows[i].label, labels[i]);
    const ErrorSummary& e = s.rows[i].dense;
    EXPECT_EQ(e.count, markers);
    for (double v : {e.mean_mm, e.median_mm, e.p95_mm, e.max_mm}) {
      EXPECT_TRUE(std::isfinite(v));
      EXPECT_GT(v, 0.0);
    }
    EXPECT_LE(e.median_mm, e.p95_mm);
    EXPECT_LE(e.p95_mm, e.max_mm);
  }
  // The per-segment errors kept for linear and auto are those rows' own.
  EXPECT_EQ(s.linear.all.mean_mm, s.rows[0].dense.mean_mm);
  EXPECT_EQ(s.automatic.all.max_mm, s.rows[7].dense.max_mm);
  ASSERT_EQ(s.linear.segment_mean_mm.size(), s.segment_names.size());
  EXPECT_EQ(s.auto_choice.size(), s.segment_names.size() - 1);  // every segment but the root
  EXPECT_TRUE(s.auto_choice[0].starts_with(s.segment_names[1] + " "));
}

TEST(Fidelity, DetectionIsCountedAgainstTheSamplesTruth) {
  const FidelitySetting& s = first_setting();
  ASSERT_EQ(s.negatives.size(), 2u);
  EXPECT_EQ(s.true_pairs, 3 * s.negatives.size());  // each finger: _prox, _mid, _dist
  EXPECT_EQ(s.flagged, s.findings.size());
  std::size_t hits = 0;
  for (const FidelityFinding& f : s.findings) {
    hits += f.true_negative;
    EXPECT_GT(f.loo_error_mm, f.threshold_mm);
    bool negative = false, finger = false;
    for (const FidelityNegative& n : s.negatives) {
      if (n.example_name != f.example_name) continue;
      negative = true;
      finger = finger || f.segment_name.starts_with(n.finger + "_");
    }
    EXPECT_EQ(f.true_negative, negative && finger) << f.example_name << " " << f.segment_name;
  }
  EXPECT_EQ(hits, s.hits);
  EXPECT_LE(s.hits, s.true_pairs);
}

TEST(Fidelity, MarkdownQuotesTheCommandAndEverySetting) {
  FidelityReport report;
  report.dense_postures = kPostures;
  report.settings = {first_setting(), first_setting()};
  report.settings[1].sample.seed = 9;
  const std::string command = "glovebake-fidelity --postures 20 -o -";
  const std::string text = format_fidelity_markdown(report, command);
  EXPECT_NE(text.find("```sh\n" + command + "\n```"), std::string::npos);
  EXPECT_NE(text.find("then 20 random postures"), std::string::npos);
  EXPECT_NE(text.find("### Seed 1: reproduction error 2.5°"), std::string::npos);
  EXPECT_NE(text.find("### Seed 9:"), std::string::npos);
  EXPECT_NE(text.find("| point joint (Kirk et al. 2005) |"), std::string::npos);
  EXPECT_NE(text.find("| linear | 1.00 | 1.00 |"), std::string::npos);  // the baseline row
  EXPECT_EQ(text.find("nan"), std::string::npos);
  EXPECT_EQ(text, format_fidelity_markdown(report, command));  // deterministic
}

}  // namespace
}  // namespace glovebake
