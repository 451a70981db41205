// End-to-end: what a new user hits in the first hour (issue 14) — folders where files are
// expected, data sets that would be overwritten, the demo showing calibrate's defaults and how
// to open it in Blender, takes with the same file name, and one exit-code rule.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "importers/read_gltf_motion.h"
#include "tests/cli/run_glovebake.h"
#include "tests/cli/sample_suite.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using testing::glovebake;
using testing::Invocation;
using testing::shell_quoted;
using testing::TempDir;

using testing::contains;

// The sample and its model, once for the suite.
class FirstHourTest : public testing::CalibratedSampleSuite {
 protected:
  static std::string model() { return shell_quoted(*dir_ / "model.json"); }
  static std::string take() { return q(s("takes/fist_to_open.csv")); }

  // Exit 3, the path named with "is a directory", never an internal error.
  static void expect_directory_error(const std::string& arguments, const fs::path& folder) {
    const Invocation run = glovebake(arguments);
    EXPECT_EQ(run.exit_code, 3) << arguments << "\n" << run.output;
    EXPECT_TRUE(contains(run.output, folder.string())) << arguments << "\n" << run.output;
    EXPECT_TRUE(contains(run.output, "is a directory")) << arguments << "\n" << run.output;
    EXPECT_FALSE(contains(run.output, "internal error")) << arguments << "\n" << run.output;
  }

  TempDir out_;
};

TEST_F(FirstHourTest, AFolderWhereAFileIsExpectedIsAnInputErrorNamingIt) {
  const fs::path takes = *dir_ / "s/takes", meshes = *dir_ / "s/meshes";
  const std::string glb = shell_quoted(out_ / "x.glb");
  // On the command line: every command that reads files.
  expect_directory_error("bake " + model() + " " + shell_quoted(takes) + " -o " + glb, takes);
  expect_directory_error("bake " + shell_quoted(meshes) + " " + take() + " -o " + glb, meshes);
  expect_directory_error("calibrate " + shell_quoted(*dir_ / "s") + " " + q(s("examples.json")) +
                             " -o " + shell_quoted(out_ / "m.json"),
                         *dir_ / "s");
  expect_directory_error("calibrate " + q(s("hand.json")) + " " + shell_quoted(takes) + " -o " +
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
  expect_directory_error(
      "evaluate " + shell_quoted(meshes) + " " + q(s("examples.json")) + " --loo", meshes);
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

  // The Blender line: the import script the demo wrote, the absolute output, the Draco decoder.
  const std::size_t at = demo.output.find("blender --python ");
  ASSERT_NE(at, std::string::npos) << demo.output;
  const std::size_t start = demo.output.rfind('\n', at) + 1;
  std::string command = demo.output.substr(start, demo.output.find('\n', at) - start);
  command.erase(0, command.find_first_not_of(' '));
  const auto absolute = [](const fs::path& p) { return fs::absolute(p).lexically_normal(); };
  EXPECT_TRUE(contains(
      command, "--python " + shell_quoted(absolute(demo_dir / "glovebake_import.py")) + " -- " +
                   shell_quoted(absolute(demo_dir / "fist_to_open.glb")) + " --clear"))
      << command;
  EXPECT_EQ(testing::read_text(demo_dir / "glovebake_import.py"),
            testing::read_text(fs::path(GLOVEBAKE_SOURCE_DIR) / "exporter/blender_import.py"));
  EXPECT_TRUE(contains(command, "BLENDER_EXTERN_DRACO_LIBRARY_PATH=" +
                                    shell_quoted(fs::path(GLOVEBAKE_BLENDER_DRACO))))
      << command;
  // The line as printed, run headless: the hand's 18 segments arrive, animated, at the take's
  // rate and over its frames.
  REQUIRE_TOOL(testing::have_command("blender"), "blender (Debian blender)");
  const fs::path blend = out_ / "demo.blend";
  const std::string headless =
      command.replace(command.find(" blender "), 9, " blender -b --python-exit-code 1 ") +
      " --save " + shell_quoted(blend);
  std::string report;
  ASSERT_EQ(testing::run_command(headless, report), 0) << headless << "\n" << report;
  EXPECT_FALSE(contains(report, "Traceback")) << report;
  EXPECT_TRUE(contains(report, "take fist_to_open (1 of 1), 120 fps, frames 0..")) << report;
  std::string names;
  for (const auto& segment : demo_model["hand"]["segments"])
    names += "'" + segment["name"].get<std::string>() + "',";
  const std::string check =
      "blender -b --python-exit-code 1 " + shell_quoted(blend) +
      " --python-expr \"import bpy; names = {" + names +
      "}; hand = [o for o in bpy.data.objects if o.name in names]; print('segments', len(hand), "
      "'animated', sum(1 for o in hand if o.animation_data and o.animation_data.action))\"";
  ASSERT_EQ(testing::run_command(check, report), 0) << check << "\n" << report;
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
  expect("convert " + q(s("reference.trc")) + " -o " + shell_quoted(c3d), 2, "must end in .trc",
         c3d);
  const fs::path yaml = out_ / "m.yaml";
  expect(
      "calibrate " + q(s("hand.json")) + " " + q(s("examples.json")) + " -o " + shell_quoted(yaml),
      2, "must end in .json", yaml);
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
  expect("batch " + model() + " " + q(s("takes")) + " -o " + shell_quoted(out_ / "b") +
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

namespace glovebake {
namespace {

// calibrate --embed-meshes: one file that travels alone. Copied on its own to another folder,
// the model bakes the same file, byte for byte, as the model beside its meshes.
TEST_F(FirstHourTest, EmbeddedMeshesMakeAModelThatTravelsAlone) {
  const fs::path alone = out_ / "farm/node7/model.json";
  fs::create_directories(alone.parent_path());
  const Invocation embedded =
      glovebake("calibrate " + q(s("hand.json")) + " " + q(s("examples.json")) +
                " --embed-meshes -o " + shell_quoted(out_ / "embedded.json"));
  ASSERT_EQ(embedded.exit_code, 0) << embedded.output;
  fs::copy_file(out_ / "embedded.json", alone);
  EXPECT_FALSE(contains(testing::read_text(alone), "\"mesh\":"));

  const Invocation reference =
      glovebake("bake " + model() + " " + take() + " -o " + shell_quoted(out_ / "reference.glb"));
  ASSERT_EQ(reference.exit_code, 0) << reference.output;
  const Invocation travelled = glovebake("bake " + shell_quoted(alone) + " " + take() + " -o " +
                                         shell_quoted(out_ / "travelled.glb"));
  ASSERT_EQ(travelled.exit_code, 0) << travelled.output;
  EXPECT_EQ(testing::read_text(out_ / "travelled.glb"), testing::read_text(out_ / "reference.glb"));

  const Invocation usage = glovebake("calibrate --embed-meshes " + q(s("hand.json")));
  EXPECT_EQ(usage.exit_code, 2) << usage.output;
}

}  // namespace
}  // namespace glovebake

namespace glovebake {
namespace {

// inspect reads glovebake's own outputs: the model (methods, leave-one-out errors, rejected
// examples, meshes checked) and batch's report (states, failures, totals).
TEST_F(FirstHourTest, InspectReadsTheModelAndTheBatchReport) {
  const Invocation json = glovebake("inspect --json " + model());
  ASSERT_EQ(json.exit_code, 0) << json.output;
  const nlohmann::json j = nlohmann::json::parse(json.output);
  const nlohmann::json file = nlohmann::json::parse(testing::read_text(*dir_ / "model.json"));
  EXPECT_EQ(j["kind"], "hand model");
  EXPECT_EQ(j["method"], file["method"]);
  ASSERT_EQ(j["segments"].size(), file["hand"]["segments"].size());
  std::size_t rejected = 0;
  for (std::size_t n = 1; n < j["segments"].size(); ++n) {
    const nlohmann::json& table = file["tables"][n];
    EXPECT_EQ(j["segments"][n]["method"], table["choice"]["method"]) << n;
    EXPECT_EQ(j["segments"][n]["loo_error_mm"], table["choice"]["loo_error_mm"]) << n;
    std::size_t zero_weight = 0;
    for (const auto& e : table["examples"]) zero_weight += e.value("weight", 1.0) == 0.0;
    EXPECT_EQ(j["segments"][n]["rejected"].size(), zero_weight) << n;
    EXPECT_EQ(j["segments"][n]["examples_used"].get<std::size_t>() + zero_weight,
              table["examples"].size());
    rejected += zero_weight;
    EXPECT_TRUE(j["segments"][n]["mesh_check"]["closed"].get<bool>()) << n;
  }
  EXPECT_EQ(j["rejected_pairs"], rejected);
  EXPECT_GT(rejected, 0u);
  const Invocation text = glovebake("inspect " + model());
  EXPECT_TRUE(contains(text.output, "hand model")) << text.output;
  EXPECT_TRUE(contains(text.output, " loo ")) << text.output;

  // A batch with one take that fails (its sensors do not match the rig).
  fs::create_directories(out_ / "takes");
  fs::copy_file(*dir_ / "s/takes/fist_to_open.csv", out_ / "takes/good.csv");
  std::ofstream(out_ / "takes/bad.csv") << "time,nothing\n0,1\n0.01,2\n";
  const Invocation batch = glovebake("batch " + model() + " " + shell_quoted(out_ / "takes") +
                                     " -o " + shell_quoted(out_ / "out"));
  ASSERT_EQ(batch.exit_code, 3) << batch.output;
  const Invocation report =
      glovebake("inspect --json " + shell_quoted(out_ / "out/batch-report.json"));
  ASSERT_EQ(report.exit_code, 0) << report.output;
  const nlohmann::json r = nlohmann::json::parse(report.output);
  EXPECT_EQ(r["kind"], "batch report");
  EXPECT_EQ(r["takes"], 2);
  EXPECT_EQ(r["states"]["ok"], 1);
  EXPECT_EQ(r["states"]["failed"], 1);
  ASSERT_EQ(r["failed"].size(), 1u);
  EXPECT_TRUE(contains(r["failed"][0]["take"], "bad.csv"));
  EXPECT_EQ(r["frames"], 480);
  const Invocation report_text =
      glovebake("inspect " + shell_quoted(out_ / "out/batch-report.json"));
  EXPECT_TRUE(contains(report_text.output, "2 takes (1 failed, 1 ok)")) << report_text.output;
  EXPECT_TRUE(contains(report_text.output, "failed: ")) << report_text.output;

  std::ofstream(out_ / "broken.json")
      << R"({"format": "glovebake-batch-report/1", "model": "m", "settings": "", "takes": [3]})";
  const Invocation broken = glovebake("inspect " + shell_quoted(out_ / "broken.json"));
  EXPECT_EQ(broken.exit_code, 3) << broken.output;
  EXPECT_TRUE(contains(broken.output, "broken.json:/takes/0")) << broken.output;
  std::ofstream(out_ / "typed.json") << R"({"format": "glovebake-batch-report/1", "model": "m",
      "settings": "", "takes": [{"take": "a.csv", "output": "a.glb", "status": "ok",
      "frames": "many"}]})";
  const Invocation typed = glovebake("inspect " + shell_quoted(out_ / "typed.json"));
  EXPECT_EQ(typed.exit_code, 3) << typed.output;  // an input error, not an internal one
  EXPECT_TRUE(contains(typed.output, "typed.json:/takes/0/frames")) << typed.output;
}

}  // namespace
}  // namespace glovebake

namespace glovebake {
namespace {

// evaluate MODEL.json POSTURES.json: the model as calibrated. A linear model without rejection
// evaluated on the held-out posture gives exactly what evaluate's own fit of the same examples
// with that posture held out gives.
TEST_F(FirstHourTest, EvaluateTakesACalibratedModel) {
  const fs::path linear = out_ / "linear.json";
  ASSERT_EQ(glovebake("calibrate " + q(s("hand.json")) + " " + q(s("examples.json")) +
                      " --method linear --reject none -o " + shell_quoted(linear))
                .exit_code,
            0);
  const Invocation as_model =
      glovebake("evaluate " + shell_quoted(linear) + " " + q(s("eval/eval.json")) + " --json " +
                shell_quoted(out_ / "model_eval.json"));
  ASSERT_EQ(as_model.exit_code, 0) << as_model.output;
  EXPECT_TRUE(contains(as_model.output, "on 1 posture of ")) << as_model.output;

  // The examples and the evaluation posture in one file (paths relative to it).
  nlohmann::json all = nlohmann::json::parse(testing::read_text(*dir_ / "s/examples.json"));
  nlohmann::json eval = nlohmann::json::parse(testing::read_text(*dir_ / "s/eval/eval.json"));
  for (auto& posture : eval["examples"]) {
    for (const char* key : {"glove", "markers"})
      posture[key] = "eval/" + posture[key].get<std::string>();
    all["examples"].push_back(posture);
  }
  const fs::path combined = *dir_ / "s/combined.json";
  std::ofstream(combined) << all.dump(1);
  const std::string held = eval["examples"][0]["name"];
  const Invocation refit =
      glovebake("evaluate " + q(s("hand.json")) + " " + shell_quoted(combined) + " --holdout " +
                held + " --methods linear --json " + shell_quoted(out_ / "refit.json"));
  ASSERT_EQ(refit.exit_code, 0) << refit.output;
  const nlohmann::json a = nlohmann::json::parse(testing::read_text(out_ / "model_eval.json"));
  const nlohmann::json b = nlohmann::json::parse(testing::read_text(out_ / "refit.json"));
  EXPECT_EQ(a["method"], "linear");
  EXPECT_EQ(a["mean_mm"], b["methods"]["linear"]["mean_mm"]);
  EXPECT_EQ(a["max_mm"], b["methods"]["linear"]["max_mm"]);
  EXPECT_EQ(a["markers"], b["methods"]["linear"]["markers"]);
  EXPECT_EQ(a["per_segment_mm"], b["methods"]["linear"]["per_segment_mm"]);
  EXPECT_TRUE(a["per_posture_mm"].contains(held));

  // Options that choose what a fit uses do not apply to a fitted model.
  const Invocation loo = glovebake("evaluate " + model() + " " + q(s("eval/eval.json")) + " --loo");
  EXPECT_EQ(loo.exit_code, 2) << loo.output;
  EXPECT_TRUE(contains(loo.output, "--loo does not apply to a calibrated model")) << loo.output;
}

}  // namespace
}  // namespace glovebake
