// End-to-end: `glovebake segment` (issue 18) on the sample's fused scan, written in a scanner's
// frame and metres with the markers picked on it: one closed mesh per segment that `rig` takes,
// and from there examples, calibrate, plan and bake; bad input is named and writes nothing.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "importers/check_mesh.h"
#include "importers/read_hand.h"
#include "importers/read_mesh.h"
#include "tests/cli/run_glovebake.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::contains;
using testing::glovebake;
using testing::Invocation;
using testing::shell_quoted;
using testing::TempDir;

class SegmentCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const Invocation sample = glovebake("sample --scan -o " + q(*dir_ / "s"));
    ASSERT_EQ(sample.exit_code, 0) << sample.output;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path s(const std::string& name) { return *dir_ / "s" / name; }
  static std::string q(const fs::path& path) { return shell_quoted(path); }
  inline static TempDir* dir_ = nullptr;
  TempDir out_;
};

// The onboarding commands from files on disk to a baked take: segment, rig, examples,
// calibrate, plan, bake (docs/your-own-hand.md).
TEST_F(SegmentCliTest, TheOnboardingCommandsGoFromAScanToABakedTake) {
  const fs::path meshes = out_ / "meshes", hand = out_ / "hand.json",
                 examples = out_ / "examples.json", model = out_ / "model.json";
  const Invocation segment =
      glovebake("segment " + q(s("scan/hand_scan.ply")) + " --markers " + q(s("reference.trc")) +
                " --examples " + q(s("examples.json")) + " --scan-markers " +
                q(s("scan/picked_markers.trc")) + " -o " + q(meshes));
  ASSERT_EQ(segment.exit_code, 0) << segment.output;
  EXPECT_TRUE(contains(segment.output, "by 54 picked markers: unit m")) << segment.output;
  EXPECT_TRUE(contains(segment.output, "joints from 16 posture examples' motions"))
      << segment.output;
  EXPECT_FALSE(contains(segment.output, "warning")) << segment.output;

  // One closed, outward mesh per segment in the rig's frame, and the report says so.
  const HandRig rig = read_hand(s("hand.json"));
  const json report = json::parse(testing::read_text(meshes / "segment-report.json"));
  EXPECT_EQ(report["format"], "glovebake-segment/1");
  EXPECT_EQ(report["placement"]["units"], "m");
  EXPECT_LT(report["placement"]["rms_mm"].get<double>(), 1.0);
  ASSERT_EQ(report["pieces"].size(), rig.segments.size());
  double volume = 0.0;
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    SCOPED_TRACE(rig.segments[n].name);
    const TriangleMesh mesh = read_mesh(meshes / (rig.segments[n].name + ".ply"));
    const MeshReport check = check_mesh(mesh);
    EXPECT_TRUE(check.closed && check.outward && !check.self_intersecting);
    for (const std::string& f : check.findings) ADD_FAILURE() << f;
    EXPECT_EQ(report["pieces"][n]["segment"], rig.segments[n].name);
    EXPECT_NEAR(report["pieces"][n]["volume_mm3"].get<double>(), check.volume_mm3,
                1e-3 * check.volume_mm3);
    volume += check.volume_mm3;
    // Its markers sit on it (on the skin): the scan was placed on the rig.
    for (int m : rig.segments[n].markers) {
      double nearest = 1e9;
      for (const Eigen::Vector3f& v : mesh.positions_mm)
        nearest = std::min(nearest, (v.cast<double>() - rig.reference_mm[std::size_t(m)]).norm());
      EXPECT_LT(nearest, 6.0) << rig.marker_names[std::size_t(m)];
    }
  }
  EXPECT_GT(volume, 400e3);  // the sample hand with its forearm stub, about 0.43 litres
  EXPECT_LT(volume, 460e3);
  EXPECT_TRUE(fs::is_regular_file(meshes / "preview" / "segments.ply"));

  for (const std::string& step :
       {"rig --markers " + q(s("reference.trc")) + " --meshes " + q(meshes) + " -o " + q(hand),
        "examples " + q(s("examples")) + " --hand " + q(hand) + " -o " + q(examples),
        "calibrate " + q(hand) + " " + q(examples) + " -o " + q(model),
        "plan " + q(model) + " " + q(s("takes/fist_to_open.csv")) + " --suggest 2",
        "bake " + q(model) + " " + q(s("takes/fist_to_open.csv")) + " -o " +
            q(out_ / "fist_to_open.glb")}) {
    SCOPED_TRACE(step);
    const Invocation run = glovebake(step);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    EXPECT_FALSE(contains(run.output, "warning: meshes")) << run.output;
  }
  EXPECT_TRUE(fs::is_regular_file(out_ / "fist_to_open.glb"));
}

TEST_F(SegmentCliTest, TheTemplateRigAndNoExamplesWorkToo) {
  // The template over the reference capture, no examples: the joints from its proportions.
  const Invocation run =
      glovebake("segment " + q(s("scan/hand_scan.ply")) + " --markers " + q(s("reference.trc")) +
                " --scan-markers " + q(s("scan/picked_markers.trc")) + " -o " + q(out_ / "m"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(contains(run.output, "joints from the template's proportions")) << run.output;
  const json report = json::parse(testing::read_text(out_ / "m" / "segment-report.json"));
  EXPECT_EQ(report["joints_from"], "template");
  for (const json& piece : report["pieces"]) EXPECT_TRUE(piece["closed"].get<bool>()) << piece;
}

TEST_F(SegmentCliTest, BadInputIsNamedAndWritesNothing) {
  const std::string scan = q(s("scan/hand_scan.ply"));
  const fs::path out = out_ / "m";
  Invocation run = glovebake("segment " + scan + " -o " + q(out));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_TRUE(contains(run.output, "missing --hand HAND.json or --markers REFERENCE"))
      << run.output;
  run = glovebake("segment " + scan + " --hand " + q(s("hand.json")) + " --markers " +
                  q(s("reference.trc")) + " -o " + q(out));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  run = glovebake("segment " + scan + " --hand " + q(s("hand.json")) + " --scan-markers " +
                  q(s("scan/picked_markers.trc")) + " --mesh-units m -o " + q(out));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  // Markers picked on another scan: the reference capture is in the rig's frame, 850 mm away.
  run = glovebake("segment " + scan + " --hand " + q(s("hand.json")) + " --scan-markers " +
                  q(s("reference.trc")) + " -o " + q(out));
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_TRUE(contains(run.output, "reference.trc")) << run.output;
  EXPECT_TRUE(contains(run.output, "not on the scan")) << run.output;
  // A scan in the scanner's frame without its picked markers covers no segment's bone.
  run = glovebake("segment " + scan + " --hand " + q(s("hand.json")) + " -o " + q(out));
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_TRUE(contains(run.output, "hand_scan.ply")) << run.output;
  EXPECT_FALSE(fs::exists(out));
  // The output is a file.
  std::ofstream(out_ / "file") << "x";
  run = glovebake("segment " + scan + " --hand " + q(s("hand.json")) + " -o " + q(out_ / "file"));
  EXPECT_EQ(run.exit_code, 4) << run.output;
}

}  // namespace
}  // namespace glovebake
