#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "core/errors.h"
#include "exporter/write_model.h"
#include "importers/read_model.h"
#include "posing/pose.h"
#include "posing/select_completion.h"
#include "tests/posing/helpers.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using testing::TempDir;

HandModel chain_model(CompletionMethod method) {
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(7);
  const auto truth = test::chord_truth(rig, rng, 10.0, 200.0);
  std::vector<PostureExample> examples;
  for (int k = 0; k < 5; ++k) {
    const double x = 10.0 + 45.0 * k;
    examples.push_back(test::truth_example(rig, truth, "e" + std::to_string(k),
                                           {x, 0.5 * x + 3, 0.0}, test::random_placement(rng)));
  }
  CalibrateOptions options;
  options.method = method;
  return calibrate(rig, examples, options);
}

// Both completions pose the three-segment chain bit-identically at every glove vector.
void expect_same_poses(const CompletionModel& a, const CompletionModel& b,
                       const std::vector<std::vector<double>>& gloves) {
  std::vector<RigidMotion> pa(3), pb(3);
  for (const std::vector<double>& phi : gloves) {
    pose_frame(a, phi, pa);
    pose_frame(b, phi, pb);
    for (int n = 0; n < 3; ++n) {
      EXPECT_EQ(pa[n].rotation.coeffs(), pb[n].rotation.coeffs());
      EXPECT_EQ(pa[n].translation_mm, pb[n].translation_mm);
    }
  }
}

// Glove vectors along the chain models' examples.
const std::vector<std::vector<double>> kChainGloves = {
    {0.0, 0.0, 1.0}, {33.3, 0.4 * 33.3, 1.0}, {120.0, 0.4 * 120.0, 1.0}, {260.0, 0.4 * 260.0, 1.0}};

TEST(ModelFile, RoundTripGivesTheSameModelAndPoses) {
  for (CompletionMethod method :
       {CompletionMethod::idw1, CompletionMethod::idw2, CompletionMethod::linear}) {
    SCOPED_TRACE(std::string(method_name(method)));
    TempDir dir;
    const HandModel model = chain_model(method);
    write_model(dir / "model.json", model);
    const HandModel back = read_model(dir / "model.json");

    EXPECT_EQ(back.method, model.method);
    EXPECT_EQ(back.rig.name, model.rig.name);
    EXPECT_EQ(back.rig.sensors, model.rig.sensors);
    EXPECT_EQ(back.rig.marker_names, model.rig.marker_names);
    ASSERT_EQ(back.rig.segments.size(), model.rig.segments.size());
    for (std::size_t n = 0; n < model.rig.segments.size(); ++n) {
      EXPECT_EQ(back.rig.segments[n].parent, model.rig.segments[n].parent);
      EXPECT_EQ(back.rig.segments[n].sensor, model.rig.segments[n].sensor);
      EXPECT_EQ(back.rig.segments[n].markers, model.rig.segments[n].markers);
    }
    for (std::size_t m = 0; m < model.rig.reference_mm.size(); ++m) {
      EXPECT_EQ(back.rig.reference_mm[m], model.rig.reference_mm[m]);  // exact
    }
    ASSERT_EQ(back.tables.size(), model.tables.size());
    for (std::size_t n = 1; n < model.tables.size(); ++n) {
      EXPECT_EQ(back.tables[n].origin_mm, model.tables[n].origin_mm);
      ASSERT_EQ(back.tables[n].examples.size(), model.tables[n].examples.size());
      for (std::size_t k = 0; k < model.tables[n].examples.size(); ++k) {
        const auto& a = model.tables[n].examples[k];
        const auto& b = back.tables[n].examples[k];
        EXPECT_EQ(a.name, b.name);
        EXPECT_EQ(a.phi, b.phi);
        EXPECT_EQ(a.motion.rotation.coeffs(), b.motion.rotation.coeffs());
        EXPECT_EQ(a.motion.translation_mm, b.motion.translation_mm);
        EXPECT_EQ(a.residual_mm, b.residual_mm);
      }
    }
    EXPECT_EQ(back.sensor_ranges[0].min, model.sensor_ranges[0].min);
    EXPECT_EQ(back.sensor_ranges[1].max, model.sensor_ranges[1].max);
    ASSERT_EQ(back.residuals.size(), model.residuals.size());

    expect_same_poses(model.completion, back.completion, kChainGloves);  // bit-identical
  }
}

// Coupled models (beyond the paper) need the examples' coupled sensor values: they are stored
// per table, read back, and the rebuilt model poses bit-identically; a file without them (as
// written before coupled models) still reads, and completes without coupling.
TEST(ModelFile, CoupledSensorsRoundTripAndOldFilesStillRead) {
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(5);
  const Eigen::Quaterniond b(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
  std::vector<PostureExample> examples;
  for (int k = 0; k < 10; ++k) {
    const double x = 20.0 * k, spare = 40.0 + 97.0 * std::fmod(0.37 * k, 1.0);
    std::vector<Eigen::Quaterniond> q = {
        Eigen::Quaterniond::Identity(),
        Eigen::Quaterniond(Eigen::AngleAxisd((spare - 90.0) / 200.0, Eigen::Vector3d::UnitZ())) *
            Eigen::Quaterniond(Eigen::AngleAxisd(0.008 * x, Eigen::Vector3d::UnitY())),
        Eigen::Quaterniond(Eigen::AngleAxisd(0.004 * x, Eigen::Vector3d::UnitY()))};
    std::vector<Eigen::Vector3d> t(3, Eigen::Vector3d::Zero());
    examples.push_back({"e" + std::to_string(k),
                        {x, x, spare},
                        test::posed(rig, q, t, test::random_placement(rng)),
                        {}});
  }
  CalibrateOptions options;
  options.method = CompletionMethod::coupled;
  const HandModel model = calibrate(rig, examples, options);
  ASSERT_EQ(model.completion.segments[1].method(), CompletionMethod::coupled);
  TempDir dir;
  write_model(dir / "model.json", model);
  const HandModel back = read_model(dir / "model.json");
  for (std::size_t n = 1; n < 3; ++n) {
    EXPECT_EQ(back.tables[n].coupled_sensors, model.tables[n].coupled_sensors);
    for (std::size_t k = 0; k < examples.size(); ++k) {
      EXPECT_EQ(back.tables[n].examples[k].coupled_phi, model.tables[n].examples[k].coupled_phi);
    }
  }
  expect_same_poses(model.completion, back.completion,
                    {{0.0, 0.0, 60.0}, {55.5, 55.5, 76.65}, {170.0, 170.0, 111.0}});
  // Old file: strip the coupled data.
  nlohmann::json root = nlohmann::json::parse(testing::read_text(dir / "model.json"));
  for (auto& table : root["tables"]) {
    table.erase("coupled_sensors");
    table.erase("choice");
    for (auto& e : table["examples"]) e.erase("coupled_phi");
  }
  const HandModel old = read_model(dir.write("old.json", root.dump()));
  EXPECT_TRUE(old.tables[1].coupled_sensors.empty());
  EXPECT_NE(old.completion.segments[1].method(), CompletionMethod::coupled);
  // Damaged coupled data is an input error with its place.
  root = nlohmann::json::parse(testing::read_text(dir / "model.json"));
  root["tables"][1]["coupled_sensors"][0] = "s_nope";
  EXPECT_INPUT_ERROR(read_model(dir.write("bad1.json", root.dump())), "/tables/1/coupled_sensors/0",
                     "unknown sensor");
  root = nlohmann::json::parse(testing::read_text(dir / "model.json"));
  root["tables"][1]["examples"][0]["coupled_phi"] = nlohmann::json::array();
  EXPECT_INPUT_ERROR(read_model(dir.write("bad2.json", root.dump())),
                     "/tables/1/examples/0/coupled_phi", "one value per coupled sensor");
}

// Methods that choose per segment by leave-one-out error keep each segment's choice in the
// file; reading refits that model (bit-identical) instead of selecting again, and a damaged
// choice is an input error with its place.
TEST(ModelFile, PerSegmentChoicesAreKeptAndRead) {
  for (CompletionMethod method : {CompletionMethod::automatic, CompletionMethod::kinematic}) {
    SCOPED_TRACE(std::string(method_name(method)));
    TempDir dir;
    const HandModel model = chain_model(method);
    write_model(dir / "model.json", model);
    nlohmann::json root = nlohmann::json::parse(testing::read_text(dir / "model.json"));
    EXPECT_FALSE(root["tables"][0].contains("choice"));  // the root has nothing to choose
    for (std::size_t n = 1; n < 3; ++n) {
      ASSERT_TRUE(root["tables"][n].contains("choice"));
      EXPECT_EQ(root["tables"][n]["choice"]["method"],
                method_name(model.completion.segments[n].method()));
    }
    const HandModel back = read_model(dir / "model.json");
    for (std::size_t n = 0; n < 3; ++n) {
      EXPECT_EQ(back.completion.segments[n].method(), model.completion.segments[n].method());
      EXPECT_EQ(candidate_of(back.completion.segments[n]).variant,
                candidate_of(model.completion.segments[n]).variant);
      const double loo = model.completion.segments[n].loo_error_mm;
      if (std::isnan(loo)) {
        EXPECT_TRUE(std::isnan(back.completion.segments[n].loo_error_mm));
      } else {
        EXPECT_EQ(back.completion.segments[n].loo_error_mm, loo);
      }
    }
    expect_same_poses(model.completion, back.completion, kChainGloves);
    // The file's choice is what is used (not a new selection).
    root["tables"][2]["choice"] = {{"method", "idw2"}, {"loo_error_mm", 1.5}};
    const HandModel chosen = read_model(dir.write("chosen.json", root.dump()));
    EXPECT_EQ(chosen.completion.segments[2].method(), CompletionMethod::idw2);
    EXPECT_EQ(chosen.completion.segments[2].loo_error_mm, 1.5);
    EXPECT_EQ(chosen.completion.segments[1].method(), model.completion.segments[1].method());

    root["tables"][2]["choice"] = {{"method", "kinematic"}, {"variant", 99}, {"loo_error_mm", 1.0}};
    EXPECT_INPUT_ERROR(read_model(dir.write("bad1.json", root.dump())), "/tables/2/choice/variant",
                       "no such variant");
    root["tables"][2]["choice"] = {{"method", "auto"}, {"loo_error_mm", 1.0}};
    EXPECT_INPUT_ERROR(read_model(dir.write("bad2.json", root.dump())), "/tables/2/choice/method",
                       "auto");
    root["tables"][2]["choice"] = {
        {"method", "coupled"}, {"variant", 0}, {"coupled_slots", {5}}, {"loo_error_mm", 1.0}};
    EXPECT_INPUT_ERROR(read_model(dir.write("bad3.json", root.dump())),
                       "/tables/2/choice/coupled_slots/0", "coupled_sensors");
  }
}

TEST(ModelFile, RejectsDamagedModels) {
  TempDir dir;
  write_model(dir / "model.json", chain_model(CompletionMethod::linear));
  const std::string text = testing::read_text(dir / "model.json");
  struct Case {
    std::string from, to;
    std::vector<const char*> expected;
  };
  const std::vector<Case> cases = {
      {"\"glovebake-model/1\"", "\"glovebake-model/9\"", {"/format"}},
      {"\"method\": \"linear\"",
       "\"method\": \"spline\"",
       {"/method", "unknown completion method"}},
      {"\"parent\": \"palm\"",
       "\"parent\": \"distal\"",
       {"/hand/segments/1/parent", "not an earlier segment"}},
      {"\"sensor\": \"s_prox\"",
       "\"sensor\": \"s_nope\"",
       {"/hand/segments/1/sensor", "unknown sensor"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    std::string damaged = text;
    auto at = damaged.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    damaged.replace(at, c.from.size(), c.to);
    const auto path = dir.write("damaged.json", damaged);
    try {
      read_model(path);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& error) {
      for (const char* fragment : c.expected)
        EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos) << error.what();
    }
  }
  EXPECT_INPUT_ERROR(read_model(dir.write("cut.json", text.substr(0, text.size() / 2))),
                     "cut.json:byte", "invalid JSON");
}

// Fuzz finding (fuzz_read_model): a number beyond double made nlohmann throw out_of_range,
// which is not a parse_error, so it left the reader as another exception. The input as found.
TEST(ModelFile, NumberOverflowIsAnInputErrorWithItsByte) {
  TempDir dir;
  EXPECT_INPUT_ERROR(read_model(dir.write("model.json", "1e400\x08")), "model.json:byte 5",
                     "invalid JSON: number overflow parsing '1e400'");
  EXPECT_INPUT_ERROR(read_model(dir.write("deep.json", R"({"format": [1, -1e999]})")),
                     "deep.json:byte 21", "number overflow");
}

}  // namespace
}  // namespace glovebake

namespace glovebake {
namespace {

// Mesh paths are stored relative to the model file: the folder with the model and its meshes
// can move (or be mounted elsewhere), and a mesh that is not there names the model.
TEST(ModelFile, MeshPathsAreRelativeToTheModelSoTheFolderCanMove) {
  TempDir dir;
  std::filesystem::create_directories(dir / "a/meshes");
  HandModel model = chain_model(CompletionMethod::linear);
  for (const Segment& s : model.rig.segments)
    std::ofstream(dir / "a/meshes" / (s.name + ".ply")) << "ply\n";
  for (Segment& s : model.rig.segments)
    s.mesh_path = (dir / "a/meshes" / (s.name + ".ply")).string();
  write_model(dir / "a/model.json", model);
  const nlohmann::json j = nlohmann::json::parse(testing::read_text(dir / "a/model.json"));
  EXPECT_EQ(j["hand"]["segments"][1]["mesh"], "meshes/proximal.ply");

  std::filesystem::rename(dir / "a", dir / "b");
  const HandModel moved = read_model(dir / "b/model.json");
  EXPECT_EQ(std::filesystem::path(moved.rig.segments[1].mesh_path),
            (dir / "b/meshes/proximal.ply").lexically_normal());

  std::filesystem::remove(dir / "b/meshes/distal.ply");
  const std::string missing = (dir / "b/meshes/distal.ply").lexically_normal().string();
  EXPECT_INPUT_ERROR(read_model(dir / "b/model.json"), "model.json:/hand/segments/2/mesh",
                     missing.c_str());
}

}  // namespace
}  // namespace glovebake

namespace glovebake {
namespace {

TriangleMesh odd_mesh(int seed) {
  TriangleMesh mesh;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uniform(-50.0f, 50.0f);
  for (int v = 0; v < 7; ++v) {
    mesh.positions_mm.emplace_back(uniform(rng), uniform(rng), 1e-30f * float(v));
    mesh.normals.push_back(Eigen::Vector3f(uniform(rng), uniform(rng), 1.0f).normalized());
    mesh.uvs.emplace_back(0.1f * float(v), 1.0f / 3.0f);
    mesh.colors.emplace_back(0.5f, 0.25f, 1.0f / 7.0f, 1.0f);
  }
  for (std::uint32_t t = 0; t + 2 < 7; ++t) mesh.triangles.push_back({t, t + 1, t + 2});
  return mesh;
}

// calibrate --embed-meshes: the meshes inside the model, read back bit for bit, with no file
// beside the model; a damaged array names its member.
TEST(ModelFile, EmbeddedMeshesRoundTripExactlyAndAreChecked) {
  TempDir dir;
  HandModel model = chain_model(CompletionMethod::linear);
  for (std::size_t n = 0; n < model.rig.segments.size(); ++n) {
    TriangleMesh mesh = odd_mesh(int(n));
    if (n == 2) mesh.normals.clear(), mesh.uvs.clear(), mesh.colors.clear();  // optional arrays
    model.rig.segments[n].embedded_mesh = std::make_shared<const TriangleMesh>(mesh);
  }
  write_model(dir / "model.json", model);
  const std::string text = testing::read_text(dir / "model.json");
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_FALSE(j["hand"]["segments"][1].contains("mesh"));
  EXPECT_EQ(j["hand"]["segments"][1]["mesh_data"]["vertices"], 7);
  EXPECT_FALSE(j["hand"]["segments"][2]["mesh_data"].contains("normals"));

  const HandModel back = read_model(dir / "model.json");
  for (std::size_t n = 0; n < model.rig.segments.size(); ++n) {
    SCOPED_TRACE(n);
    ASSERT_TRUE(back.rig.segments[n].embedded_mesh);
    EXPECT_TRUE(back.rig.segments[n].mesh_path.empty());
    const TriangleMesh& a = *model.rig.segments[n].embedded_mesh;
    const TriangleMesh& b = *back.rig.segments[n].embedded_mesh;
    EXPECT_EQ(a.positions_mm, b.positions_mm);  // bit for bit, denormal-sized z included
    EXPECT_EQ(a.normals, b.normals);
    EXPECT_EQ(a.uvs, b.uvs);
    EXPECT_EQ(a.colors, b.colors);
    EXPECT_EQ(a.triangles, b.triangles);
  }

  struct Case {
    std::string from, to;
    const char* place;
    const char* what;
  };
  const std::string indices = j["hand"]["segments"][0]["mesh_data"]["indices"];
  const std::string positions = j["hand"]["segments"][0]["mesh_data"]["positions_mm"];
  const std::vector<Case> cases = {
      {"\"vertices\": 7", "\"vertices\": 6", "/hand/segments/0/mesh_data/positions_mm",
       "84 bytes, expected 72"},
      {"\"vertices\": 7", "\"vertices\": 1e15", "/hand/segments/0/mesh_data/vertices",
       "not a count this file can hold"},
      {indices, indices.substr(0, indices.size() - 4) + "!!!!",
       "/hand/segments/0/mesh_data/indices", "not base64"},
      {positions, positions.substr(0, 12) + "////" + positions.substr(16),
       "/hand/segments/0/mesh_data/positions_mm", "non-finite position"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to.substr(0, 40));
    std::string damaged = text;
    const std::size_t at = damaged.find(c.from);
    ASSERT_NE(at, std::string::npos);
    damaged.replace(at, c.from.size(), c.to);
    const std::string place = std::string("damaged.json:") + c.place;
    EXPECT_INPUT_ERROR(read_model(dir.write("damaged.json", damaged)), place.c_str(), c.what);
  }
}

}  // namespace
}  // namespace glovebake
