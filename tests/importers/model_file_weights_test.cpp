// Model file round trip of what the beyond-the-paper completion adds: method auto/kinematic,
// the extrapolation policy and per-example weights (rejected examples).
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "core/errors.h"
#include "exporter/write_model.h"
#include "importers/read_model.h"
#include "tests/posing/hinge_truth.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using testing::TempDir;

HandModel hinge_model(CompletionMethod method, Extrapolation extrapolation) {
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(31);
  const test::HingeTruth h = test::hinge_truth(rig, rng, true);
  std::vector<PostureExample> examples;
  for (int k = 0; k < 9; ++k) {
    const double phi = 25.0 * k;
    examples.push_back(test::hinge_example(rig, h, "e" + std::to_string(k), {phi, 200.0 - phi, 0.0},
                                           test::random_placement(rng), 1, k == 4 ? 0.5 : 0.0));
  }
  CalibrateOptions options;
  options.method = method;
  options.extrapolation = extrapolation;
  options.reject = RejectMode::automatic;
  return calibrate(rig, examples, options);
}

TEST(ModelFileWeights, RoundTripKeepsMethodPolicyWeightsAndCompletion) {
  for (CompletionMethod method : {CompletionMethod::automatic, CompletionMethod::kinematic}) {
    for (Extrapolation e : {Extrapolation::extend, Extrapolation::clamp}) {
      SCOPED_TRACE(std::string(method_name(method)) + " " + std::string(extrapolation_name(e)));
      TempDir dir;
      const HandModel model = hinge_model(method, e);
      ASSERT_FALSE(model.rejected.empty());  // the injected 29° outlier
      EXPECT_EQ(model.tables[1].examples[4].weight, 0.0);
      write_model(dir / "model.json", model);
      const HandModel back = read_model(dir / "model.json");
      EXPECT_EQ(back.method, method);
      EXPECT_EQ(back.extrapolation, e);
      EXPECT_EQ(back.completion.extrapolation, e);
      for (std::size_t n = 1; n < model.tables.size(); ++n) {
        for (std::size_t k = 0; k < model.tables[n].examples.size(); ++k) {
          EXPECT_EQ(back.tables[n].examples[k].weight, model.tables[n].examples[k].weight);
        }
        EXPECT_EQ(back.completion.segments[n].method(), model.completion.segments[n].method());
        for (double phi :
             {-40.0, 0.0, 33.0, 101.0, 199.0, 260.0}) {  // exact: same tables, same fit
          const LocalMotion a = complete_segment(model.completion.segments[n], phi);
          const LocalMotion b = complete_segment(back.completion.segments[n], phi);
          EXPECT_EQ(a.rotation.coeffs(), b.rotation.coeffs());
          EXPECT_EQ(a.translation_mm, b.translation_mm);
        }
      }
    }
  }
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

TEST(ModelFileWeights, BadWeightsAndPoliciesAreInputErrorsWithTheirPointer) {
  TempDir dir;
  write_model(dir / "model.json", hinge_model(CompletionMethod::automatic, Extrapolation::extend));
  const std::string text = read_text(dir / "model.json");
  const auto expect_error = [&](std::string changed, const std::string& place) {
    write_text(dir / "bad.json", changed);
    try {
      read_model(dir / "bad.json");
      ADD_FAILURE() << "no error for " << place;
    } catch (const InputError& e) {
      EXPECT_EQ(e.place(), place) << e.what();
    }
  };
  std::string bad = text;
  bad.replace(bad.find("\"extend\""), 8, "\"wrap\"");
  expect_error(bad, "/extrapolation");
  bad = text;
  const std::size_t weight = bad.find("\"weight\": 0");
  ASSERT_NE(weight, std::string::npos);
  bad.replace(weight, 11, "\"weight\": 2");
  write_text(dir / "bad.json", bad);
  EXPECT_THROW(read_model(dir / "bad.json"), InputError);
  // A file without the new keys (an older model) reads with weight 1 and `extend`.
  bad = text;
  bad.replace(bad.find("\"extrapolation\": \"extend\","), 26, "");
  write_text(dir / "old.json", bad);
  EXPECT_EQ(read_model(dir / "old.json").extrapolation, Extrapolation::extend);
}

}  // namespace
}  // namespace glovebake
