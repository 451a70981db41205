// End-to-end: the glovebake program as a user runs it, on the sample hand.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>

#include "importers/read_markers.h"
#include "tests/cli/run_glovebake.h"
#include "tests/temp_dir.h"
#include "tests/test_data.h"

namespace glovebake {
namespace {

using testing::TempDir;

using testing::glovebake;
using testing::Invocation;

// One sample for the whole suite: writing it takes a moment.
class CliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const Invocation run = glovebake("sample -o " + (dir_->path() / "s").string());
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string sample(const std::string& name) {
    return (dir_->path() / "s" / name).string();
  }
  static TempDir* dir_;
};
TempDir* CliTest::dir_ = nullptr;

TEST_F(CliTest, HelpListsCommandsAndUsageIsExitTwo) {
  Invocation help = glovebake("--help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* command :
       {"inspect", "convert", "calibrate", "predict", "evaluate", "sample", "demo"}) {
    EXPECT_NE(help.output.find(command), std::string::npos) << command;
  }
  EXPECT_EQ(glovebake("").exit_code, 2);
  EXPECT_EQ(glovebake("frobnicate").exit_code, 2);
  Invocation bad = glovebake("inspect --frob x");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("unknown option '--frob'"), std::string::npos) << bad.output;
  Invocation command_help = glovebake("calibrate --help");
  EXPECT_EQ(command_help.exit_code, 0);
  EXPECT_NE(command_help.output.find("usage: glovebake calibrate"), std::string::npos);
}

TEST_F(CliTest, InspectSummarisesEveryKindOfInput) {
  Invocation rig = glovebake("inspect --json " + sample("hand.json"));
  ASSERT_EQ(rig.exit_code, 0) << rig.output;
  auto j = nlohmann::json::parse(rig.output);
  EXPECT_EQ(j["kind"], "hand rig");
  EXPECT_EQ(j["segments"].size(), 18u);
  EXPECT_EQ(j["markers"], 54);
  for (const auto& s : j["segments"])
    EXPECT_TRUE(s["mesh_check"]["closed"].get<bool>()) << s["name"];

  Invocation examples = glovebake("inspect --json " + sample("examples.json"));
  ASSERT_EQ(examples.exit_code, 0) << examples.output;
  EXPECT_EQ(nlohmann::json::parse(examples.output)["examples"].size(), 16u);

  Invocation take = glovebake("inspect --json " + sample("takes/fist_to_open.csv"));
  ASSERT_EQ(take.exit_code, 0) << take.output;
  auto t = nlohmann::json::parse(take.output);
  EXPECT_EQ(t["kind"], "glove take");
  EXPECT_EQ(t["sensors"], 18);
  EXPECT_NEAR(t["rate_hz"].get<double>(), 120.0, 1e-6);

  Invocation c3d = glovebake("inspect --json " + testing::test_data("c3d/Eb015pr.c3d").string());
  ASSERT_EQ(c3d.exit_code, 0) << c3d.output;
  auto c = nlohmann::json::parse(c3d.output);
  EXPECT_EQ(c["markers"], 26);
  EXPECT_EQ(c["frames"], 450);

  Invocation stl = glovebake("inspect " + testing::test_data("meshes/2midph.stl").string());
  ASSERT_EQ(stl.exit_code, 0) << stl.output;
  EXPECT_NE(stl.output.find("2000 triangles"), std::string::npos) << stl.output;
}

TEST_F(CliTest, ConvertC3dToTrcKeepsEveryFrameAndMissingMarkers) {
  TempDir out;
  const std::string c3d = testing::test_data("c3d/kinematics_racing_static.c3d").string();
  Invocation run = glovebake("convert " + c3d + " -o " + (out / "k.trc").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("converted from m"), std::string::npos) << run.output;
  const MarkerData source = read_markers(c3d), converted = read_markers(out / "k.trc");
  ASSERT_EQ(converted.frame_count(), source.frame_count());
  ASSERT_EQ(converted.labels, source.labels);
  for (std::size_t i = 0; i < source.positions_mm.size(); ++i) {
    ASSERT_EQ(is_missing(source.positions_mm[i]), is_missing(converted.positions_mm[i])) << i;
    if (!is_missing(source.positions_mm[i])) {
      ASSERT_NEAR((source.positions_mm[i] - converted.positions_mm[i]).norm(), 0.0, 1e-9) << i;
    }
  }
}

TEST_F(CliTest, CalibratePredictEvaluateOnTheSample) {
  TempDir out;
  const std::string model = (out / "model.json").string();
  Invocation calibrate = glovebake("calibrate " + sample("hand.json") + " " +
                                   sample("examples.json") + " -o " + model);
  ASSERT_EQ(calibrate.exit_code, 0) << calibrate.output;
  EXPECT_NE(calibrate.output.find("16 examples"), std::string::npos) << calibrate.output;

  const std::string predicted = (out / "pred.trc").string();
  Invocation predict =
      glovebake("predict " + model + " " + sample("takes/fist_to_open.csv") + " -o " + predicted);
  ASSERT_EQ(predict.exit_code, 0) << predict.output;
  const MarkerData truth = read_markers(sample("truth/fist_to_open.trc"));
  const MarkerData pred = read_markers(predicted);
  ASSERT_EQ(pred.frame_count(), truth.frame_count());
  ASSERT_EQ(pred.labels, truth.labels);
  double sum = 0.0;
  for (std::size_t i = 0; i < pred.positions_mm.size(); ++i)
    sum += (pred.positions_mm[i] - truth.positions_mm[i]).norm();
  const double mean_mm = sum / double(pred.positions_mm.size());
  EXPECT_LT(mean_mm, 25.0);  // a broken pose is off by centimetres; the figure is in docs
  EXPECT_GT(mean_mm, 0.0);

  const std::string report = (out / "eval.json").string();
  Invocation evaluate =
      glovebake("evaluate " + sample("hand.json") + " " + sample("examples.json") +
                " --loo --methods idw2,linear --json " + report);
  ASSERT_EQ(evaluate.exit_code, 0) << evaluate.output;
  auto j = nlohmann::json::parse(testing::read_text(report));
  EXPECT_EQ(j["used"].size(), 16u);
  EXPECT_TRUE(j["methods"].contains("linear"));
  EXPECT_FALSE(j["methods"].contains("idw1"));
  EXPECT_TRUE(j["methods"]["linear"]["per_segment_mm"].contains("index_dist"));
}

TEST_F(CliTest, BadInputIsExitThreeWithFileAndPlaceAndNoOutput) {
  TempDir out;
  const std::string model = (out / "model.json").string();
  ASSERT_EQ(
      glovebake("calibrate " + sample("hand.json") + " " + sample("examples.json") + " -o " + model)
          .exit_code,
      0);

  // A take without one sensor column.
  const std::string take = testing::read_text(sample("takes/fist_to_open.csv"));
  std::string header = take.substr(0, take.find('\n'));
  ASSERT_NE(header.find(",thumb_ip"), std::string::npos) << header;
  // Drop the thumb_ip cell in every row.
  std::string rebuilt;
  std::size_t start = 0;
  const std::size_t drop =
      std::count(header.begin(), header.begin() + header.find(",thumb_ip") + 1, ',');
  while (start < take.size()) {
    std::size_t end = take.find('\n', start);
    std::string line = take.substr(start, end - start);
    std::size_t a = 0;
    for (std::size_t c = 0; c < drop; ++c) a = line.find(',', a) + 1;
    std::size_t b = line.find(',', a);
    line.erase(a - 1, b - a + 1);
    rebuilt += line + "\n";
    if (end == std::string::npos) break;
    start = end + 1;
  }
  const auto missing = out.write("missing.csv", rebuilt);
  Invocation run =
      glovebake("predict " + model + " " + missing.string() + " -o " + (out / "p.trc").string());
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("missing.csv"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("thumb_ip"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(out / "p.trc"));

  // A frame where every sensor dropped out: predict names the take and the frame.
  const auto dropout = out.write("dropout.csv", header + "\n0.5" + std::string(18, ',') + "\n");
  Invocation empty_cells =
      glovebake("predict " + model + " " + dropout.string() + " -o " + (out / "p.trc").string());
  EXPECT_EQ(empty_cells.exit_code, 3) << empty_cells.output;
  EXPECT_NE(empty_cells.output.find("dropout.csv:frame 0"), std::string::npos)
      << empty_cells.output;
  EXPECT_FALSE(std::filesystem::exists(out / "p.trc"));

  // Time going back.
  std::string row;
  for (int c = 0; c < 18; ++c) row += ",100";
  const auto back = out.write("back.csv", header + "\n0.5" + row + "\n0.25" + row + "\n");
  Invocation backwards =
      glovebake("predict " + model + " " + back.string() + " -o " + (out / "p.trc").string());
  EXPECT_EQ(backwards.exit_code, 3) << backwards.output;
  EXPECT_NE(backwards.output.find("back.csv:line 3"), std::string::npos) << backwards.output;
  EXPECT_FALSE(std::filesystem::exists(out / "p.trc"));

  // A broken rig names the JSON pointer.
  std::string rig = testing::read_text(sample("hand.json"));
  rig.replace(rig.find("\"forearm\""), 9, "\"wrist\"");
  std::filesystem::copy(sample("reference.trc"), out / "reference.trc");
  const auto bad_rig = out.write("hand.json", rig);
  Invocation inspect = glovebake("inspect " + bad_rig.string());
  EXPECT_EQ(inspect.exit_code, 3) << inspect.output;
  EXPECT_NE(inspect.output.find("hand.json:/segments/"), std::string::npos) << inspect.output;
  EXPECT_EQ(inspect.output.find("terminate"), std::string::npos) << inspect.output;

  // Unwritable output is exit 4.
  Invocation unwritable = glovebake("predict " + model + " " + sample("takes/fist_to_open.csv") +
                                    " -o /nonexistent/dir/p.trc");
  EXPECT_EQ(unwritable.exit_code, 4) << unwritable.output;
}

// calibrate reads every segment mesh: a NaN or truncated mesh fails there (exit 3, naming the
// mesh file and the place), not only later at bake, and no model is written.
TEST_F(CliTest, CalibrateRefusesBadMeshesNamingTheFile) {
  TempDir copy;
  std::filesystem::copy(sample(""), copy.path(), std::filesystem::copy_options::recursive);
  const std::filesystem::path mesh = copy / "meshes/index_mid.ply";
  std::string bytes;
  {
    std::ifstream in(mesh, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::size_t body = bytes.find("end_header\n");
  ASSERT_NE(body, std::string::npos);
  const std::string nan_x("\x00\x00\xc0\x7f", 4);  // little-endian float NaN
  std::string with_nan = bytes;
  with_nan.replace(body + 11, 4, nan_x);
  std::ofstream(mesh, std::ios::binary) << with_nan;
  const std::string calibrate = "calibrate " + (copy / "hand.json").string() + " " +
                                (copy / "examples.json").string() + " -o " +
                                (copy / "model.json").string();
  Invocation nan = glovebake(calibrate);
  EXPECT_EQ(nan.exit_code, 3) << nan.output;
  EXPECT_NE(nan.output.find(mesh.string() + ": vertex 0 has a non-finite coordinate"),
            std::string::npos)
      << nan.output;
  EXPECT_FALSE(std::filesystem::exists(copy / "model.json"));

  std::ofstream(mesh, std::ios::binary) << bytes.substr(0, body + 11 + 100);  // truncated
  Invocation truncated = glovebake(calibrate);
  EXPECT_EQ(truncated.exit_code, 3) << truncated.output;
  EXPECT_NE(truncated.output.find(mesh.string()), std::string::npos) << truncated.output;
  EXPECT_FALSE(std::filesystem::exists(copy / "model.json"));
}

}  // namespace
}  // namespace glovebake

namespace glovebake {
namespace {

// inspect on a baked file says what bake wrote: its keys, channels, frames and duration.
TEST_F(CliTest, InspectOfABakedFileAgreesWithTheBake) {
  TempDir out;
  const std::string model = (out / "model.json").string(), glb = (out / "hand.glb").string();
  ASSERT_EQ(
      glovebake("calibrate " + sample("hand.json") + " " + sample("examples.json") + " -o " + model)
          .exit_code,
      0);
  const Invocation bake =
      glovebake("bake " + model + " " + sample("takes/fist_to_open.csv") + " -o " + glb);
  ASSERT_EQ(bake.exit_code, 0) << bake.output;
  const std::size_t at = bake.output.find(" frames, ");
  ASSERT_NE(at, std::string::npos) << bake.output;
  const std::size_t keys = std::stoul(bake.output.substr(at + 9));
  const std::size_t channels =
      std::stoul(bake.output.substr(bake.output.find(" keys in ", at) + 9));
  const Invocation inspect = glovebake("inspect " + glb + " --json");
  ASSERT_EQ(inspect.exit_code, 0) << inspect.output;
  const nlohmann::json j = nlohmann::json::parse(inspect.output);
  EXPECT_EQ(j["kind"], "glTF");
  EXPECT_EQ(j["nodes"], 18);
  EXPECT_EQ(j["bytes"].get<std::uintmax_t>(), std::filesystem::file_size(glb));
  ASSERT_EQ(j["animations"].size(), 1u);
  const nlohmann::json& a = j["animations"][0];
  EXPECT_EQ(a["name"], "fist_to_open");
  EXPECT_EQ(a["key_times"], 480);
  EXPECT_NEAR(a["duration_s"].get<double>(), 479.0 / 120.0, 1e-6);
  EXPECT_EQ(a["keys"].get<std::size_t>(), keys) << bake.output;
  EXPECT_EQ(a["channels"].get<std::size_t>(), channels) << bake.output;
}

}  // namespace
}  // namespace glovebake
