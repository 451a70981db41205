// Exports of the synthetic hand checked by other people's readers: the Khronos glTF-Validator
// (tests/external/validate.mjs), assimp (`assimp info`) and Blender's glTF importer
// (tests/external/blender_check.py, Draco through our libextern_draco.so).
// A missing tool skips the test, except under CI=true, where it fails.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <cstdio>
#include <iostream>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <regex>
#include <string>

#include "exporter/read_gltf_motion.h"
#include "exporter/write_gltf.h"
#include "tests/exporter/synthetic_hand.h"

namespace glovebake {
namespace {

using testing::make_synthetic_hand;
using testing::SyntheticHand;
using testing::TempDir;

const std::filesystem::path kExternal = std::filesystem::path(GLOVEBAKE_SOURCE_DIR) / "tests/external";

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

bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

// Runs a shell command, returns its exit status and combined output.
int run(const std::string& command, std::string& output) {
  output.clear();
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen((command + " 2>&1").c_str(), "r"), pclose);
  if (!pipe) return -1;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe.get())) output.append(buffer, n);
  const int status = pclose(pipe.release());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool have_command(const std::string& name) {
  std::string ignored;
  return run("command -v " + name, ignored) == 0;
}

#define REQUIRE_TOOL(available, what)                                           \
  do {                                                                          \
    if (!(available)) {                                                         \
      if (in_ci()) FAIL() << what << " is missing, and CI=true requires it";    \
      GTEST_SKIP() << what << " is missing (scripts/install-deps.sh --test)";   \
    }                                                                           \
  } while (false)

class ExternalTools : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("exporter-external");
    hand_ = new SyntheticHand(make_synthetic_hand(dir_->path()));
    for (const Output& o : kOutputs) {
      GltfOptions options;
      options.rig = o.rig;
      options.draco = o.draco;
      const GltfSummary summary =
          write_gltf(dir_->path() / o.name, hand_->rig, hand_->meshes, hand_->takes, options);
      pivots_mm_ = summary.pivots_mm;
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
  REQUIRE_TOOL(have_command("node") &&
                   std::filesystem::exists(kExternal / "node_modules/gltf-validator/package.json"),
               "node with tests/external/node_modules/gltf-validator (npm ci)");
  for (const Output& o : kOutputs) {
    std::string report;
    const int status =
        run("node " + quoted(kExternal / "validate.mjs") + " " + quoted(file(o.name)), report);
    EXPECT_EQ(status, 0) << o.name << ":\n" << report;
    EXPECT_NE(report.find("0 errors, 0 warnings"), std::string::npos) << report;
    std::cout << report;  // the infos, for the log
  }
}

TEST_F(ExternalTools, ValidatorCatchesABrokenFile) {
  REQUIRE_TOOL(have_command("node") &&
                   std::filesystem::exists(kExternal / "node_modules/gltf-validator/package.json"),
               "node with tests/external/node_modules/gltf-validator (npm ci)");
  // Same JSON with the POSITION bounds removed: the validator must complain (so a pass above
  // means something).
  std::ifstream in(file("nodes.gltf"));
  nlohmann::json gltf = nlohmann::json::parse(in);
  for (auto& accessor : gltf["accessors"]) accessor.erase("min");
  std::ofstream(file("broken.gltf")) << gltf.dump();
  std::string report;
  EXPECT_EQ(run("node " + quoted(kExternal / "validate.mjs") + " " + quoted(file("broken.gltf")),
                report),
            1)
      << report;
}

TEST_F(ExternalTools, AssimpLoadsEveryOutput) {
  REQUIRE_TOOL(have_command("assimp"), "assimp (Debian assimp-utils)");
  for (const Output& o : kOutputs) {
    std::string report;
    EXPECT_EQ(run("assimp info " + quoted(file(o.name)), report), 0) << o.name << ":\n" << report;
    EXPECT_EQ(report.find("ERROR"), std::string::npos) << o.name << ":\n" << report;
    // Every mesh decoded (Draco too): 5 segments × 42 vertices / 80 triangles, both takes.
    EXPECT_TRUE(std::regex_search(report, std::regex("Vertices: +210\n"))) << o.name << report;
    EXPECT_TRUE(std::regex_search(report, std::regex("Faces: +400\n"))) << o.name << report;
    EXPECT_TRUE(std::regex_search(report, std::regex("Animations: +2\n"))) << o.name << report;
  }
}

// Blender's frame is Z-up: blender (x, y, z) = glTF (x, −z, y).
Eigen::Vector3d to_blender(const Eigen::Vector3d& gltf) { return {gltf.x(), -gltf.z(), gltf.y()}; }

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json blender_expectations(const SyntheticHand& hand, const GltfMotion& motion,
                                    const std::vector<Eigen::Vector3d>& pivots_mm, bool skin) {
  const Eigen::Matrix4d c = rig_to_gltf(GltfOptions::UpAxis::z_up);
  auto blender = [&](const Eigen::Vector3d& p_mm) {
    return to_blender(c.topLeftCorner<3, 3>() * p_mm);
  };
  nlohmann::json out;
  out["mode"] = skin ? "skin" : "nodes";
  out["scene_fps"] = 30;
  out["tolerance_m"] = 1e-5;  // 0.01 mm
  for (std::size_t s = 0; s < hand.rig.segments.size(); ++s) {
    const Segment& segment = hand.rig.segments[s];
    nlohmann::json j;
    j["name"] = segment.name;
    j["parent"] = segment.parent < 0 ? nlohmann::json(nullptr)
                                     : nlohmann::json(hand.rig.segments[segment.parent].name);
    const Eigen::Vector3d parent_pivot =
        segment.parent < 0 ? Eigen::Vector3d::Zero() : pivots_mm[segment.parent];
    j["rest_location"] = vec(blender(pivots_mm[s] - parent_pivot));
    for (int m : segment.markers) {
      const Eigen::Vector3d p = hand.rig.reference_mm[m];
      j["markers_world_rest"].push_back(vec(blender(p)));
      j["markers_local"].push_back(vec(blender(p - pivots_mm[s])));
    }
    j["vertex_count"] = hand.meshes[s].vertex_count();
    out["segments"].push_back(j);
  }
  for (std::size_t t = 0; t < hand.takes.size(); ++t) {
    const PoseTrack& take = hand.takes[t];
    nlohmann::json j;
    j["name"] = take.name;
    j["fps"] = take.fps;
    j["frame_count"] = take.frame_count();
    for (const Segment& segment : hand.rig.segments) j["max_keys"][segment.name] = 0;
    for (const GltfChannel& channel : motion.animations[t].channels) {
      auto& keys = j["max_keys"][motion.nodes[channel.node].name];
      keys = std::max(keys.get<std::size_t>(), channel.times_s.size());
    }
    const std::size_t last = take.frame_count() - 1;
    for (std::size_t k : {std::size_t{0}, last / 2, last}) {
      nlohmann::json check;
      check["key"] = k;
      check["time_s"] = static_cast<double>(static_cast<float>(static_cast<double>(k) / take.fps));
      for (std::size_t s = 0; s < hand.rig.segments.size(); ++s) {
        for (int m : hand.rig.segments[s].markers) {
          check["markers"][hand.rig.segments[s].name].push_back(
              vec(blender(take.at(k, s).apply(hand.rig.reference_mm[m]))));
        }
      }
      j["checks"].push_back(check);
    }
    out["takes"].push_back(j);
  }
  return out;
}

TEST_F(ExternalTools, BlenderImportsHierarchyActionsAndMotions) {
  REQUIRE_TOOL(have_command("blender"), "blender (Debian blender)");
  ASSERT_TRUE(std::filesystem::exists(GLOVEBAKE_BLENDER_DRACO)) << GLOVEBAKE_BLENDER_DRACO;
  for (const Output& o : kOutputs) {
    const bool skin = o.rig == GltfOptions::Rig::skin;
    const GltfMotion motion = read_gltf_motion(file(o.name));
    const auto expected = file(o.name + ".expected.json");
    std::ofstream(expected) << blender_expectations(*hand_, motion, pivots_mm_, skin).dump(1);
    std::string report;
    const int status =
        run("BLENDER_EXTERN_DRACO_LIBRARY_PATH=" + quoted(GLOVEBAKE_BLENDER_DRACO) +
                " blender -b --factory-startup --python-exit-code 1 --python " +
                quoted(kExternal / "blender_check.py") + " -- " + quoted(file(o.name)) + " " +
                quoted(expected),
            report);
    EXPECT_EQ(status, 0) << o.name << ":\n" << report;
    // 2 takes × 3 checked keys × 5 segments × 3 markers.
    EXPECT_NE(report.find("blender_check: " + file(o.name).string() +
                          ": 90 marker checks, 0 failures"),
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
