// evaluate --plots end to end on the sample hand: one PNG per non-root segment plus the error
// bars, the examples' dots where their (phi, q0) map, rejected examples as the rejected colour.

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "importers/read_hand.h"
#include "posing/calibrate.h"
#include "tests/cli/run_glovebake.h"
#include "tests/png_image.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using testing::TempDir;

using testing::glovebake;
using testing::Invocation;

using testing::Image;
using testing::read_png;

std::array<int, 3> parse_hex(const std::string& hex) {
  EXPECT_EQ(hex.size(), 7u) << hex;
  return {std::stoi(hex.substr(1, 2), nullptr, 16), std::stoi(hex.substr(3, 2), nullptr, 16),
          std::stoi(hex.substr(5, 2), nullptr, 16)};
}

std::array<double, 2> to_pixel(const nlohmann::json& panel, double x, double y) {
  const double l = panel["left"], r = panel["right"], t = panel["top"], b = panel["bottom"];
  const double x0 = panel["x_min"], x1 = panel["x_max"], y0 = panel["y_min"], y1 = panel["y_max"];
  return {l + (x - x0) / (x1 - x0) * (r - l), b - (y - y0) / (y1 - y0) * (b - t)};
}

const char* kMethods = "idw1,idw2,linear,kinematic,auto";

// One sample and one evaluate --plots run for the suite: it takes a few seconds.
class PlotsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const Invocation sample = glovebake("sample -o " + (dir_->path() / "s").string());
    ASSERT_EQ(sample.exit_code, 0) << sample.output;
    std::filesystem::create_directories(dir_->path() / "plots");
    run_ = new Invocation(glovebake(
        "evaluate " + path("s/hand.json") + " " + path("s/examples.json") + " --loo --methods " +
        kMethods + " --reject auto --plots " + path("plots") + " --json " + path("errors.json")));
  }
  static void TearDownTestSuite() {
    delete run_;
    delete dir_;
  }
  static std::string path(const std::string& name) { return (dir_->path() / name).string(); }
  static TempDir* dir_;
  static Invocation* run_;
};
TempDir* PlotsTest::dir_ = nullptr;
Invocation* PlotsTest::run_ = nullptr;

TEST_F(PlotsTest, OnePlotPerNonRootSegmentAndTheErrorBars) {
  ASSERT_EQ(run_->exit_code, 0) << run_->output;
  const HandRig rig = read_hand(path("s/hand.json"));
  std::set<std::string> expected{"errors.png", "plots.json"}, found;
  for (const Segment& s : rig.segments) {
    if (s.sensor >= 0) expected.insert("completion_" + s.name + ".png");
  }
  EXPECT_EQ(expected.size(), rig.segments.size() - 1 + 2);
  for (const auto& entry : std::filesystem::directory_iterator(path("plots")))
    found.insert(entry.path().filename().string());
  EXPECT_EQ(found, expected);  // and no temporaries
  for (const std::string& name : expected) {
    if (name == "plots.json") continue;
    const Image image = read_png(path("plots/" + name));
    EXPECT_EQ(image.channels, 3) << name;
    EXPECT_EQ(image.width, name == "errors.png" ? 1000 : 1200) << name;
    EXPECT_GE(image.height, 420) << name;
  }
  EXPECT_NE(run_->output.find("wrote 18 plots"), std::string::npos) << run_->output;
}

TEST_F(PlotsTest, ExamplesAreDotsAtTheirPhiAndQ0AndRejectedOnesCrosses) {
  ASSERT_EQ(run_->exit_code, 0) << run_->output;
  const nlohmann::json index = nlohmann::json::parse(testing::read_text(path("plots/plots.json")));
  const auto example_color = parse_hex(index["colors"]["example"]);
  const auto rejected_color = parse_hex(index["colors"]["rejected"]);
  ASSERT_NE(example_color, rejected_color);

  // The same tables, computed here: what calibrate --reject auto fits on.
  const HandRig rig = read_hand(path("s/hand.json"));
  const ExampleSet set = read_examples(path("s/examples.json"), rig);
  CalibrateOptions options;
  options.reject = RejectMode::automatic;
  const HandModel model = calibrate(rig, set.examples, options);

  std::size_t checked = 0, checked_rejected = 0, rejected_total = 0;
  ASSERT_EQ(index["segments"].size(), rig.segments.size() - 1);
  for (const auto& plot : index["segments"]) {
    const int n = rig.find_segment(plot["segment"].get<std::string>());
    ASSERT_GT(n, 0);
    EXPECT_EQ(plot["sensor"], rig.sensors[rig.segments[n].sensor]);
    const SegmentExamples& table = model.tables[n];
    const auto& examples = plot["examples"];
    ASSERT_EQ(examples.size(), table.examples.size());
    const Image image = read_png(path("plots/" + plot["file"].get<std::string>()));
    const auto& panel = plot["q0_panel"];
    std::vector<std::array<double, 2>> at;
    for (std::size_t k = 0; k < examples.size(); ++k) {
      const ExampleTransform& e = table.examples[k];
      EXPECT_EQ(examples[k]["name"], e.name);
      EXPECT_DOUBLE_EQ(examples[k]["phi"].get<double>(), e.phi);
      EXPECT_NEAR(std::abs(examples[k]["q0"].get<double>()), std::abs(e.motion.rotation.w()),
                  1e-12);
      EXPECT_EQ(examples[k]["rejected"].get<bool>(), e.weight == 0.0)
          << e.name << " " << plot["segment"];
      rejected_total += e.weight == 0.0;
      at.push_back(to_pixel(panel, e.phi, examples[k]["q0"].get<double>()));
    }
    for (std::size_t k = 0; k < at.size(); ++k) {
      // Markers drawn over each other hide centres: check the ones standing alone.
      bool alone = true;
      for (std::size_t m = 0; m < at.size(); ++m) {
        if (m != k && std::hypot(at[m][0] - at[k][0], at[m][1] - at[k][1]) < 16.0) alone = false;
      }
      const bool inside =
          at[k][0] > panel["left"].get<double>() && at[k][0] < panel["right"].get<double>() &&
          at[k][1] > panel["top"].get<double>() && at[k][1] < panel["bottom"].get<double>();
      if (!alone || !inside) continue;
      const bool rejected = examples[k]["rejected"].get<bool>();
      EXPECT_EQ(image.at(at[k][0], at[k][1]), rejected ? rejected_color : example_color)
          << plot["segment"] << " " << examples[k]["name"];
      ++checked;
      checked_rejected += rejected;
    }
  }
  EXPECT_EQ(rejected_total, model.rejected.size());
  EXPECT_GT(rejected_total, 0u);  // the sample's negatives are found
  EXPECT_GT(checked, 100u);
  EXPECT_GT(checked_rejected, 0u);
}

TEST_F(PlotsTest, ErrorBarsHaveTheEvaluatedLengths) {
  ASSERT_EQ(run_->exit_code, 0) << run_->output;
  const nlohmann::json index = nlohmann::json::parse(testing::read_text(path("plots/plots.json")));
  const nlohmann::json errors = nlohmann::json::parse(testing::read_text(path("errors.json")));
  const auto& panel = index["errors"]["panel"];
  const auto& categories = index["errors"]["categories"];
  const Image image = read_png(path("plots/errors.png"));
  const std::vector<std::string> methods{"idw1", "idw2", "linear", "kinematic", "auto"};
  const double top = panel["top"], bottom = panel["bottom"];
  const double band = (bottom - top) / double(categories.size()),
               bar = band * 0.8 / double(methods.size());
  std::size_t checked = 0;
  for (std::size_t g = 0; g < methods.size(); ++g) {
    const auto colour = parse_hex(index["colors"][methods[g]]);
    for (std::size_t c = 0; c < categories.size(); ++c) {
      const double value =
          errors["methods"][methods[g]]["per_segment_mm"][categories[c].get<std::string>()];
      const double y = top + c * band + 0.1 * band + (g + 0.5) * bar;
      const double x_end = to_pixel(panel, value, 0)[0];
      if (x_end - panel["left"].get<double>() < 8) continue;  // too short to probe
      EXPECT_EQ(image.at(to_pixel(panel, 0.25 * value, 0)[0], y), colour)
          << methods[g] << " " << categories[c];
      EXPECT_NE(image.at(x_end + 3.0, y), colour)
          << methods[g] << " " << categories[c];  // ends there
      ++checked;
    }
  }
  EXPECT_GT(checked, 80u);
}

TEST_F(PlotsTest, MissingFolderIsExitFourAndWritesNothing) {
  TempDir out;
  const Invocation run = glovebake(
      "evaluate " + path("s/hand.json") + " " + path("s/examples.json") + " --loo --plots " +
      (out / "missing").string() + " --json " + (out / "e.json").string());
  EXPECT_EQ(run.exit_code, 4) << run.output;
  EXPECT_NE(run.output.find("no such directory"), std::string::npos) << run.output;
  EXPECT_TRUE(std::filesystem::is_empty(out.path()));
  EXPECT_EQ(glovebake("evaluate " + path("s/hand.json") + " " + path("s/examples.json") +
                      " --loo --reject auto")
                .exit_code,
            2);
}

}  // namespace
}  // namespace glovebake
