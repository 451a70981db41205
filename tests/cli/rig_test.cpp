// End-to-end: `glovebake rig` (issue 18) builds hand.json from the standard template, the
// reference markers and the meshes: on the sample's files it is the sample's rig; every missing
// marker and mesh is named with the name expected; the template's side and the sensor map.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "exporter/write_markers.h"
#include "exporter/write_mesh.h"
#include "importers/read_hand.h"
#include "importers/read_markers.h"
#include "importers/read_mesh.h"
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
class RigCliTest : public testing::CalibratedSampleSuite {
 protected:
  TempDir out_;
};

// The rig built from the sample's reference capture and meshes is the sample's rig: the same
// segments, parents, sensors, markers, reference positions and meshes; calibrated with the
// sample's examples it gives the shipped model's tables exactly.
TEST_F(RigCliTest, RigFromTheSampleFilesIsTheSampleRig) {
  const fs::path built = s("rig.json");
  const Invocation run = glovebake("rig --markers " + q(s("reference.trc")) + " --meshes " +
                                   q(s("meshes")) + " -o " + q(built));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(contains(run.output, "wrote " + built.string() +
                                       ": 18 segments, 54 markers, 18 "
                                       "sensors"))
      << run.output;
  EXPECT_FALSE(contains(run.output, "warning")) << run.output;
  EXPECT_TRUE(contains(run.output,
                       "  index_mid    parent index_prox   sensor index_pip         "
                       "markers 3, mesh index_mid.ply"))
      << run.output;
  const HandRig ours = read_hand(built), sample = read_hand(s("hand.json"));
  EXPECT_EQ(ours.sensors, sample.sensors);
  EXPECT_EQ(ours.marker_names, sample.marker_names);
  EXPECT_EQ(ours.reference_mm, sample.reference_mm);
  EXPECT_EQ(ours.mesh_units_to_mm, sample.mesh_units_to_mm);
  ASSERT_EQ(ours.segments.size(), sample.segments.size());
  for (std::size_t i = 0; i < ours.segments.size(); ++i) {
    SCOPED_TRACE(sample.segments[i].name);
    EXPECT_EQ(ours.segments[i].name, sample.segments[i].name);
    EXPECT_EQ(ours.segments[i].parent, sample.segments[i].parent);
    EXPECT_EQ(ours.segments[i].sensor, sample.segments[i].sensor);
    EXPECT_EQ(ours.segments[i].markers, sample.segments[i].markers);
    EXPECT_EQ(fs::canonical(ours.segments[i].mesh_path),
              fs::canonical(sample.segments[i].mesh_path));
  }
  const std::string text = testing::read_text(built);
  EXPECT_TRUE(contains(text, "\"reference_markers\": \"reference.trc\"")) << text;
  EXPECT_TRUE(contains(text, "\"mesh\": \"meshes/palm.ply\"")) << text;

  const fs::path model = out_ / "model.json";
  const Invocation calibrate =
      glovebake("calibrate " + q(built) + " " + q(s("examples.json")) + " -o " + q(model));
  ASSERT_EQ(calibrate.exit_code, 0) << calibrate.output;
  const HandModel a = read_model(model), b = read_model(*dir_ / "model.json");
  ASSERT_EQ(a.tables.size(), b.tables.size());
  for (std::size_t n = 0; n < a.tables.size(); ++n) {
    ASSERT_EQ(a.tables[n].examples.size(), b.tables[n].examples.size());
    for (std::size_t k = 0; k < a.tables[n].examples.size(); ++k) {
      EXPECT_EQ(a.tables[n].examples[k].name, b.tables[n].examples[k].name);
      const double pa = a.tables[n].examples[k].phi, pb = b.tables[n].examples[k].phi;
      EXPECT_TRUE(pa == pb || (std::isnan(pa) && std::isnan(pb))) << pa << " " << pb;  // root: NaN
      EXPECT_EQ(a.tables[n].examples[k].motion.rotation.coeffs(),
                b.tables[n].examples[k].motion.rotation.coeffs());
      EXPECT_EQ(a.tables[n].examples[k].motion.translation_mm,
                b.tables[n].examples[k].motion.translation_mm);
      EXPECT_EQ(a.tables[n].examples[k].weight, b.tables[n].examples[k].weight);
    }
  }
}

// A performer's files to a baked take with only the commands: rig, examples, calibrate, plan, bake
// (docs/your-own-hand.md), on the sample's reference capture, meshes and session folder.
TEST_F(RigCliTest, TheOnboardingCommandsGoFromFilesToABakedTake) {
  const fs::path hand = out_ / "performer/hand.json", examples = out_ / "performer/examples.json";
  fs::create_directories(hand.parent_path());
  for (const std::string& step :
       {"rig --markers " + q(s("reference.trc")) + " --meshes " + q(s("meshes")) + " -o " + q(hand),
        "examples " + q(s("examples")) + " --hand " + q(hand) + " -o " + q(examples),
        "calibrate " + q(hand) + " " + q(examples) + " -o " + q(out_ / "performer/model.json"),
        "plan " + q(out_ / "performer/model.json") + " " + q(s("takes/fist_to_open.csv")) +
            " --plot " + q(out_ / "performer/plan.png"),
        "bake " + q(out_ / "performer/model.json") + " " + q(s("takes/fist_to_open.csv")) + " -o " +
            q(out_ / "performer/fist_to_open.glb")}) {
    SCOPED_TRACE(step);
    const Invocation run = glovebake(step);
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
  EXPECT_TRUE(fs::is_regular_file(out_ / "performer/fist_to_open.glb"));
  EXPECT_TRUE(fs::is_regular_file(out_ / "performer/plan.png"));
  // The manifest names the rig beside it and the sample's files by relative paths.
  const std::string text = testing::read_text(examples);
  EXPECT_TRUE(contains(text, "\"hand\": \"hand.json\"")) << text;
  EXPECT_TRUE(contains(
      text,
      "\"glove\": \"" +
          (s("examples/fist.glove.csv")).lexically_relative(hand.parent_path()).generic_string() +
          "\""))
      << text;
}

// Every missing marker and mesh at once, with the name expected; nothing written.
TEST_F(RigCliTest, RigNamesEveryMissingMarkerAndMesh) {
  fs::copy(s("meshes"), out_ / "meshes", fs::copy_options::recursive);
  fs::remove(out_ / "meshes/index_mid.ply");
  fs::copy_file(out_ / "meshes/palm.ply", out_ / "meshes/palm.stl");  // a second palm
  std::string trc = testing::read_text(s("reference.trc"));
  trc.replace(trc.find("little_dist_3"), 13, "litle_dist_3");
  trc.replace(trc.find("thumb_prox_1"), 12, "thumb_prox_0");
  const fs::path reference = out_ / "reference.trc";
  std::ofstream(reference, std::ios::binary) << trc;
  const fs::path hand = out_ / "hand.json";
  const Invocation run = glovebake("rig --markers " + q(reference) + " --meshes " +
                                   q(out_ / "meshes") + " -o " + q(hand));
  EXPECT_EQ(run.exit_code, 3) << run.output;
  for (const std::string& part :
       {reference.string() + ":labels: segment \"thumb_prox\" has only thumb_prox_2, "
                             "thumb_prox_3: missing thumb_prox_1",
        reference.string() + ":labels: segment \"little_dist\" has only little_dist_1, "
                             "little_dist_2: missing little_dist_3",
        (out_ / "meshes").string() + ":segment \"index_mid\": no mesh: expected index_mid.ply, "
                                     "index_mid.obj, index_mid.stl or index_mid.off",
        (out_ / "meshes").string() + ":segment \"palm\": two meshes: palm.ply, palm.stl",
        "warning: " + reference.string() +
            ":labels: matching no segment (left out): thumb_prox_0, litle_dist_3",
        "glovebake: " + hand.string() + ": not written: 4 problems (above)\n"}) {
    EXPECT_TRUE(contains(run.output, part)) << "missing: " << part << "\n" << run.output;
  }
  EXPECT_FALSE(fs::exists(hand));
}

// A left hand is the mirror image: the sample mirrored needs --template left, and the sample
// itself is refused as a left hand.
TEST_F(RigCliTest, TheTemplateSideIsChecked) {
  const fs::path hand = out_ / "hand.json";
  const Invocation wrong = glovebake("rig --markers " + q(s("reference.trc")) + " --meshes " +
                                     q(s("meshes")) + " --template left -o " + q(hand));
  EXPECT_EQ(wrong.exit_code, 3) << wrong.output;
  EXPECT_TRUE(contains(wrong.output, "are a right hand")) << wrong.output;
  EXPECT_TRUE(contains(wrong.output, "give --template right")) << wrong.output;
  EXPECT_FALSE(fs::exists(hand));

  MarkerData markers = read_markers(s("reference.trc"));
  for (Eigen::Vector3d& p : markers.positions_mm) p.x() = -p.x();
  write_trc(out_ / "left.trc", markers);
  fs::create_directories(out_ / "left");
  for (const auto& entry : fs::directory_iterator(s("meshes"))) {
    TriangleMesh mesh = read_mesh(entry.path());
    for (Eigen::Vector3f& p : mesh.positions_mm) p.x() = -p.x();
    for (Eigen::Vector3f& n : mesh.normals) n.x() = -n.x();
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);  // mirrored: outward again
    write_mesh(out_ / "left" / entry.path().filename(), mesh);
  }
  const Invocation left = glovebake("rig --markers " + q(out_ / "left.trc") + " --meshes " +
                                    q(out_ / "left") + " --template left -o " + q(hand));
  ASSERT_EQ(left.exit_code, 0) << left.output;
  EXPECT_EQ(read_hand(hand).name, "left hand");
  const Invocation right = glovebake("rig --markers " + q(out_ / "left.trc") + " --meshes " +
                                     q(out_ / "left") + " -o " + q(out_ / "right.json"));
  EXPECT_EQ(right.exit_code, 3) << right.output;
  EXPECT_TRUE(contains(right.output, "are a left hand")) << right.output;
}

TEST_F(RigCliTest, ASensorMapRenamesTheSensors) {
  const fs::path map = out_ / "sensors.json";
  std::ofstream(map) << R"({"format": "glovebake-sensors/1",
                            "sensors": {"wrist_flex": "WristFlexion", "thumb_roll": "ThumbRot"}})";
  const fs::path hand = out_ / "hand.json";
  const Invocation run = glovebake("rig --markers " + q(s("reference.trc")) + " --meshes " +
                                   q(s("meshes")) + " --sensors " + q(map) + " -o " + q(hand));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const HandRig rig = read_hand(hand);
  EXPECT_EQ(rig.sensors[0], "ThumbRot");
  EXPECT_EQ(rig.sensors[16], "WristFlexion");
  EXPECT_EQ(rig.sensors[std::size_t(rig.segments[std::size_t(rig.find_segment("palm"))].sensor)],
            "WristFlexion");

  // Two sensors swapped: the palm is then driven by the channel named wrist_abd.
  std::ofstream(map) << R"({"format": "glovebake-sensors/1",
                            "sensors": {"wrist_flex": "wrist_abd", "wrist_abd": "wrist_flex"}})";
  const Invocation swap = glovebake("rig --markers " + q(s("reference.trc")) + " --meshes " +
                                    q(s("meshes")) + " --sensors " + q(map) + " -o " + q(hand));
  ASSERT_EQ(swap.exit_code, 0) << swap.output;
  const HandRig swapped = read_hand(hand);
  EXPECT_EQ(swapped.sensors[16], "wrist_abd");
  EXPECT_EQ(swapped.sensors[17], "wrist_flex");
  EXPECT_EQ(
      swapped
          .sensors[std::size_t(swapped.segments[std::size_t(swapped.find_segment("palm"))].sensor)],
      "wrist_abd");

  std::ofstream(map) << R"({"format": "glovebake-sensors/1", "sensors": {"wrist_flx": "W"}})";
  const Invocation typo =
      glovebake("rig --markers " + q(s("reference.trc")) + " --meshes " + q(s("meshes")) +
                " --sensors " + q(map) + " -o " + q(out_ / "hand2.json"));
  EXPECT_EQ(typo.exit_code, 3) << typo.output;
  EXPECT_TRUE(contains(typo.output, map.string() + ":/sensors/wrist_flx: \"wrist_flx\" is not a "
                                                   "template sensor"))
      << typo.output;
  std::ofstream(map)
      << R"({"format": "glovebake-sensors/1", "sensors": {"wrist_flex": "palm_arch"}})";
  const Invocation clash = glovebake("rig --markers " + q(s("reference.trc")) + " --meshes " +
                                     q(s("meshes")) + " --sensors " + q(map) + " -o " + q(hand));
  EXPECT_EQ(clash.exit_code, 3) << clash.output;
  EXPECT_TRUE(contains(clash.output, "\"palm_arch\" is already a template sensor")) << clash.output;
}

// A marker set labelled its own way (here Vicon-style "Hand:<name>"): a marker map matches its
// labels to the template, and the rig is the sample's with the capture's labels.
TEST_F(RigCliTest, AMarkerMapMatchesAStudiosLabels) {
  const HandRig sample = read_hand(s("hand.json"));
  // The reference capture with every label renamed in its Frame# line.
  std::istringstream in(testing::read_text(s("reference.trc")));
  const fs::path renamed = out_ / "studio.trc";
  {
    std::ofstream trc(renamed);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("Frame#", 0) == 0) {
        std::string out_line, cell;
        std::istringstream cells(line);
        bool first = true;
        while (std::getline(cells, cell, '\t')) {
          const bool marker = std::find(sample.marker_names.begin(), sample.marker_names.end(),
                                        cell) != sample.marker_names.end();
          out_line += (first ? "" : "\t") + (marker ? "Hand:" + cell : cell);
          first = false;
        }
        line = out_line;
      }
      trc << line << "\n";
    }
  }
  nlohmann::json markers = nlohmann::json::object();
  for (const std::string& name : sample.marker_names) markers[name] = "Hand:" + name;
  const fs::path map = out_ / "markers.json";
  std::ofstream(map) << nlohmann::json{
      {"format", "glovebake-markers/1"},
      {"markers", markers}}.dump(1);
  const fs::path hand = out_ / "studio_hand.json";
  const Invocation run = glovebake("rig --markers " + q(renamed) + " --meshes " + q(s("meshes")) +
                                   " --marker-map " + q(map) + " -o " + q(hand));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_FALSE(contains(run.output, "warning")) << run.output;
  const HandRig rig = read_hand(hand);
  ASSERT_EQ(rig.marker_names.size(), sample.marker_names.size());
  for (std::size_t m = 0; m < rig.marker_names.size(); ++m)
    EXPECT_EQ(rig.marker_names[m], "Hand:" + sample.marker_names[m]);
  EXPECT_EQ(rig.reference_mm, sample.reference_mm);
  for (std::size_t i = 0; i < rig.segments.size(); ++i)
    EXPECT_EQ(rig.segments[i].markers, sample.segments[i].markers);

  // Without the map nothing matches; with a label the capture lacks, it is named both ways.
  const Invocation unmapped = glovebake("rig --markers " + q(renamed) + " --meshes " +
                                        q(s("meshes")) + " -o " + q(out_ / "x.json"));
  EXPECT_EQ(unmapped.exit_code, 3) << unmapped.output;
  EXPECT_TRUE(contains(unmapped.output, "segment \"forearm\" has no markers: missing forearm_1"))
      << unmapped.output;
  markers["forearm_2"] = "Hand:forearm_two";
  std::ofstream(map) << nlohmann::json{
      {"format", "glovebake-markers/1"},
      {"markers", markers}}.dump(1);
  const Invocation lacking =
      glovebake("rig --markers " + q(renamed) + " --meshes " + q(s("meshes")) + " --marker-map " +
                q(map) + " -o " + q(out_ / "x.json"));
  EXPECT_EQ(lacking.exit_code, 3) << lacking.output;
  EXPECT_TRUE(contains(lacking.output,
                       "missing Hand:forearm_two (forearm_2) (3 markers per "
                       "segment, <segment>_1, _2, _3 or the labels " +
                           map.string() + " gives them)"))
      << lacking.output;
  EXPECT_FALSE(fs::exists(out_ / "x.json"));
  std::ofstream(map) << R"({"format": "glovebake-markers/1", "markers": {"forarm_1": "A"}})";
  const Invocation typo = glovebake("rig --markers " + q(renamed) + " --meshes " + q(s("meshes")) +
                                    " --marker-map " + q(map) + " -o " + q(out_ / "x.json"));
  EXPECT_EQ(typo.exit_code, 3) << typo.output;
  EXPECT_TRUE(contains(typo.output,
                       map.string() + ":/markers/forarm_1: \"forarm_1\" is not a template marker"))
      << typo.output;
}

TEST_F(RigCliTest, RigUsageErrors) {
  const std::string files = " --markers " + q(s("reference.trc")) + " --meshes " + q(s("meshes"));
  for (const std::string& arguments :
       {"rig" + files, std::string("rig --meshes m -o h.json"),
        std::string("rig --markers r.trc -o h.json"), "rig" + files + " -o h.yaml",
        "rig" + files + " -o h.json --template up", "rig" + files + " -o h.json --mesh-units cm",
        "rig" + files + " extra -o h.json"}) {
    SCOPED_TRACE(arguments);
    EXPECT_EQ(glovebake(arguments).exit_code, 2);
  }
  const Invocation no_meshes = glovebake("rig --markers " + q(s("reference.trc")) + " --meshes " +
                                         q(out_ / "none") + " -o " + q(out_ / "h.json"));
  EXPECT_EQ(no_meshes.exit_code, 3) << no_meshes.output;
  EXPECT_TRUE(contains(no_meshes.output, (out_ / "none").string() + ": no such folder"))
      << no_meshes.output;
}

}  // namespace
}  // namespace glovebake
