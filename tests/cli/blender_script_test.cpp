// glovebake blender-script: the import script is the one in the source tree, and Blender (the
// real, headless Debian one) gets the take's frame rate and range, the chosen take and the
// studio camera from it.

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "importers/read_mesh.h"
#include "tests/cli/run_glovebake.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using testing::glovebake;
using testing::shell_quoted;

using testing::contains;

const fs::path kScriptSource = fs::path(GLOVEBAKE_SOURCE_DIR) / "exporter/blender_import.py";

class BlenderScriptTest : public ::testing::Test {
 protected:
  testing::TempDir dir_;
};

TEST_F(BlenderScriptTest, PrintsAndWritesTheScriptOfTheSourceTree) {
  const testing::Invocation printed = glovebake("blender-script");
  ASSERT_EQ(printed.exit_code, 0) << printed.output;
  EXPECT_EQ(printed.output, testing::read_text(kScriptSource));

  const fs::path file = dir_.path() / "import.py";
  const testing::Invocation written = glovebake("blender-script -o " + shell_quoted(file));
  ASSERT_EQ(written.exit_code, 0) << written.output;
  EXPECT_EQ(testing::read_text(file), testing::read_text(kScriptSource));

  const testing::Invocation missing =
      glovebake("blender-script -o " + shell_quoted(dir_.path() / "no/such/folder/import.py"));
  EXPECT_EQ(missing.exit_code, 4) << missing.output;
  const testing::Invocation extra = glovebake("blender-script take.glb");
  EXPECT_EQ(extra.exit_code, 2) << extra.output;
}

// The sample's take (120 Hz, 480 rows) and every second row of it (60 Hz, 240 rows) in one file.
class BlenderImportTest : public BlenderScriptTest {
 protected:
  void SetUp() override {
    REQUIRE_TOOL(testing::have_command("blender"), "blender (Debian blender)");
    const testing::Invocation sample = testing::calibrated_sample(dir_.path());
    ASSERT_EQ(sample.exit_code, 0) << sample.output;
    std::istringstream rows(testing::read_text(dir_.path() / "s/takes/fist_to_open.csv"));
    std::ofstream half(dir_.path() / "half_rate.csv");
    std::string line;
    for (int row = -1; std::getline(rows, line); ++row) {
      if (row < 0 || row % 2 == 0) half << line << "\n";
    }
    half.close();
    script_ = dir_.path() / "import.py";
    ASSERT_EQ(glovebake("blender-script -o " + shell_quoted(script_)).exit_code, 0);
  }

  // Runs the script on `glb` with `arguments`, saves the scene, and prints `expression`'s
  // result evaluated on the saved scene; returns both outputs.
  std::string import(const fs::path& glb, const std::string& arguments,
                     const std::string& expression, int expected_exit = 0) {
    const fs::path blend = dir_.path() / "scene.blend";
    fs::remove(blend);
    std::string report;
    const std::string command = std::string("blender -b --factory-startup --python-exit-code 1 ") +
                                "--python " + shell_quoted(script_) + " -- " + shell_quoted(glb) +
                                " " + arguments + " --save " + shell_quoted(blend);
    EXPECT_EQ(testing::run_command(command, report), expected_exit) << command << "\n" << report;
    if (expected_exit != 0) return report;
    std::string checked;
    const std::string check =
        "blender -b --factory-startup --python-exit-code 1 " + shell_quoted(blend) +
        " --python-expr \"import bpy; s = " + "bpy.context.scene; print('CHECK', " + expression +
        ")\"";
    EXPECT_EQ(testing::run_command(check, checked), 0) << check << "\n" << checked;
    return report + checked;
  }

  // The sample's take baked with `camera` (bake --camera) into `glb`.
  testing::Invocation bake_with_camera(const fs::path& camera, const fs::path& glb) const {
    return glovebake("bake " + shell_quoted(dir_.path() / "model.json") + " " +
                     shell_quoted(dir_.path() / "s/takes/fist_to_open.csv") + " --camera " +
                     shell_quoted(camera) + " -o " + shell_quoted(glb));
  }

  fs::path script_;
};

// Keys on whole frames at the take's own rate, the range over its frames, its action active.
TEST_F(BlenderImportTest, SetsTheTakesRateFrameRangeAndAction) {
  const fs::path glb = dir_.path() / "two.glb";
  const testing::Invocation bake =
      glovebake("bake " + shell_quoted(dir_.path() / "model.json") + " " +
                shell_quoted(dir_.path() / "s/takes/fist_to_open.csv") + " " +
                shell_quoted(dir_.path() / "half_rate.csv") + " -o " + shell_quoted(glb));
  ASSERT_EQ(bake.exit_code, 0) << bake.output;

  // The first active action, the largest distance of any key from a whole frame, the last
  // key's frame, and whether the startup cube is there.
  const std::string animated =
      "for o in bpy.data.objects if o.animation_data and o.animation_data.action "
      "for c in o.animation_data.action.fcurves for p in c.keyframe_points";
  const std::string keys =
      "[o.animation_data.action.name for o in bpy.data.objects if o.animation_data and "
      "o.animation_data.action][:1], 'offset', round(max(abs(p.co[0] - round(p.co[0])) " +
      animated + "), 4), 'last', max(p.co[0] " + animated + "), 'cube', 'Cube' in bpy.data.objects";
  const std::string first = import(
      glb, "--clear", "s.render.fps, s.render.fps_base, s.frame_start, s.frame_end, " + keys);
  EXPECT_TRUE(contains(first, "take fist_to_open (1 of 2), 120 fps, frames 0..479")) << first;
  EXPECT_TRUE(contains(first, "CHECK 120 1.0 0 479 ['fist_to_open")) << first;
  EXPECT_TRUE(contains(first, "offset 0.0 last 479.0 cube False\n")) << first;

  const std::string second =
      import(glb, "--take half_rate", "s.render.fps, s.frame_start, s.frame_end, " + keys);
  EXPECT_TRUE(contains(second, "take half_rate (2 of 2), 60 fps, frames 0..239")) << second;
  EXPECT_TRUE(contains(second, "CHECK 60 0 239 ['half_rate")) << second;
  EXPECT_TRUE(contains(second, "offset 0.0 last 239.0 cube True\n")) << second;  // no --clear

  const std::string unknown = import(glb, "--take nope", "", 1);
  EXPECT_TRUE(contains(unknown, "no take 'nope' (takes: fist_to_open, half_rate)")) << unknown;
}

// bake --camera: the studio camera becomes the scene camera with the image's size, and the
// principal point's offset from the centre becomes Blender's lens shift.
TEST_F(BlenderImportTest, MakesTheStudioCameraTheSceneCamera) {
  const fs::path camera = dir_.path() / "camera.json";
  std::ofstream(camera) << R"({"format": "glovebake-camera/1", "width": 1920, "height": 1080,
    "fx": 1500.0, "fy": 1500.0, "cx": 1056.0, "cy": 486.0,
    "world_to_camera": {"rotation": [[1,0,0],[0,1,0],[0,0,1]], "translation": [0,0,700], "unit": "mm"}})";
  const fs::path glb = dir_.path() / "camera.glb";
  const testing::Invocation bake = bake_with_camera(camera, glb);
  ASSERT_EQ(bake.exit_code, 0) << bake.output;
  const std::string report =
      import(glb, "--clear",
             "s.camera.type, s.render.resolution_x, s.render.resolution_y, "
             "round(s.camera.data.shift_x, 6), round(s.camera.data.shift_y, 6), "
             "round(s.camera.data.angle_y, 6)");
  EXPECT_TRUE(contains(report, ", camera ")) << report;
  // shift: (959.5 − 1056) / 1080, (486 − 539.5) / 1080 (in units of the fitted side, the
  // height; the view moves opposite to the
  // principal point; OpenCV's image centre is at ((w − 1) / 2, (h − 1) / 2)); vertical angle
  // 2 atan(540 / 1500). RendersTheSilhouetteGlovebakeRenderDoes checks it in a picture.
  EXPECT_TRUE(contains(report, "CHECK CAMERA 1920 1080 -0.089352 -0.049537 0.691111")) << report;
}

// A moving camera (camera.json's track): Blender plays the camera node's keys, so the scene
// camera is where the track puts it at each frame.
TEST_F(BlenderImportTest, PlaysAMovingCamerasTrack) {
  const fs::path camera = dir_.path() / "moving.json";
  std::ofstream(camera) << R"({"format": "glovebake-camera/1", "width": 1920, "height": 1080,
    "fx": 1500.0, "fy": 1500.0, "cx": 959.5, "cy": 539.5, "track": {"file": "track.csv"}})";
  // The camera centre from (−22, 0, 380) mm to (80, 0, 380) mm over the take's 4 s.
  const double h = std::sqrt(0.5);
  std::ofstream(dir_.path() / "track.csv") << "# units: mm\ntime,x,y,z,qw,qx,qy,qz\n"
                                           << "0,-22,0,380,0," << h << "," << h << ",0\n"
                                           << "4,80,0,380,0," << h << "," << h << ",0\n";
  const fs::path glb = dir_.path() / "moving.glb";
  const testing::Invocation bake = bake_with_camera(camera, glb);
  ASSERT_EQ(bake.exit_code, 0) << bake.output;
  // The camera's world position (Blender: z up, metres, as the rig) at frames 0, 240 and 479.
  const std::string at =
      "[tuple(round(v, 4) + 0.0 for v in (s.frame_set(f), s.camera.matrix_world)[1]"
      ".translation) for f in (0, 240, 479)]";
  const std::string report = import(glb, "--clear", at);
  EXPECT_TRUE(contains(report,
                       "CHECK [(-0.022, 0.0, 0.38), (0.029, 0.0, 0.38), (0.0798, 0.0, "
                       "0.38)]"))
      << report;
}

// The same frame seen by Blender (the baked file with its camera, imported by the script and
// rendered by Cycles, alpha only) and by glovebake render: the same silhouette. The principal
// point is off centre, so Blender's lens shift is part of what is compared.
TEST_F(BlenderImportTest, RendersTheSilhouetteGlovebakeRenderDoes) {
  const fs::path camera = dir_.path() / "camera.json";
  std::ofstream(camera) << R"({"format": "glovebake-camera/1", "width": 960, "height": 540,
    "fx": 750.0, "fy": 750.0, "cx": 500.25, "cy": 260.75,
    "world_to_camera": {"rotation": [[0,1,0],[1,0,0],[0,0,-1]], "translation": [0, 22, 380], "unit": "mm"}})";
  const std::string take = shell_quoted(dir_.path() / "s/takes/fist_to_open.csv");
  const std::string model = shell_quoted(dir_.path() / "model.json");
  const fs::path glb = dir_.path() / "camera.glb";
  const testing::Invocation bake = bake_with_camera(camera, glb);
  ASSERT_EQ(bake.exit_code, 0) << bake.output;
  const testing::Invocation render =
      glovebake("render " + model + " " + take + " --camera " + shell_quoted(camera) + " -o " +
                shell_quoted(dir_.path() / "frames") + " --frames 240");
  ASSERT_EQ(render.exit_code, 0) << render.output;
  import(glb, "--clear", "1");
  const fs::path png = dir_.path() / "blender.0240.png";
  std::string rendered;
  const std::string command =
      "blender -b --factory-startup --python-exit-code 1 " +
      shell_quoted(dir_.path() / "scene.blend") +
      " --python-expr \"import bpy; s = bpy.context.scene; s.frame_set(240); "
      "s.render.engine = 'CYCLES'; s.cycles.device = 'CPU'; s.cycles.samples = 16; "
      "s.cycles.use_denoising = False; s.render.film_transparent = True; "
      "s.render.image_settings.file_format = 'PNG'; s.render.image_settings.color_mode = 'RGBA'; "
      "s.render.filepath = '" +
      png.string() + "'; bpy.ops.render.render(write_still=True)\"";
  ASSERT_EQ(testing::run_command(command, rendered), 0) << rendered;

  const auto alpha = [](const fs::path& file, std::vector<float>& out) {
    auto in = OIIO::ImageInput::open(file.string());
    if (!in) return false;
    const OIIO::ImageSpec& spec = in->spec();
    std::vector<float> all(std::size_t(spec.width) * std::size_t(spec.height) *
                           std::size_t(spec.nchannels));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, all.data())) return false;
    out.clear();
    for (std::size_t i = 0; i < all.size(); i += std::size_t(spec.nchannels))
      out.push_back(all[i + std::size_t(spec.alpha_channel)]);
    return spec.width == 960 && spec.height == 540;
  };
  std::vector<float> ours, blenders;
  ASSERT_TRUE(alpha(dir_.path() / "frames/fist_to_open.0240.exr", ours));
  ASSERT_TRUE(alpha(png, blenders));
  std::size_t both = 0, either = 0;
  for (std::size_t i = 0; i < ours.size(); ++i) {
    both += ours[i] > 0.5f && blenders[i] > 0.5f;
    either += ours[i] > 0.5f || blenders[i] > 0.5f;
  }
  ASSERT_GT(either, 20000u);  // the hand is in the picture
  const double iou = double(both) / double(either);
  EXPECT_GE(iou, 0.98) << both << " of " << either << " pixels";
  std::cout << "silhouette IoU against Blender: " << iou << " (" << either << " pixels)\n";
}

// pose's OBJ and PLY as Blender's own importers read them: with --mesh-units m and the up axis
// each importer expects (OBJ: +Y, which it turns to its +Z; PLY: as written) the hand lands where
// the rig frame (+Z up, like Blender's) has it, in metres, and the OBJ gives an object per
// segment named after it.
TEST_F(BlenderImportTest, PosedObjAndPlyLandInPlace) {
  const std::string pose = "pose " + shell_quoted(dir_.path() / "model.json") + " --frame " +
                           shell_quoted(dir_.path() / "s/takes/fist_to_open.csv") + ":300 ";
  for (const std::string arguments : {"-o rig.obj", "--mesh-units m --mesh-up y -o hand.obj",
                                      "--mesh-units m --mesh-up z -o hand.ply"}) {
    const std::string file = arguments.substr(arguments.rfind(' ') + 1);
    const testing::Invocation run = glovebake(pose + arguments.substr(0, arguments.rfind(' ')) +
                                              " " + shell_quoted(dir_.path() / file));
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
  // The expected box: the rig-frame file's vertices in metres.
  const TriangleMesh rig = read_mesh(dir_.path() / "rig.obj", 1.0);
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3f& p : rig.positions_mm) box.extend(0.001 * p.cast<double>());
  std::ostringstream expected;
  expected.precision(9);
  for (int i = 0; i < 3; ++i) expected << box.min()[i] << " ";
  for (int i = 0; i < 3; ++i) expected << box.max()[i] << " ";
  std::string names;
  std::istringstream obj(testing::read_text(dir_.path() / "hand.obj"));
  for (std::string line; std::getline(obj, line);) {
    if (line.rfind("o ", 0) == 0) names += line.substr(2) + ",";
  }
  const fs::path check = dir_.path() / "check.py";
  std::ofstream(check) << R"(import bpy, sys
args = sys.argv[sys.argv.index('--') + 1:]
obj, ply, names = args[0], args[1], sorted(args[2].strip(',').split(','))
want = [float(v) for v in args[3:9]]
def box(objects):
    points = [o.matrix_world @ v.co for o in objects for v in o.data.vertices]
    return [min(p[i] for p in points) for i in range(3)] + [max(p[i] for p in points) for i in range(3)]
def check(label, objects):
    got = box(objects)
    off = max(abs(a - b) for a, b in zip(got, want))
    print('CHECK', label, len(objects), 'objects, box off by', 'under 1e-6' if off < 1e-6 else off)
bpy.ops.wm.obj_import(filepath=obj)
imported = list(bpy.context.selected_objects)
print('CHECK obj names', sorted(o.name for o in imported) == names)
check('obj', imported)
for o in imported:
    bpy.data.objects.remove(o)
bpy.ops.import_mesh.ply(filepath=ply)
check('ply', list(bpy.context.selected_objects))
)";
  std::string report;
  const std::string command =
      "blender -b --factory-startup --python-exit-code 1 --python " + shell_quoted(check) + " -- " +
      shell_quoted(dir_.path() / "hand.obj") + " " + shell_quoted(dir_.path() / "hand.ply") + " " +
      names + " " + expected.str();
  ASSERT_EQ(testing::run_command(command, report), 0) << command << "\n" << report;
  EXPECT_TRUE(contains(report, "CHECK obj names True\n")) << report;
  EXPECT_TRUE(contains(report, "CHECK obj 18 objects, box off by under 1e-6\n")) << report;
  EXPECT_TRUE(contains(report, "CHECK ply 1 objects, box off by under 1e-6\n")) << report;
}

}  // namespace
}  // namespace glovebake
