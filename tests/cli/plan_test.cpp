// End-to-end: `glovebake plan` (issue 18) on the sample: the table, the JSON report and the plot;
// a model calibrated without the most flexed grasps asks for one; bad input is named and leaves
// no output.

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/grasp_library.h"
#include "tests/cli/run_glovebake.h"
#include "tests/cli/sample_suite.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::contains;
using testing::glovebake;
using testing::Invocation;
using testing::TempDir;

class PlanCliTest : public testing::CalibratedSampleSuite {
 protected:
  static fs::path model() { return *dir_ / "model.json"; }
  TempDir out_;
};

TEST_F(PlanCliTest, PrintsTheTableAndWritesTheReportAndThePlot) {
  const fs::path report = out_ / "plan.json", plot = out_ / "plan.png";
  const Invocation run = glovebake("plan " + q(model()) + " " + q(s("takes/fist_to_open.csv")) +
                                   " --json " + q(report) + " --plot " + q(plot));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(
      contains(run.output, "13 sensors that drive segments; reach from 1 take (480 frames)"))
      << run.output;
  EXPECT_TRUE(contains(run.output, "index_pip")) << run.output;
  EXPECT_TRUE(contains(run.output, "library grasps already recorded: flat_hand spread_hand fist"))
      << run.output;

  const json plan = json::parse(testing::read_text(report));
  EXPECT_EQ(plan["format"], "glovebake-plan/1");
  EXPECT_EQ(plan["reach_from"], "takes");
  ASSERT_EQ(plan["sensors"].size(), 13u);
  EXPECT_EQ(plan["recorded"].size(), 16u);
  for (const json& s : plan["sensors"]) {
    SCOPED_TRACE(s["name"].get<std::string>());
    EXPECT_EQ(s["samples"], 480);
    EXPECT_LE(s["reach"][0].get<double>(), s["reach"][1].get<double>());
    EXPECT_GE(s["examples"].size(), 14u);  // the used ones: calibrate rejected a few negatives
    EXPECT_LE(s["examples"].size(), 16u);
    EXPECT_GE(s["outside_fraction"].get<double>(), 0.0);
    EXPECT_LE(s["outside_fraction"].get<double>(), 1.0);
  }
  // Every suggestion is printed in order, and none is a grasp already recorded.
  ASSERT_FALSE(plan["suggestions"].empty());
  std::size_t at = 0;
  for (const json& g : plan["suggestions"]) {
    const std::string name = g["name"];
    for (const json& r : plan["recorded"]) EXPECT_NE(r.get<std::string>(), name);
    const std::size_t found = run.output.find(". " + name, at);
    EXPECT_NE(found, std::string::npos) << name;
    at = found;
    EXPECT_GE(g["gain_mm"].get<double>(), 0.01);
  }
  EXPECT_LT(plan["expected_after_mm"].get<double>(), plan["expected_mm"].get<double>());

  // The plot: one panel per sensor in a 4-column grid.
  auto in = OIIO::ImageInput::open(plot.string());
  ASSERT_TRUE(in) << OIIO::geterror();
  EXPECT_EQ(in->spec().width, 1600);
  EXPECT_EQ(in->spec().height, 60 + 300 * 4);
}

// The sample calibrated without its four most flexed grasps: plan asks first for a strongly
// flexing one, and says where the index PIP should read, beyond the examples it has.
TEST_F(PlanCliTest, AModelWithoutItsMostFlexedGraspsAsksForOne) {
  const fs::path fewer = out_ / "fewer.json", report = out_ / "plan.json";
  const Invocation calibrate =
      glovebake("calibrate " + q(s("hand.json")) + " " + q(s("examples.json")) +
                " --exclude fist cylinder_30_power lateral_pinch hook -o " + q(fewer));
  ASSERT_EQ(calibrate.exit_code, 0) << calibrate.output;
  const Invocation run = glovebake("plan " + q(fewer) + " " + q(s("takes/fist_to_open.csv")) +
                                   " --suggest 3 --json " + q(report));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const json plan = json::parse(testing::read_text(report));
  ASSERT_EQ(plan["suggestions"].size(), 3u) << run.output;
  const json& first = plan["suggestions"][0];
  for (const json& s : plan["sensors"]) {
    if (s["name"] != "index_pip") continue;
    EXPECT_GT(first["values"]["index_pip"].get<double>(), s["examples"].back().get<double>())
        << run.output;
    EXPECT_GT(s["wanted"].get<double>(), s["examples"].back().get<double>());
  }
  EXPECT_TRUE(first["name"] == "cylinder_20_power" || first["name"] == "cylinder_30_power" ||
              first["name"] == "fist" || first["name"] == "lateral_pinch")
      << first["name"];
  EXPECT_TRUE(contains(run.output, "record next")) << run.output;
}

TEST_F(PlanCliTest, WithoutTakesTheReachIsTheExamplesOwn) {
  const fs::path report = out_ / "plan.json";
  const Invocation run = glovebake("plan " + q(model()) + " --suggest 0 --json " + q(report));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(contains(run.output, "the examples' own range")) << run.output;
  const json plan = json::parse(testing::read_text(report));
  EXPECT_EQ(plan["reach_from"], "examples");
  EXPECT_TRUE(plan["suggestions"].empty());
  for (const json& s : plan["sensors"]) {
    EXPECT_EQ(s["outside_fraction"], 0.0);
    EXPECT_EQ(s["reach"][0], s["examples"].front());
    EXPECT_EQ(s["reach"][1], s["examples"].back());
  }
}

TEST_F(PlanCliTest, BadInputIsNamedAndLeavesNoOutput) {
  const fs::path report = out_ / "plan.json", plot = out_ / "plan.png";
  // A take without a sensor the model reads.
  const fs::path take = out_ / "short.csv";
  std::ofstream(take) << "time,thumb_roll\n0,10\n0.01,11\n";
  Invocation run = glovebake("plan " + q(model()) + " " + q(take) + " --json " + q(report) +
                             " --plot " + q(plot));
  EXPECT_NE(run.exit_code, 0);
  EXPECT_TRUE(contains(run.output, take.string())) << run.output;
  EXPECT_FALSE(fs::exists(report));
  EXPECT_FALSE(fs::exists(plot));

  run = glovebake("plan " + q(model()) + " --plot " + q(out_ / "plan.jpg"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  run = glovebake("plan " + q(model()) + " --suggest 100");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_TRUE(contains(run.output, "--suggest: a whole number of grasps from 0 to")) << run.output;
  run = glovebake("plan");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  run = glovebake("plan " + q(out_ / "missing.json"));
  EXPECT_NE(run.exit_code, 0);
  EXPECT_TRUE(contains(run.output, "missing.json")) << run.output;
  // The report may not replace what plan reads.
  run = glovebake("plan " + q(model()) + " --json " + q(model()));
  EXPECT_EQ(run.exit_code, 4) << run.output;
  run = glovebake("plan " + q(model()) + " --plot " + q(out_ / "no/such/folder/plan.png"));
  EXPECT_EQ(run.exit_code, 4) << run.output;
}

// The guide's table of grasps (docs/your-own-hand.md, step 5) is the library plan chooses from,
// in its order.
TEST(PlanGuide, TheGuidesGraspTableIsTheLibrary) {
  const std::string guide =
      testing::read_text(std::string(GLOVEBAKE_SOURCE_DIR) + "/docs/your-own-hand.md");
  const std::size_t table = guide.find("| grasp | object | what it covers |");
  ASSERT_NE(table, std::string::npos);
  std::vector<std::string> listed;
  std::istringstream lines(guide.substr(table));
  std::string line;
  std::getline(lines, line);
  std::getline(lines, line);  // |---|
  while (std::getline(lines, line) && line.rfind("| `", 0) == 0)
    listed.push_back(line.substr(3, line.find('`', 3) - 3));
  std::vector<std::string> library;
  for (const ReferenceGrasp& g : reference_grasps()) library.emplace_back(g.name);
  EXPECT_EQ(listed, library);
}

}  // namespace
}  // namespace glovebake
