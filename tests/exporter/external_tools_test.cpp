// Exports of the synthetic hand checked by other people's readers: the Khronos glTF-Validator
// (tests/external/validate.mjs), assimp (`assimp info`) and Blender's glTF importer
// (tests/external/blender_check.py, Draco through our libextern_draco.so).
// A missing tool skips the test, except under CI=true, where it fails.

#include "tests/external_tools.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "exporter/write_gltf.h"
#include "importers/read_gltf_motion.h"
#include "tests/exporter/synthetic_hand.h"

namespace glovebake {
namespace {

using testing::blender_check_command;
using testing::blender_expectations;
using testing::expected_take;
using testing::ExpectedTake;
using testing::have_command;
using testing::have_validator;
using testing::kExternal;
using testing::make_synthetic_hand;
using testing::run_command;
using testing::shell_quoted;
using testing::SyntheticHand;
using testing::TempDir;

struct Output {
  std::string name;
  GltfOptions::Rig rig;
  bool draco;
};

const std::vector<Output> kOutputs = {{"nodes.glb", GltfOptions::Rig::nodes, false},
                                      {"nodes.gltf", GltfOptions::Rig::nodes, false},
                                      {"skin.glb", GltfOptions::Rig::skin, false},
                                      {"nodes_draco.glb", GltfOptions::Rig::nodes, true},
                                      {"skin_draco.gltf", GltfOptions::Rig::skin, true}};

class ExternalTools : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("exporter-external");
    hand_ = new SyntheticHand(make_synthetic_hand(dir_->path()));
    pivots_mm_ = hand_->pivots_mm();
    for (const Output& o : kOutputs) {
      GltfOptions options;
      options.rig = o.rig;
      options.draco = o.draco;
      write_gltf(dir_->path() / o.name, hand_->rig, hand_->meshes, hand_->takes, pivots_mm_,
                 options);
    }
  }
  static void TearDownTestSuite() {
    delete hand_;
    delete dir_;
  }
  static std::filesystem::path file(const std::string& name) { return dir_->path() / name; }

  static TempDir* dir_;
  static SyntheticHand* hand_;
  static std::vector<Eigen::Vector3d> pivots_mm_;
};
TempDir* ExternalTools::dir_ = nullptr;
SyntheticHand* ExternalTools::hand_ = nullptr;
std::vector<Eigen::Vector3d> ExternalTools::pivots_mm_;

TEST_F(ExternalTools, KhronosValidatorReportsNoErrorsOrWarnings) {
  REQUIRE_TOOL(have_validator(), "node with tests/external/node_modules/gltf-validator (npm ci)");
  for (const Output& o : kOutputs) {
    std::string report;
    const int status = run_command(
        "node " + shell_quoted(kExternal / "validate.mjs") + " " + shell_quoted(file(o.name)),
        report);
    EXPECT_EQ(status, 0) << o.name << ":\n" << report;
    EXPECT_NE(report.find("0 errors, 0 warnings"), std::string::npos) << report;
    std::cout << report;  // the infos, for the log
  }
}

TEST_F(ExternalTools, ValidatorCatchesABrokenFile) {
  REQUIRE_TOOL(have_validator(), "node with tests/external/node_modules/gltf-validator (npm ci)");
  // Same JSON with the POSITION bounds removed: the validator must complain (so a pass above
  // means something).
  std::ifstream in(file("nodes.gltf"));
  nlohmann::json gltf = nlohmann::json::parse(in);
  for (auto& accessor : gltf["accessors"]) accessor.erase("min");
  std::ofstream(file("broken.gltf")) << gltf.dump();
  std::string report;
  EXPECT_EQ(run_command("node " + shell_quoted(kExternal / "validate.mjs") + " " +
                            shell_quoted(file("broken.gltf")),
                        report),
            1)
      << report;
}

TEST_F(ExternalTools, AssimpLoadsEveryOutput) {
  REQUIRE_TOOL(have_command("assimp"), "assimp (Debian assimp-utils)");
  for (const Output& o : kOutputs) {
    std::string report;
    EXPECT_EQ(run_command("assimp info " + shell_quoted(file(o.name)), report), 0)
        << o.name << ":\n"
        << report;
    EXPECT_EQ(report.find("ERROR"), std::string::npos) << o.name << ":\n" << report;
    // Every mesh decoded (Draco too): 5 segments × 42 vertices / 80 triangles, both takes.
    EXPECT_TRUE(std::regex_search(report, std::regex("Vertices: +210\n"))) << o.name << report;
    EXPECT_TRUE(std::regex_search(report, std::regex("Faces: +400\n"))) << o.name << report;
    EXPECT_TRUE(std::regex_search(report, std::regex("Animations: +2\n"))) << o.name << report;
  }
}

TEST_F(ExternalTools, BlenderImportsHierarchyActionsAndMotions) {
  REQUIRE_TOOL(have_command("blender"), "blender (Debian blender)");
  ASSERT_TRUE(std::filesystem::exists(GLOVEBAKE_BLENDER_DRACO)) << GLOVEBAKE_BLENDER_DRACO;
  for (const Output& o : kOutputs) {
    const bool skin = o.rig == GltfOptions::Rig::skin;
    const GltfMotion motion = read_gltf_motion(file(o.name));
    const auto expected = file(o.name + ".expected.json");
    std::vector<std::size_t> vertex_counts;
    for (const TriangleMesh& mesh : hand_->meshes) vertex_counts.push_back(mesh.vertex_count());
    std::vector<ExpectedTake> takes;
    for (const PoseTrack& take : hand_->takes) takes.push_back(expected_take(hand_->rig, take));
    std::ofstream(expected)
        << blender_expectations(hand_->rig, vertex_counts, takes, motion, pivots_mm_, skin).dump(1);
    std::string report;
    const int status =
        run_command(blender_check_command(file(o.name), expected, GLOVEBAKE_BLENDER_DRACO), report);
    EXPECT_EQ(status, 0) << o.name << ":\n" << report;
    // 2 takes × 3 checked keys × 5 segments × 3 markers.
    EXPECT_NE(
        report.find("blender_check: " + file(o.name).string() + ": 90 marker checks, 0 failures"),
        std::string::npos)
        << report;
    if (o.draco) {  // decoded by our libextern_draco.so, without complaint
      EXPECT_NE(report.find("INFO: Draco Decoder: Decode primitive"), std::string::npos) << report;
      EXPECT_EQ(report.find("ERROR"), std::string::npos) << report;
      EXPECT_EQ(report.find("WARNING"), std::string::npos) << report;
    }
  }
}

}  // namespace
}  // namespace glovebake
