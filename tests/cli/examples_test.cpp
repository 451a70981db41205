// End-to-end: `glovebake examples` (issue 18) turns a posture session folder into the manifest
// calibrate reads: the sample's session gives a model equivalent to the shipped one; unpaired
// grasps are refused, named, and nothing is written.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "importers/read_model.h"
#include "tests/cli/run_glovebake.h"
#include "tests/cli/sample_suite.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using testing::contains;
using testing::glovebake;
using testing::Invocation;
using testing::shell_quoted;
using testing::TempDir;

// The sample and its shipped model (calibrate's defaults), once for the suite.
class ExamplesCliTest : public testing::CalibratedSampleSuite {
 protected:
  // A copy of the sample's session folder (its examples/) to break.
  fs::path session_copy() const {
    const fs::path copy = out_ / "session";
    fs::copy(s("examples"), copy, fs::copy_options::recursive);
    return copy;
  }

  TempDir out_;
};

TEST_F(ExamplesCliTest, ExamplesFromTheSampleSessionCalibrateLikeTheShippedOnes) {
  const fs::path manifest = s("from_session.json");
  const Invocation run = glovebake("examples " + q(s("examples")) + " -o " + q(manifest) +
                                   " --hand " + q(s("hand.json")));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(contains(run.output, "wrote " + manifest.string() + ": 16 examples")) << run.output;
  EXPECT_TRUE(contains(run.output, "  fist ")) << run.output;
  EXPECT_TRUE(contains(run.output, "markers frames 1..100 of 100")) << run.output;
  const std::string text = testing::read_text(manifest);
  EXPECT_TRUE(contains(text, "\"hand\": \"hand.json\"")) << text;
  EXPECT_TRUE(contains(text, "\"glove\": \"examples/fist.glove.csv\"")) << text;
  EXPECT_TRUE(contains(text, "\"marker_frames\": [\n        1,\n        100\n      ]")) << text;

  const fs::path model = out_ / "model.json";
  const Invocation calibrate =
      glovebake("calibrate " + q(s("hand.json")) + " " + q(manifest) + " -o " + q(model));
  ASSERT_EQ(calibrate.exit_code, 0) << calibrate.output;
  const HandModel ours = read_model(model);
  const HandModel shipped = read_model(*dir_ / "model.json");
  ASSERT_EQ(ours.residuals.size(), shipped.residuals.size());
  ASSERT_EQ(ours.tables.size(), shipped.tables.size());
  for (std::size_t n = 1; n < ours.tables.size(); ++n) {
    SCOPED_TRACE(ours.rig.segments[n].name);
    const auto& a = ours.tables[n].examples;
    const auto& b = shipped.tables[n].examples;
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      SCOPED_TRACE(b[k].name);
      // Same examples, same marker frames: the same transforms; glove vectors within the
      // hold's noise (another 1 s of the same 2 s hold).
      const auto it =
          std::find_if(a.begin(), a.end(), [&](const auto& e) { return e.name == b[k].name; });
      ASSERT_NE(it, a.end());
      EXPECT_NEAR(it->motion.rotation.angularDistance(b[k].motion.rotation), 0.0, 1e-9);
      EXPECT_NEAR((it->motion.translation_mm - b[k].motion.translation_mm).norm(), 0.0, 1e-9);
      EXPECT_LE(std::abs(it->phi - b[k].phi), 1.5);
    }
  }
}

TEST_F(ExamplesCliTest, ExamplesRefusesAnUnpairedGraspAndWritesNothing) {
  const fs::path session = session_copy();
  fs::remove(session / "fist.trc");
  fs::remove(session / "hook.glove.csv");
  const fs::path manifest = out_ / "examples.json";
  const Invocation run = glovebake("examples " + q(session) + " -o " + q(manifest));
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_TRUE(contains(run.output, "glovebake: " + (session / "fist.glove.csv").string() +
                                       ":grasp \"fist\": glove hold without a marker capture"))
      << run.output;
  EXPECT_TRUE(contains(run.output, "glovebake: " + (session / "hook.trc").string() +
                                       ":grasp \"hook\": marker capture without a glove hold"))
      << run.output;
  EXPECT_TRUE(contains(run.output, "glovebake: " + manifest.string() +
                                       ": not written: 2 of 16 grasps have problems (above)\n"))
      << run.output;
  EXPECT_FALSE(fs::exists(manifest));
}

TEST_F(ExamplesCliTest, ExamplesUsageAndOutputErrors) {
  const std::string session = q(s("examples"));
  for (const std::string& arguments :
       {"examples " + session, std::string("examples -o x.json"),
        "examples " + session + " -o x.yaml", "examples " + session + " -o x.json --hold 0",
        "examples " + session + " -o x.json --max-motion-mm -1",
        "examples " + session + " -o x.json --time-unit h"}) {
    SCOPED_TRACE(arguments);
    EXPECT_EQ(glovebake(arguments).exit_code, 2);
  }
  const Invocation nowhere = glovebake("examples " + session + " -o /nonexistent/examples.json");
  EXPECT_EQ(nowhere.exit_code, 4) << nowhere.output;
  const Invocation missing =
      glovebake("examples " + q(out_ / "none") + " -o " + q(out_ / "examples.json"));
  EXPECT_EQ(missing.exit_code, 3) << missing.output;
  EXPECT_TRUE(contains(missing.output, (out_ / "none").string() + ": no such folder"))
      << missing.output;
}

}  // namespace
}  // namespace glovebake
