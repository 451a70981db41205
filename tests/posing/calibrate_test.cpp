#include "posing/calibrate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "core/errors.h"
#include "posing/pose.h"
#include "tests/posing/helpers.h"

namespace glovebake {
namespace {

using test::chain_rig;

struct Fixture {
  HandRig rig = chain_rig();
  std::vector<PostureExample> examples;
  std::vector<Eigen::Isometry3d> placements;

  Fixture() {
    std::mt19937 rng(17);
    const test::LinearTruth truth = test::chord_truth(rig, rng, 0.0, 1.0);
    const std::vector<std::vector<double>> phis = {
        {0.1, 0.9, 5.0}, {0.4, 0.2, -1.0}, {0.7, 0.5, std::nan("")}, {0.95, 0.6, 2.0}};
    const char* names[] = {"cup", "pen", "ball", "box"};
    for (std::size_t k = 0; k < phis.size(); ++k) {
      placements.push_back(test::random_placement(rng));
      examples.push_back(test::truth_example(rig, truth, names[k], phis[k], placements.back()));
    }
  }
};

std::vector<std::string> names(std::initializer_list<const char*> list) {
  return {list.begin(), list.end()};
}

TEST(Calibrate, SelectsByUseAndExcludeLists) {
  Fixture fx;
  using V = std::vector<std::size_t>;
  EXPECT_EQ(select_examples(fx.examples, {}, {}), (V{0, 1, 2, 3}));
  EXPECT_EQ(select_examples(fx.examples, names({"ball", "cup"}), {}), (V{0, 2}));
  EXPECT_EQ(select_examples(fx.examples, {}, names({"ball"})), (V{0, 1, 3}));
  EXPECT_EQ(select_examples(fx.examples, names({"ball", "cup"}), names({"cup"})), (V{2}));
}

TEST(Calibrate, UnknownNamesAndEmptySelectionAreUsageErrors) {
  Fixture fx;
  auto message = [&](std::vector<std::string> use, std::vector<std::string> exclude) {
    try {
      select_examples(fx.examples, use, exclude);
    } catch (const SettingsError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(names({"cup", "mug"}), {}).find("\"mug\""), std::string::npos);
  EXPECT_NE(message({}, names({"plate"})).find("\"plate\""), std::string::npos);
  EXPECT_NE(message(names({"pen"}), names({"pen"})).find("no posture examples"), std::string::npos);
  CalibrateOptions options;
  options.use = names({"mug"});
  EXPECT_THROW(calibrate(fx.rig, fx.examples, options), SettingsError);
}

TEST(Calibrate, ModelHoldsTheUsedExamplesRangesAndResiduals) {
  Fixture fx;
  fx.examples[3].markers_mm[7] += Eigen::Vector3d(0, 0, 0.3);  // box: distal fit not exact
  CalibrateOptions options;
  options.method = CompletionMethod::idw2;
  options.exclude = names({"pen"});
  const HandModel model = calibrate(fx.rig, fx.examples, options);
  EXPECT_EQ(model.method, CompletionMethod::idw2);
  EXPECT_EQ(model.completion.method, CompletionMethod::idw2);
  EXPECT_EQ(model.rig.name, "chain");
  ASSERT_EQ(model.tables.size(), 3u);
  ASSERT_EQ(model.tables[1].examples.size(), 3u);
  EXPECT_EQ(model.tables[1].examples[1].name, "ball");
  const auto& proximal = std::get<WeightedMeanModel>(model.completion.segments[1].fit);
  ASSERT_EQ(proximal.distinct, 3);
  EXPECT_EQ(std::vector<double>(proximal.phi.begin(), proximal.phi.begin() + 3),
            (std::vector<double>{0.1, 0.7, 0.95}));

  ASSERT_EQ(model.sensor_ranges.size(), 3u);
  EXPECT_EQ(model.sensor_ranges[0].min, 0.1);
  EXPECT_EQ(model.sensor_ranges[0].max, 0.95);
  EXPECT_EQ(model.sensor_ranges[1].min, 0.5);
  EXPECT_EQ(model.sensor_ranges[1].max, 0.9);
  EXPECT_EQ(model.sensor_ranges[2].min, 2.0);  // the NaN of "ball" is skipped, "pen" excluded
  EXPECT_EQ(model.sensor_ranges[2].max, 5.0);

  ASSERT_EQ(model.residuals.size(), 3u);
  EXPECT_EQ(model.residuals[2].name, "box");
  EXPECT_LT(model.residuals[0].max_mm, 1e-9);
  const double distal = model.tables[2].examples[2].residual_mm;
  EXPECT_GT(distal, 1e-3);
  EXPECT_DOUBLE_EQ(model.residuals[2].max_mm, distal);
  EXPECT_NEAR(model.residuals[2].mean_mm, 0.5 * (model.tables[1].examples[2].residual_mm + distal),
              1e-15);
}

TEST(Calibrate, CalibratedModelPosesAnExampleBackAtItsGloveVector) {
  Fixture fx;
  for (CompletionMethod method : {CompletionMethod::idw1, CompletionMethod::idw2}) {
    CalibrateOptions options;
    options.method = method;
    const HandModel model = calibrate(fx.rig, fx.examples, options);
    for (std::size_t k = 0; k < fx.examples.size(); ++k) {
      std::vector<RigidMotion> world(3);
      RigidMotion root;
      root.rotation = Eigen::Quaterniond(fx.placements[k].rotation());
      root.translation_mm = fx.placements[k].translation();
      std::vector<double> phi = fx.examples[k].phi;
      if (std::isnan(phi[2])) phi[2] = 0.0;
      pose_frame(model.completion, phi, world, root);
      const std::vector<Eigen::Vector3d> markers = posed_markers(model.rig, world);
      for (std::size_t m = 0; m < markers.size(); ++m) {
        EXPECT_LT((markers[m] - fx.examples[k].markers_mm[m]).norm(), 1e-9) << k << ", " << m;
      }
    }
  }
}

}  // namespace
}  // namespace glovebake
