// End-to-end: what a new user hits in the first hour (issue 14) — folders where files are
// expected, data sets that would be overwritten, the demo showing calibrate's defaults and how
// to open it in Blender, takes with the same file name, and one exit-code rule.

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "importers/read_gltf_motion.h"
#include "tests/cli/run_glovebake.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using testing::glovebake;
using testing::Invocation;
using testing::shell_quoted;
using testing::TempDir;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The sample and its model, once for the suite.
class FirstHourTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const Invocation data = testing::calibrated_sample(dir_->path());
    ASSERT_EQ(data.exit_code, 0) << data.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string s(const std::string& name) { return shell_quoted(*dir_ / "s" / name); }
  static std::string model() { return shell_quoted(*dir_ / "model.json"); }
  static std::string take() { return s("takes/fist_to_open.csv"); }

  // Exit 3, the path named with "is a directory", never an internal error.
  static void expect_directory_error(const std::string& arguments, const fs::path& folder) {
    const Invocation run = glovebake(arguments);
    EXPECT_EQ(run.exit_code, 3) << arguments << "\n" << run.output;
    EXPECT_TRUE(contains(run.output, folder.string())) << arguments << "\n" << run.output;
    EXPECT_TRUE(contains(run.output, "is a directory")) << arguments << "\n" << run.output;
    EXPECT_FALSE(contains(run.output, "internal error")) << arguments << "\n" << run.output;
  }

  static TempDir* dir_;
  TempDir out_;
};
TempDir* FirstHourTest::dir_ = nullptr;

TEST_F(FirstHourTest, AFolderWhereAFileIsExpectedIsAnInputErrorNamingIt) {
  const fs::path takes = *dir_ / "s/takes", meshes = *dir_ / "s/meshes";
  const std::string glb = shell_quoted(out_ / "x.glb");
  // On the command line: every command that reads files.
  expect_directory_error("bake " + model() + " " + shell_quoted(takes) + " -o " + glb, takes);
  expect_directory_error("bake " + shell_quoted(meshes) + " " + take() + " -o " + glb, meshes);
  expect_directory_error("calibrate " + shell_quoted(*dir_ / "s") + " " + s("examples.json") +
                             " -o " + shell_quoted(out_ / "m.json"),
                         *dir_ / "s");
  expect_directory_error("calibrate " + s("hand.json") + " " + shell_quoted(takes) + " -o " +
                             shell_quoted(out_ / "m.json"),
                         takes);
  expect_directory_error(
      "predict " + model() + " " + shell_quoted(takes) + " -o " + shell_quoted(out_ / "p.trc"),
      takes);
  expect_directory_error(
      "pose " + model() + " --frame " + shell_quoted(takes.string() + ":0") + " -o " + glb, takes);
  expect_directory_error("convert " + shell_quoted(meshes) + " -o " + shell_quoted(out_ / "m.trc"),
                         meshes);
  expect_directory_error("inspect " + shell_quoted(meshes), meshes);
  expect_directory_error("evaluate " + shell_quoted(meshes) + " " + s("examples.json") + " --loo",
                         meshes);
  EXPECT_TRUE(fs::is_empty(out_.path()));

  // Named inside a file: a mesh, the reference markers, an example's markers, a model's mesh.
  TempDir copy;
  fs::copy(*dir_ / "s", copy.path(), fs::copy_options::recursive);
  const std::string hand = testing::read_text(copy / "hand.json");
  const auto replaced = [](std::string text, const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? text : text.replace(at, from.size(), to);
  };
  const std::string calibrate = "calibrate " + shell_quoted(copy / "hand.json") + " " +
                                shell_quoted(copy / "examples.json") + " -o " +
                                shell_quoted(out_ / "m.json");
  fs::create_directory(copy / "meshes/folder.ply");
  const std::string mesh = nlohmann::json::parse(hand)["segments"][3]["mesh"];
  copy.write("hand.json", replaced(hand, "\"" + mesh + "\"", "\"meshes/folder.ply\""));
  expect_directory_error(calibrate, copy / "meshes/folder.ply");
  copy.write("hand.json", replaced(hand, "\"reference.trc\"", "\"meshes\""));
  expect_directory_error(calibrate, copy / "meshes");
  copy.write("hand.json", hand);
  const std::string examples = testing::read_text(copy / "examples.json");
  const std::string markers = nlohmann::json::parse(examples)["examples"][0]["markers"];
  fs::create_directory(copy / "folder.trc");
  copy.write("examples.json", replaced(examples, "\"" + markers + "\"", "\"folder.trc\""));
  expect_directory_error(calibrate, copy / "folder.trc");
  EXPECT_FALSE(fs::exists(out_ / "m.json"));

  // A model whose mesh became a folder (moved data): bake names the mesh.
  nlohmann::json moved = nlohmann::json::parse(testing::read_text(*dir_ / "model.json"));
  for (auto& segment : moved["hand"]["segments"])  // written elsewhere: the meshes by full path
    segment["mesh"] = (*dir_ / segment["mesh"].get<std::string>()).string();
  moved["hand"]["segments"][3]["mesh"] = (copy / "meshes/folder.ply").string();
  const fs::path moved_model = out_.write("moved.json", moved.dump());
  expect_directory_error("bake " + shell_quoted(moved_model) + " " + take() + " -o " + glb,
                         copy / "meshes/folder.ply");
  EXPECT_FALSE(fs::exists(out_ / "x.glb"));
}

TEST_F(FirstHourTest, SampleAndDemoRefuseAnExistingDataSetUnlessOverwrite) {
  const fs::path hand = out_.write("hand.json", "mine\n");
  const Invocation refused = glovebake("sample -o " + shell_quoted(out_.path()));
  EXPECT_EQ(refused.exit_code, 4) << refused.output;
  EXPECT_TRUE(contains(refused.output, hand.string() + ": exists")) << refused.output;
  EXPECT_TRUE(contains(refused.output, "--overwrite")) << refused.output;
  EXPECT_EQ(testing::read_text(hand), "mine\n");
  EXPECT_FALSE(fs::exists(out_ / "examples.json"));
  const Invocation overwritten =
      glovebake("sample -o " + shell_quoted(out_.path()) + " --overwrite");
  EXPECT_EQ(overwritten.exit_code, 0) << overwritten.output;
  EXPECT_NE(testing::read_text(hand), "mine\n");

  const fs::path model = out_.write("demo/model.json", "mine\n");
  const Invocation demo = glovebake("demo -o " + shell_quoted(out_ / "demo"));
  EXPECT_EQ(demo.exit_code, 4) << demo.output;
  EXPECT_TRUE(contains(demo.output, model.string() + ": exists")) << demo.output;
  EXPECT_EQ(testing::read_text(model), "mine\n");
  EXPECT_FALSE(fs::exists(out_ / "demo/sample"));
  // batch's --force keeps its own meaning: it is not an option of sample.
  EXPECT_EQ(glovebake("sample -o " + shell_quoted(out_.path()) + " --force").exit_code, 2);
}

// demo shows what users get: calibrate's defaults (method auto and --reject auto), so the same
// method per segment and the same rejected examples; and the Blender command that opens it.
TEST_F(FirstHourTest, DemoCalibratesAsCalibrateDoesAndPrintsTheBlenderCommand) {
  const fs::path demo_dir = out_ / "demo";
  const Invocation demo = glovebake("demo -o " + shell_quoted(demo_dir));
  ASSERT_EQ(demo.exit_code, 0) << demo.output;
  const Invocation calibrate =
      glovebake("calibrate " + shell_quoted(demo_dir / "sample/hand.json") + " " +
                shell_quoted(demo_dir / "sample/examples.json") + " -o " +
                shell_quoted(out_ / "calibrated.json"));
  ASSERT_EQ(calibrate.exit_code, 0) << calibrate.output;
  const auto demo_model = nlohmann::json::parse(testing::read_text(demo_dir / "model.json"));
  const auto user_model = nlohmann::json::parse(testing::read_text(out_ / "calibrated.json"));
  EXPECT_EQ(demo_model["method"], user_model["method"]);
  ASSERT_EQ(demo_model["tables"].size(), user_model["tables"].size());
  std::size_t choices = 0, rejected = 0;
  for (std::size_t n = 0; n < user_model["tables"].size(); ++n) {
    const auto& mine = demo_model["tables"][n];
    const auto& theirs = user_model["tables"][n];
    EXPECT_EQ(mine.value("choice", nlohmann::json()), theirs.value("choice", nlohmann::json()))
        << theirs["segment"];
    choices += theirs.contains("choice");
    for (std::size_t k = 0; k < theirs["examples"].size(); ++k) {
      EXPECT_EQ(mine["examples"][k].value("weight", 1.0),
                theirs["examples"][k].value("weight", 1.0))
          << theirs["segment"] << " " << theirs["examples"][k]["name"];
      rejected += theirs["examples"][k].contains("weight");
    }
  }
  EXPECT_EQ(choices, 17u);  // every non-root segment chose a method
  EXPECT_GT(rejected, 0u);  // --reject auto did reject (the sample has negative examples)

  // The Blender line: the absolute output, the Smooth shading workaround, the Draco decoder.
  const std::size_t at = demo.output.find("blender --python-expr");
  ASSERT_NE(at, std::string::npos) << demo.output;
  const std::size_t start = demo.output.rfind('\n', at) + 1;
  std::string command = demo.output.substr(start, demo.output.find('\n', at) - start);
  command.erase(0, command.find_first_not_of(' '));
  const std::string glb = fs::absolute(demo_dir / "fist_to_open.glb").lexically_normal().string();
  EXPECT_TRUE(contains(command, "filepath='" + glb + "'")) << command;
  EXPECT_TRUE(contains(command, "import_shading='SMOOTH'")) << command;
  EXPECT_TRUE(contains(command, "BLENDER_EXTERN_DRACO_LIBRARY_PATH=" +
                                    shell_quoted(fs::path(GLOVEBAKE_BLENDER_DRACO))))
      << command;
  // The line as printed, run headless: the hand's 18 segments arrive, animated.
  REQUIRE_TOOL(testing::have_command("blender"), "blender (Debian blender)");
  std::string names;
  for (const auto& segment : demo_model["hand"]["segments"])
    names += "'" + segment["name"].get<std::string>() + "',";
  const std::string headless =
      command.replace(command.find(" blender "), 9, " blender -b --python-exit-code 1 ") +
      " --python-expr \"import bpy; names = {" + names +
      "}; hand = [o for o in bpy.data.objects if o.name in names]; print('segments', len(hand), "
      "'animated', sum(1 for o in hand if o.animation_data and o.animation_data.action))\"";
  std::string report;
  ASSERT_EQ(testing::run_command(headless, report), 0) << headless << "\n" << report;
  EXPECT_FALSE(contains(report, "Traceback")) << report;
  EXPECT_TRUE(contains(report, "segments 18 animated ")) << report;
  EXPECT_FALSE(contains(report, "animated 0\n")) << report;
}

// `make demo` builds the decoder library the printed command names, and replaces the last demo.
TEST(FirstHourMake, MakeDemoBuildsTheBlenderDracoDecoderAndOverwritesTheLastDemo) {
  REQUIRE_TOOL(testing::have_command("make"), "make");
  std::string plan;  // what make would run, not run
  ASSERT_EQ(testing::run_command("make -n -C " + shell_quoted(GLOVEBAKE_SOURCE_DIR) +
                                     " demo BUILD=/nonexistent/build",
                                 plan),
            0)
      << plan;
  EXPECT_TRUE(contains(plan, "cmake --build /nonexistent/build/release")) << plan;
  EXPECT_TRUE(contains(plan, "--target glovebake glovebake_blender_draco")) << plan;
  EXPECT_TRUE(contains(plan, "glovebake demo --output /nonexistent/build/demo --overwrite"))
      << plan;
}

// Two takes with the same file name in one bake: the animations get their folder's name.
TEST_F(FirstHourTest, TakesWithTheSameFileNameBecomeAnimationsNamedByFolder) {
  const std::string csv = testing::read_text(*dir_ / "s/takes/fist_to_open.csv");
  const fs::path a = out_.write("a/take.csv", csv), b = out_.write("b/take.csv", csv);
  const fs::path glb = out_ / "two.glb";
  const Invocation two = glovebake("bake " + model() + " " + shell_quoted(a) + " " +
                                   shell_quoted(b) + " " + take() + " -o " + shell_quoted(glb));
  ASSERT_EQ(two.exit_code, 0) << two.output;
  const GltfMotion motion = read_gltf_motion(glb);
  std::vector<std::string> names;
  for (const auto& animation : motion.animations) names.push_back(animation.name);
  EXPECT_EQ(names, (std::vector<std::string>{"a_take", "b_take", "fist_to_open"}));
  EXPECT_TRUE(contains(two.output, "note: a_take: ")) << two.output;  // notes say which

  // The same file twice: no name tells them apart; refused before any work.
  const Invocation twice = glovebake("bake " + model() + " " + shell_quoted(a) + " " +
                                     shell_quoted(a) + " -o " + shell_quoted(out_ / "same.glb"));
  EXPECT_EQ(twice.exit_code, 2) << twice.output;
  EXPECT_TRUE(contains(twice.output, a.string())) << twice.output;
  EXPECT_TRUE(contains(twice.output, "'a_take'")) << twice.output;
  EXPECT_FALSE(fs::exists(out_ / "same.glb"));
}

// Usage (2): the command line is wrong, including an output format the command does not write
// and a value out of range. Input (3): a place inside an input file, e.g. a row past the end.
TEST_F(FirstHourTest, OneExitCodeRule) {
  const auto expect = [&](const std::string& arguments, int code, const std::string& message,
                          const fs::path& not_written) {
    const Invocation run = glovebake(arguments);
    EXPECT_EQ(run.exit_code, code) << arguments << "\n" << run.output;
    EXPECT_TRUE(contains(run.output, message)) << arguments << "\n" << run.output;
    EXPECT_FALSE(fs::exists(not_written)) << not_written;
  };
  const fs::path c3d = out_ / "p.c3d";
  expect("predict " + model() + " " + take() + " -o " + shell_quoted(c3d), 2, "must end in .trc",
         c3d);
  expect("convert " + s("reference.trc") + " -o " + shell_quoted(c3d), 2, "must end in .trc", c3d);
  const fs::path yaml = out_ / "m.yaml";
  expect("calibrate " + s("hand.json") + " " + s("examples.json") + " -o " + shell_quoted(yaml), 2,
         "must end in .json", yaml);
  const fs::path glb = out_ / "x.glb";
  expect("pose " + model() + " --frame " + take() + ":480 -o " + shell_quoted(glb), 3,
         (*dir_ / "s/takes/fist_to_open.csv").string() + ":row 480: no such row", glb);
  EXPECT_EQ(glovebake("pose " + model() + " --frame " + take() + ":479 -o " + shell_quoted(glb))
                .exit_code,
            0);
  fs::remove(glb);
  for (const char* draco_only : {"--position-bits 12", "--normal-bits 8", "--uv-bits 10"}) {
    expect("bake " + model() + " " + take() + " -o " + shell_quoted(glb) + " " + draco_only, 2,
           "applies with --draco only", glb);
  }
  expect("batch " + model() + " " + s("takes") + " -o " + shell_quoted(out_ / "b") +
             " --position-bits 12",
         2, "--position-bits applies with --draco only", out_ / "b");
  expect("bake " + model() + " " + take() + " -o " + shell_quoted(out_ / "y.glb") + " -o " +
             shell_quoted(glb),
         2, "--output is given twice", glb);
  expect("bake " + model() + " " + take() + " -o " + shell_quoted(glb) +
             " --tolerance-mm 1 --tolerance-mm=2",
         2, "--tolerance-mm is given twice", glb);
  expect("bake " + model() + " " + take() + " -o " + shell_quoted(glb) + " --fps 0", 2,
         "--fps expects a rate > 0", glb);
  // With --draco they are fine.
  EXPECT_EQ(glovebake("bake " + model() + " " + take() + " -o " + shell_quoted(glb) +
                      " --draco --position-bits 12")
                .exit_code,
            0);
}

}  // namespace
}  // namespace glovebake
