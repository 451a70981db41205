// `glovebake bake` and `glovebake pose` end to end on the sample hand (18 segments): the baked
// motion read back equals `glovebake predict`, the Khronos validator, Blender and assimp accept
// every output, bad input fails cleanly, and a static pose is the completed motion.
// A missing external tool skips its test, except under CI=true, where it fails.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "core/markers.h"
#include "exporter/write_gltf.h"
#include "importers/read_glove_csv.h"
#include "importers/read_gltf_motion.h"
#include "importers/read_markers.h"
#include "importers/read_mesh.h"
#include "importers/read_model.h"
#include "posing/pose.h"
#include "tests/cli/run_glovebake.h"
#include "tests/external_tools.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using testing::blender_check_command;
using testing::blender_expectations;
using testing::ExpectedTake;
using testing::have_command;
using testing::have_validator;
using testing::kExternal;
using testing::run_command;
using testing::shell_quoted;
using testing::TempDir;

using testing::glovebake;
using testing::Invocation;

Eigen::Vector3d transform(const Eigen::Matrix4d& m, const Eigen::Vector3d& p) {
  return m.topLeftCorner<3, 3>() * p + m.topRightCorner<3, 1>();
}

// Every file in `dir` (names only): what a failed command must not add to.
std::vector<std::string> listing(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// The node origins of an export, rig frame: each segment node's rest world is a translation to
// C · pivot (skin joints included).
std::vector<Eigen::Vector3d> pivots_mm(const GltfMotion& motion, const HandRig& rig) {
  const Eigen::Matrix4d c_inverse = rig_to_gltf(GltfOptions::UpAxis::z_up).inverse();
  std::vector<Eigen::Vector3d> pivots;
  for (const Segment& s : rig.segments) {
    const int n = motion.find_node(s.name);
    EXPECT_GE(n, 0) << s.name;
    pivots.push_back(n < 0
                         ? Eigen::Vector3d::Zero()
                         : transform(c_inverse, motion.nodes[n].rest_world.topRightCorner<3, 1>()));
  }
  return pivots;
}

std::string shortest(double v) {
  char buffer[64];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, v).ptr;
  return std::string(buffer, end);
}

// One baked take of a test file, with predict's markers for the same take.
struct Take {
  std::string csv;       // path of the glove take
  std::string name;      // the animation's name (the file stem)
  double fps = 0.0;      // its rate (uniform in the sample)
  MarkerData predicted;  // `glovebake predict` on it
};

struct Output {
  std::string file;
  bool skin = false;
  bool draco = false;
  std::vector<std::size_t> takes;  // indices into BakeTest::takes_
};

// The sample, a model and every bake and predict of the suite are made once.
class BakeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    ASSERT_EQ(glovebake("sample -o " + shell_quoted(sample(""))).exit_code, 0);
    const Invocation calibrate = glovebake("calibrate " + sample("hand.json") + " " +
                                           sample("examples.json") + " -o " + path("model.json"));
    ASSERT_EQ(calibrate.exit_code, 0) << calibrate.output;
    model_ = new HandModel(read_model(path("model.json")));

    // The fist-to-open take (120 Hz) and the held-out posture's glove hold (100 Hz).
    std::string hold;
    for (const auto& e : std::filesystem::directory_iterator(sample("eval"))) {
      if (e.path().string().ends_with(".glove.csv")) hold = e.path().string();
    }
    ASSERT_FALSE(hold.empty());
    takes_ = new std::vector<Take>{{sample("takes/fist_to_open.csv"), "fist_to_open", 120.0, {}},
                                   {hold, std::filesystem::path(hold).stem().string(), 100.0, {}}};
    for (std::size_t t = 0; t < takes_->size(); ++t) {
      Take& take = (*takes_)[t];
      const std::string trc = path("predicted_" + std::to_string(t) + ".trc");
      const Invocation predict =
          glovebake("predict " + path("model.json") + " " + take.csv + " -o " + trc);
      ASSERT_EQ(predict.exit_code, 0) << predict.output;
      take.predicted = read_markers(trc);
    }

    outputs_ = new std::vector<Output>{{"plain.glb", false, false, {0}},
                                       {"skin.glb", true, false, {0}},
                                       {"draco.glb", false, true, {0}},
                                       {"two.gltf", false, false, {0, 1}}};
    for (const Output& o : *outputs_) {
      std::string command = "bake " + path("model.json");
      for (std::size_t t : o.takes) command += " " + (*takes_)[t].csv;
      command += std::string(o.skin ? " --rig skin" : "") + (o.draco ? " --draco" : "") + " -o " +
                 path(o.file);
      const Invocation bake = glovebake(command);
      ASSERT_EQ(bake.exit_code, 0) << bake.output;
      ASSERT_NE(bake.output.find("wrote " + path(o.file)), std::string::npos) << bake.output;
    }
  }
  static void TearDownTestSuite() {
    delete outputs_;
    delete takes_;
    delete model_;
    delete dir_;
  }
  static std::string sample(const std::string& name) {
    return (dir_->path() / "s" / name).string();
  }
  static std::string path(const std::string& name) { return (dir_->path() / name).string(); }
  static const HandRig& rig() { return model_->rig; }

  static std::vector<TriangleMesh> meshes() {
    std::vector<TriangleMesh> out;
    for (const Segment& s : rig().segments)
      out.push_back(read_mesh(s.mesh_path, rig().mesh_units_to_mm));
    return out;
  }

  static TempDir* dir_;
  static HandModel* model_;
  static std::vector<Take>* takes_;
  static std::vector<Output>* outputs_;
};
TempDir* BakeTest::dir_ = nullptr;
HandModel* BakeTest::model_ = nullptr;
std::vector<Take>* BakeTest::takes_ = nullptr;
std::vector<Output>* BakeTest::outputs_ = nullptr;

TEST_F(BakeTest, SampleTakesAreUniformSoPredictFramesAreBakeKeys) {
  for (const Take& take : *takes_) {
    const GloveTake glove = read_glove_csv(take.csv);
    ASSERT_GT(glove.frame_count(), 100u);
    ASSERT_EQ(take.predicted.frame_count(), glove.frame_count());
    for (std::size_t f = 0; f < glove.frame_count(); ++f) {
      ASSERT_NEAR(glove.times_s[f] - glove.times_s[0], double(f) / take.fps, 1e-9)
          << take.csv << " row " << f;
    }
  }
}

// Each animation's extras name two float accessors (docs/formats.md): the glove stream its keys
// were posed from, and the completion spread per segment.
TEST_F(BakeTest, EveryAnimationCarriesItsGloveStreamAndSpreadInItsExtras) {
  std::ifstream in(path("two.gltf"));
  const nlohmann::json json = nlohmann::json::parse(in);
  std::ifstream bin_in(path("two.bin"), std::ios::binary);
  const std::string bin((std::istreambuf_iterator<char>(bin_in)), std::istreambuf_iterator<char>());
  const auto table = [&](const nlohmann::json& entry) {
    const nlohmann::json& accessor = json["accessors"][entry["accessor"].get<std::size_t>()];
    EXPECT_EQ(accessor["componentType"], 5126);
    const nlohmann::json& view = json["bufferViews"][accessor["bufferView"].get<std::size_t>()];
    std::vector<float> values(accessor["count"].get<std::size_t>());
    std::memcpy(values.data(), bin.data() + view.value("byteOffset", 0), values.size() * 4);
    return values;
  };
  ASSERT_EQ(json["animations"].size(), 2u);
  for (std::size_t t = 0; t < 2; ++t) {
    const Take& take = (*takes_)[t];
    SCOPED_TRACE(take.name);
    const nlohmann::json& extras = json["animations"][t]["extras"];
    const std::size_t frames = extras["frames"];
    const nlohmann::json& sensors = extras["glovebake_sensors"];
    EXPECT_EQ(sensors["unit"], "counts");
    EXPECT_EQ(sensors["columns"].get<std::vector<std::string>>(), rig().sensors);
    const std::vector<float> glove = table(sensors);
    ASSERT_EQ(glove.size(), frames * rig().sensors.size());
    // The sample's takes are uniform and clean: the stream is the file's counts.
    const GloveTake csv = read_glove_csv(take.csv);
    ASSERT_EQ(csv.frame_count(), frames);
    for (std::size_t f = 0; f < frames; f += 37) {
      for (std::size_t s = 0; s < rig().sensors.size(); ++s)
        EXPECT_EQ(glove[f * rig().sensors.size() + s], float(csv.at(f, s))) << f << " " << s;
    }
    const nlohmann::json& spread = extras["glovebake_spread"];
    EXPECT_EQ(spread["unit"], "mm");
    ASSERT_EQ(spread["columns"].size(), rig().segments.size());
    const std::vector<float> mm = table(spread);
    ASSERT_EQ(mm.size(), frames * rig().segments.size());
    for (std::size_t f = 0; f < frames; ++f) {
      const float* row = mm.data() + f * rig().segments.size();
      EXPECT_EQ(row[0], 0.0f);  // the root follows no glove value
      for (std::size_t n = 1; n < rig().segments.size(); ++n) {
        EXPECT_EQ(spread["columns"][n], rig().segments[n].name);
        EXPECT_TRUE(std::isfinite(row[n]));
        EXPECT_GE(row[n], row[rig().segments[n].parent]);  // summed along the chain
        EXPECT_LT(row[n], 50.0f);
      }
    }
  }
}

// --no-frame-tables: the same keys, no tables in the extras, and the file smaller by exactly
// the tables' floats (frames × (sensors + segments)); the spread note goes with them.
TEST_F(BakeTest, NoFrameTablesLeavesOutTheTablesAndNothingElse) {
  const std::string take = (*takes_)[0].csv;
  const Invocation with =
      glovebake("bake " + path("model.json") + " " + take + " -o " + path("tables.gltf"));
  ASSERT_EQ(with.exit_code, 0) << with.output;
  const Invocation bare = glovebake("bake " + path("model.json") + " " + take +
                                    " --no-frame-tables -o " + path("bare.gltf"));
  ASSERT_EQ(bare.exit_code, 0) << bare.output;
  EXPECT_NE(with.output.find("completion spread"), std::string::npos) << with.output;
  EXPECT_EQ(bare.output.find("completion spread"), std::string::npos) << bare.output;

  std::ifstream in(path("bare.gltf"));
  const nlohmann::json json = nlohmann::json::parse(in);
  const nlohmann::json& extras = json["animations"][0]["extras"];
  EXPECT_FALSE(extras.contains("glovebake_sensors"));
  EXPECT_FALSE(extras.contains("glovebake_spread"));
  const std::size_t frames = extras["frames"];
  EXPECT_EQ(
      std::filesystem::file_size(path("tables.bin")) - std::filesystem::file_size(path("bare.bin")),
      frames * (rig().sensors.size() + rig().segments.size()) * sizeof(float));

  const GltfMotion a = read_gltf_motion(path("tables.gltf"));
  const GltfMotion b = read_gltf_motion(path("bare.gltf"));
  ASSERT_EQ(a.animations.size(), 1u);
  ASSERT_EQ(b.animations.size(), 1u);
  EXPECT_EQ(a.animations[0].times_s, b.animations[0].times_s);
  ASSERT_EQ(a.animations[0].channels.size(), b.animations[0].channels.size());
  for (std::size_t c = 0; c < a.animations[0].channels.size(); ++c)
    EXPECT_EQ(a.animations[0].channels[c].values, b.animations[0].channels[c].values) << c;
}

// For every output, animation, key, segment and marker: (animated world × rest world⁻¹) applied
// to the reference marker in glTF units, taken back to the rig frame, is predict's position.
TEST_F(BakeTest, BakedMotionReadBackIsPredictsMarkersWithinAMicrometre) {
  const Eigen::Matrix4d c = rig_to_gltf(GltfOptions::UpAxis::z_up);
  const Eigen::Matrix4d c_inverse = c.inverse();
  for (const Output& o : *outputs_) {
    SCOPED_TRACE(o.file);
    const GltfMotion motion = read_gltf_motion(path(o.file));
    EXPECT_EQ(motion.extensions_required.size(), o.draco ? 1u : 0u);
    EXPECT_EQ(motion.skins.size(), o.skin ? 1u : 0u);
    ASSERT_EQ(motion.animations.size(), o.takes.size());
    for (std::size_t a = 0; a < o.takes.size(); ++a) {
      const Take& take = (*takes_)[o.takes[a]];
      const GltfAnimationSamples& animation = motion.animations[a];
      EXPECT_EQ(animation.name, take.name);
      ASSERT_EQ(animation.times_s.size(), take.predicted.frame_count());
      std::size_t full_channels = 0;
      for (const GltfChannel& channel : animation.channels)
        full_channels += channel.times_s.size() == animation.times_s.size();
      EXPECT_GE(full_channels, rig().segments.size() - 1);  // every segment but the forearm moves
      double worst_mm = 0.0;
      const std::size_t nodes = motion.nodes.size();
      for (std::size_t k = 0; k < animation.times_s.size(); ++k) {
        ASSERT_EQ(animation.times_s[k], double(float(double(k) / take.fps))) << k;
        for (const Segment& segment : rig().segments) {
          const int n = motion.find_node(segment.name);
          ASSERT_GE(n, 0) << segment.name;
          const Eigen::Matrix4d moved =
              animation.world[k * nodes + n] * motion.nodes[n].rest_world.inverse();
          for (int m : segment.markers) {
            const Eigen::Vector3d got =
                transform(c_inverse, transform(moved, transform(c, rig().reference_mm[m])));
            worst_mm = std::max(worst_mm, (got - take.predicted.at(k, m)).norm());
          }
        }
      }
      EXPECT_LT(worst_mm, 1e-3) << take.name;
      // The positions move by centimetres over the take, so this comparison is not vacuous.
      const std::size_t last = take.predicted.frame_count() - 1;
      const int tip = rig().find_marker("middle_dist_1");
      ASSERT_GE(tip, 0);
      if (take.name == "fist_to_open") {
        EXPECT_GT((take.predicted.at(0, tip) - take.predicted.at(last, tip)).norm(), 30.0);
      }
    }
  }
}

TEST_F(BakeTest, KhronosValidatorReportsNoErrorsOrWarnings) {
  REQUIRE_TOOL(have_validator(), "node with tests/external/node_modules/gltf-validator (npm ci)");
  for (const Output& o : *outputs_) {
    std::string report;
    EXPECT_EQ(run_command("node " + shell_quoted(kExternal / "validate.mjs") + " " +
                              shell_quoted(path(o.file)),
                          report),
              0)
        << o.file << ":\n"
        << report;
    EXPECT_NE(report.find(": 0 errors, 0 warnings"), std::string::npos) << report;
  }
}

TEST_F(BakeTest, AssimpLoadsEveryOutputWithAllItsGeometry) {
  REQUIRE_TOOL(have_command("assimp"), "assimp (Debian assimp-utils)");
  std::size_t vertices = 0, triangles = 0;
  for (const TriangleMesh& mesh : meshes()) {
    vertices += mesh.vertex_count();
    triangles += mesh.triangles.size();
  }
  for (const Output& o : *outputs_) {
    std::string report;
    EXPECT_EQ(run_command("assimp info " + shell_quoted(path(o.file)), report), 0)
        << o.file << ":\n"
        << report;
    EXPECT_EQ(report.find("ERROR"), std::string::npos) << o.file << ":\n" << report;
    EXPECT_TRUE(
        std::regex_search(report, std::regex("Vertices: +" + std::to_string(vertices) + "\n")))
        << o.file << report;
    EXPECT_TRUE(
        std::regex_search(report, std::regex("Faces: +" + std::to_string(triangles) + "\n")))
        << o.file << report;
    EXPECT_TRUE(std::regex_search(
        report, std::regex("Animations: +" + std::to_string(o.takes.size()) + "\n")))
        << o.file << report;
  }
}

// One Blender launch per file: plain, skin and Draco; first, middle and last key of the take.
TEST_F(BakeTest, BlenderShowsTheHierarchyActionAndPredictsMarkers) {
  REQUIRE_TOOL(have_command("blender"), "blender (Debian blender)");
  ASSERT_TRUE(std::filesystem::exists(GLOVEBAKE_BLENDER_DRACO)) << GLOVEBAKE_BLENDER_DRACO;
  std::vector<std::size_t> vertex_counts;
  for (const TriangleMesh& mesh : meshes()) vertex_counts.push_back(mesh.vertex_count());
  for (const Output& o : *outputs_) {
    if (o.takes.size() != 1) continue;  // the two-take file is covered by the round trip
    const GltfMotion motion = read_gltf_motion(path(o.file));
    // The take's keys must reach Blender as actions with one key per frame (the check then also
    // compares the frame range), for every segment but the forearm.
    const Take& take = (*takes_)[o.takes[0]];
    ExpectedTake expected{take.name, take.fps, take.predicted.frame_count(), {}};
    expected.markers_mm = [&](std::size_t key, std::size_t segment) {
      std::vector<Eigen::Vector3d> markers;
      for (int m : rig().segments[segment].markers) markers.push_back(take.predicted.at(key, m));
      return markers;
    };
    const nlohmann::json expectations = blender_expectations(
        rig(), vertex_counts, std::span(&expected, 1), motion, pivots_mm(motion, rig()), o.skin);
    std::size_t full = 0;
    for (const auto& [segment, keys] : expectations["takes"][0]["max_keys"].items())
      full += keys == expected.frame_count;
    EXPECT_EQ(full, rig().segments.size() - 1);
    const std::string file = path(o.file + ".expected.json");
    std::ofstream(file) << expectations.dump(1);
    std::string report;
    const int status =
        run_command(blender_check_command(path(o.file), file, GLOVEBAKE_BLENDER_DRACO), report);
    EXPECT_EQ(status, 0) << o.file << ":\n" << report;
    // 3 checked keys × 54 markers.
    EXPECT_NE(report.find("blender_check: " + path(o.file) + ": 162 marker checks, 0 failures"),
              std::string::npos)
        << report;
    if (o.draco) {
      EXPECT_NE(report.find("INFO: Draco Decoder: Decode primitive"), std::string::npos) << report;
      EXPECT_EQ(report.find("ERROR"), std::string::npos) << report;
    }
  }
}

// Bad takes: exit 3, the file and the place in the message, nothing written (no temporary).
TEST_F(BakeTest, BadTakesAreExitThreeNamingFileAndPlaceAndLeaveNothing) {
  TempDir out;
  const std::string take = testing::read_text(sample("takes/fist_to_open.csv"));
  const std::string header = take.substr(0, take.find('\n'));
  std::vector<std::string> rows;
  for (std::size_t start = header.size() + 1; start < take.size();) {
    const std::size_t end = take.find('\n', start);
    rows.push_back(take.substr(start, end - start));
    start = end == std::string::npos ? take.size() : end + 1;
  }
  ASSERT_GT(rows.size(), 10u);
  auto join = [](const std::string& head, const std::vector<std::string>& lines) {
    std::string text = head + "\n";
    for (const auto& l : lines) text += l + "\n";
    return text;
  };
  // The first sensor's column (it drives a segment) dropped everywhere.
  auto drop_first = [](const std::string& line) {
    const std::size_t first = line.find(',');
    return line.substr(0, first) + line.substr(line.find(',', first + 1));
  };
  std::vector<std::string> short_rows;
  for (const auto& r : rows) short_rows.push_back(drop_first(r));
  const std::string first_sensor = "no column for sensor '" + rig().sensors[0] + "' (drives";
  // Time going back at the 6th sample (line 7).
  std::vector<std::string> back = rows;
  std::swap(back[4], back[5]);
  // Another glove's sensor names (same count).
  std::string other = "time";
  for (std::size_t i = 0; i < rig().sensors.size(); ++i) other += ",sensor_" + std::to_string(i);
  // A dropout of the first sensor from the 4th sample on, 40 samples (1/3 s at 120 Hz): longer
  // than repair fills (0.1 s by default).
  std::vector<std::string> dropout = rows;
  for (std::size_t r = 3; r < 43; ++r) {
    dropout[r] = dropout[r].substr(0, dropout[r].find(',') + 1) +
                 dropout[r].substr(dropout[r].find(',', dropout[r].find(',') + 1));
  }

  struct Case {
    std::string file, contents;
    std::vector<std::string> fragments;
  };
  const std::vector<Case> cases = {
      {"missing.csv", join(drop_first(header), short_rows), {"missing.csv:line 1", first_sensor}},
      {"back.csv", join(header, back), {"back.csv:line 7, column 'time'", "goes back"}},
      {"empty.csv", header + "\n", {"empty.csv:line 1", "no samples"}},
      {"other_glove.csv",
       join(other, rows),
       {"other_glove.csv:line 1", "no column for sensor '" + rig().sensors[0] + "'",
        "--columns FILE.json"}},
      {"dropout.csv",
       join(header, dropout),
       {"dropout.csv:frame 3, sensor '" + rig().sensors[0] + "'", "dropout of 40 samples",
        "--max-gap"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file);
    const auto csv = out.write("in/" + c.file, c.contents);
    std::filesystem::create_directories(out / "baked");
    const auto before = listing(out / "baked");
    const Invocation bake = glovebake("bake " + path("model.json") + " " + csv.string() + " -o " +
                                      (out / "baked/out.glb").string());
    EXPECT_EQ(bake.exit_code, 3) << bake.output;
    for (const auto& fragment : c.fragments)
      EXPECT_NE(bake.output.find(fragment), std::string::npos) << bake.output;
    EXPECT_EQ(bake.output.find("internal error"), std::string::npos) << bake.output;
    EXPECT_EQ(listing(out / "baked"), before);
    // A bad second take fails the whole bake too.
    const Invocation two = glovebake("bake " + path("model.json") + " " + (*takes_)[0].csv + " " +
                                     csv.string() + " -o " + (out / "baked/out.glb").string());
    EXPECT_EQ(two.exit_code, 3) << two.output;
    EXPECT_EQ(listing(out / "baked"), before);
  }
  // An output that cannot be written: exit 4, nothing left.
  const Invocation unwritable = glovebake("bake " + path("model.json") + " " + (*takes_)[0].csv +
                                          " -o " + (out / "nowhere/x.glb").string());
  EXPECT_EQ(unwritable.exit_code, 4) << unwritable.output;
  EXPECT_FALSE(std::filesystem::exists(out / "nowhere"));
}

// ---- glovebake pose ----

// The completed world motions for a glove row, as posing computes them.
std::vector<RigidMotion> completed(const HandModel& model, std::span<const double> phi) {
  std::vector<RigidMotion> world(model.rig.segments.size());
  pose_frame(model.completion, phi, world);
  return world;
}

std::vector<double> take_row(const HandModel& model, const std::string& csv, std::size_t row) {
  const GloveTake take = select_sensors(read_glove_csv(csv), model.rig.sensors, csv);
  std::vector<double> phi(take.sensor_count());
  for (std::size_t s = 0; s < phi.size(); ++s) phi[s] = take.at(row, s);
  return phi;
}

bool same_float(float got, double want) {
  const float w = static_cast<float>(want);
  return got == w || got == std::nextafter(w, got);  // the nearest float, or its neighbour
}

TEST_F(BakeTest, PosedMeshIsEverySegmentMovedByItsCompletedMotion) {
  TempDir out;
  const std::size_t row = 123;
  const std::vector<double> phi = take_row(*model_, (*takes_)[0].csv, row);
  const std::vector<RigidMotion> world = completed(*model_, phi);
  std::string glove_text;
  for (double v : phi) glove_text += (glove_text.empty() ? "" : ",") + shortest(v);

  const Invocation obj =
      glovebake("pose " + path("model.json") + " --frame " + (*takes_)[0].csv + ":" +
                std::to_string(row) + " -o " + (out / "posed.obj").string());
  ASSERT_EQ(obj.exit_code, 0) << obj.output;
  const Invocation ply = glovebake("pose " + path("model.json") + " --glove " + glove_text +
                                   " -o " + (out / "posed.ply").string());
  ASSERT_EQ(ply.exit_code, 0) << ply.output;

  const std::vector<TriangleMesh> segment_meshes = meshes();
  for (const char* name : {"posed.obj", "posed.ply"}) {
    SCOPED_TRACE(name);
    const TriangleMesh posed = read_mesh(out / name, rig().mesh_units_to_mm);
    std::size_t triangles = 0;
    for (const TriangleMesh& m : segment_meshes) triangles += m.triangles.size();
    ASSERT_EQ(posed.triangles.size(), triangles);
    // Corner by corner, in segment order (robust to a reader splitting vertices).
    std::size_t t = 0, mismatches = 0;
    double moved_mm = 0.0;
    for (std::size_t n = 0; n < segment_meshes.size(); ++n) {
      for (const auto& triangle : segment_meshes[n].triangles) {
        for (int corner = 0; corner < 3; ++corner) {
          const Eigen::Vector3d v = segment_meshes[n].positions_mm[triangle[corner]].cast<double>();
          const Eigen::Vector3d want = world[n].apply(v);
          const Eigen::Vector3f& got = posed.positions_mm[posed.triangles[t][corner]];
          for (int c = 0; c < 3; ++c) mismatches += !same_float(got[c], want[c]);
          moved_mm = std::max(moved_mm, (want - v).norm());
        }
        ++t;
      }
    }
    EXPECT_EQ(mismatches, 0u);
    EXPECT_GT(moved_mm, 20.0);  // a fist-ish frame: the fingertips are far from pose 0
  }
}

TEST_F(BakeTest, PosedGltfHasNoAnimationAndItsNodesAreThePose) {
  TempDir out;
  const std::size_t row = 40;
  const std::vector<RigidMotion> world =
      completed(*model_, take_row(*model_, (*takes_)[0].csv, row));
  const std::string frame = " --frame " + (*takes_)[0].csv + ":" + std::to_string(row);
  const std::vector<TriangleMesh> segment_meshes = meshes();
  const Eigen::Matrix4d c = rig_to_gltf(GltfOptions::UpAxis::z_up);
  for (const std::string options : {"", " --rig skin", " --draco"}) {
    SCOPED_TRACE(options);
    const std::string file = (out / "posed.glb").string();
    const Invocation run =
        glovebake("pose " + path("model.json") + frame + options + " -o " + file);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    const GltfMotion motion = read_gltf_motion(file);
    EXPECT_TRUE(motion.animations.empty());
    const bool skin = options == " --rig skin";
    const bool draco = options == " --draco";
    ASSERT_EQ(motion.skins.size(), skin ? 1u : 0u);
    // Each vertex as a viewer places it: node world (× inverse bind for the skin) × position.
    double worst_mm = 0.0;
    if (!skin) {
      for (std::size_t n = 0; n < rig().segments.size(); ++n) {
        const int node = motion.find_node(rig().segments[n].name);
        ASSERT_GE(node, 0);
        const GltfNodeInfo& info = motion.nodes[node];
        ASSERT_EQ(info.positions.size(), segment_meshes[n].vertex_count());
        std::vector<Eigen::Vector3d> want;
        for (const Eigen::Vector3f& v : segment_meshes[n].positions_mm)
          want.push_back(transform(c, world[n].apply(v.cast<double>())));
        for (std::size_t i = 0; i < info.positions.size(); ++i) {
          const Eigen::Vector3d got = transform(info.rest_world, info.positions[i].cast<double>());
          double error_m = (got - want[i]).norm();
          if (draco) {  // Draco reorders the vertices: the nearest posed vertex
            for (const Eigen::Vector3d& w : want) error_m = std::min(error_m, (got - w).norm());
          }
          worst_mm = std::max(worst_mm, 1000.0 * error_m);
        }
      }
      // Draco quantises positions (14 bits over a segment: micrometres).
      EXPECT_LT(worst_mm, draco ? 0.02 : 1e-3);
    } else {
      const GltfSkinInfo& skin_info = motion.skins[0];
      for (std::size_t n = 0; n < rig().segments.size(); ++n) {
        const int node = motion.find_node(rig().segments[n].name);
        ASSERT_EQ(skin_info.joints.at(n), node);
        const Eigen::Matrix4d moved = motion.nodes[node].rest_world * skin_info.inverse_bind[n];
        for (int m : rig().segments[n].markers) {
          const Eigen::Vector3d p = rig().reference_mm[m];
          worst_mm = std::max(
              worst_mm,
              1000.0 *
                  (transform(moved, transform(c, p)) - transform(c, world[n].apply(p))).norm());
        }
      }
      EXPECT_LT(worst_mm, 1e-3);
    }
    if (have_validator()) {
      std::string report;
      EXPECT_EQ(
          run_command("node " + shell_quoted(kExternal / "validate.mjs") + " " + shell_quoted(file),
                      report),
          0)
          << report;
      EXPECT_NE(report.find(": 0 errors, 0 warnings"), std::string::npos) << report;
    }
    if (have_command("blender") && !draco) {
      // What a Blender user sees on import, without touching any action: the posed hand.
      // Node origins of this file: C·v − local position (nodes) or the inverse bind (skin).
      std::vector<Eigen::Vector3d> pivots;
      std::vector<std::size_t> vertex_counts;
      for (std::size_t n = 0; n < rig().segments.size(); ++n) {
        const GltfNodeInfo& info = motion.nodes[motion.find_node(rig().segments[n].name)];
        const Eigen::Vector3d origin_m =
            skin ? Eigen::Vector3d(-motion.skins[0].inverse_bind[n].topRightCorner<3, 1>())
                 : Eigen::Vector3d(transform(c, segment_meshes[n].positions_mm[0].cast<double>()) -
                                   info.positions[0].cast<double>());
        pivots.push_back(transform(c.inverse(), origin_m));
        vertex_counts.push_back(segment_meshes[n].vertex_count());
      }
      nlohmann::json expectations =
          blender_expectations(rig(), vertex_counts, {}, motion, pivots, skin);
      for (std::size_t n = 0; n < rig().segments.size(); ++n) {
        for (int m : rig().segments[n].markers) {
          expectations["pose"]["markers"][rig().segments[n].name].push_back(testing::json_vector(
              testing::to_blender(transform(c, world[n].apply(rig().reference_mm[m])))));
        }
      }
      const std::string expected = (out / "posed.expected.json").string();
      std::ofstream(expected) << expectations.dump(1);
      std::string report;
      EXPECT_EQ(run_command(blender_check_command(file, expected, GLOVEBAKE_BLENDER_DRACO), report),
                0)
          << report;
      EXPECT_NE(report.find("blender_check: " + file + ": 54 marker checks, 0 failures"),
                std::string::npos)
          << report;
    }
  }
  REQUIRE_TOOL(have_validator(), "node with tests/external/node_modules/gltf-validator (npm ci)");
  REQUIRE_TOOL(have_command("blender"), "blender (Debian blender)");
}

TEST_F(BakeTest, PoseArgumentErrorsAreClear) {
  TempDir out;
  const std::string model = path("model.json");
  const std::string obj = (out / "p.obj").string();
  std::string seventeen = "1";
  for (int i = 1; i < 17; ++i) seventeen += ",1";
  const std::size_t frames = (*takes_)[0].predicted.frame_count();
  struct Case {
    std::string arguments;
    int exit_code;
    std::string fragment;
  };
  const std::vector<Case> cases = {
      {"--glove " + seventeen, 2, "--glove expects 18 values"},
      {"--glove " + seventeen + ",x", 2, "--glove expects a number, got 'x'"},
      {"", 2, "give exactly one of --glove"},
      {"--glove " + seventeen + ",1 --frame " + (*takes_)[0].csv + ":0", 2,
       "give exactly one of --glove"},
      // A place inside the take: an input error naming the file and the row (docs/cli.md).
      {"--frame " + (*takes_)[0].csv + ":" + std::to_string(frames), 3,
       (*takes_)[0].csv + ":row " + std::to_string(frames) + ": no such row: the take has " +
           std::to_string(frames) + " rows (0.." + std::to_string(frames - 1) + ")"},
      {"--frame " + (*takes_)[0].csv + ":-1", 2, "whole number"},
      {"--frame " + (*takes_)[0].csv, 2, "TAKE.csv:ROW"},
      {"--frame " + path("nothing.csv") + ":0", 3, "nothing.csv"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.arguments);
    const Invocation run = glovebake("pose " + model + " " + c.arguments + " -o " + obj);
    EXPECT_EQ(run.exit_code, c.exit_code) << run.output;
    EXPECT_NE(run.output.find(c.fragment), std::string::npos) << run.output;
    EXPECT_TRUE(listing(out.path()).empty());
  }
  const Invocation wrong =
      glovebake("pose " + model + " --glove " + seventeen + ",1 -o " + (out / "p.stl").string());
  EXPECT_EQ(wrong.exit_code, 2) << wrong.output;
}

// --mesh-units m --mesh-up y (Blender's OBJ import): the default file's vertices, in metres,
// turned from the rig's +Z up to +Y up, exactly; one object per segment either way.
TEST_F(BakeTest, PosedMeshIsWrittenInTheUnitsAndAxesAskedFor) {
  TempDir out;
  const std::string pose = "pose " + path("model.json") + " --frame " + (*takes_)[0].csv + ":200";
  const Invocation plain = glovebake(pose + " -o " + (out / "rig.obj").string());
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_NE(plain.output.find(": posed hand, 18 segments (one object each), "), std::string::npos)
      << plain.output;
  EXPECT_NE(plain.output.find(", units mm, the rig frame\n"), std::string::npos) << plain.output;
  const Invocation blender =
      glovebake(pose + " --mesh-units m --mesh-up y -o " + (out / "blender.obj").string());
  ASSERT_EQ(blender.exit_code, 0) << blender.output;
  EXPECT_NE(blender.output.find(", units m, +Y up (the rig's +Z)\n"), std::string::npos)
      << blender.output;
  const Invocation ply =
      glovebake(pose + " --mesh-units cm --mesh-up z -o " + (out / "hand.ply").string());
  ASSERT_EQ(ply.exit_code, 0) << ply.output;
  EXPECT_NE(ply.output.find(": posed hand, 18 segments (face property 'segment'), "),
            std::string::npos)
      << ply.output;

  const TriangleMesh rig_frame = read_mesh(out / "rig.obj", 1.0);
  const TriangleMesh turned = read_mesh(out / "blender.obj", 1.0);
  const TriangleMesh centimetres = read_mesh(out / "hand.ply", 1.0);
  ASSERT_EQ(turned.triangles.size(), rig_frame.triangles.size());
  ASSERT_EQ(centimetres.triangles.size(), rig_frame.triangles.size());
  std::size_t mismatches = 0;
  for (std::size_t f = 0; f < rig_frame.triangles.size(); ++f) {  // corner by corner
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& p = rig_frame.positions_mm[rig_frame.triangles[f][k]];
      mismatches += turned.positions_mm[turned.triangles[f][k]] !=
                    Eigen::Vector3f(0.001f * p.x(), 0.001f * p.z(), -0.001f * p.y());
      mismatches += centimetres.positions_mm[centimetres.triangles[f][k]] != 0.1f * p;
    }
  }
  EXPECT_EQ(mismatches, 0u);
  std::ifstream text(out / "blender.obj");
  std::size_t objects = 0;
  for (std::string line; std::getline(text, line);) objects += line.rfind("o ", 0) == 0;
  EXPECT_EQ(objects, 18u);

  struct Case {
    std::string arguments;
    std::string fragment;
  };
  for (const Case& c : std::vector<Case>{
           {"--mesh-units m -o " + (out / "p.glb").string(), "apply to OBJ/PLY output"},
           {"--mesh-up y -o " + (out / "p.gltf").string(), "apply to OBJ/PLY output"},
           {"--mesh-units km -o " + (out / "p.obj").string(), "expects mm, cm or m, got 'km'"},
           {"--mesh-up x -o " + (out / "p.obj").string(), "expects z or y, got 'x'"},
           {"--up y -o " + (out / "p.obj").string(), "applies to OBJ/PLY output with --mesh-up"},
       }) {
    SCOPED_TRACE(c.arguments);
    const Invocation run = glovebake(pose + " " + c.arguments);
    EXPECT_EQ(run.exit_code, 2) << run.output;
    EXPECT_NE(run.output.find(c.fragment), std::string::npos) << run.output;
  }
  EXPECT_EQ(listing(out.path()).size(), 3u);
}

}  // namespace
}  // namespace glovebake
