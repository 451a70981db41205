// glovebake render end to end on the sample: frames named and numbered as documented, the EXR
// as oiiotool (OpenImageIO's own tool) lists it, and every usage and input error before any
// frame is written.

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/cli/run_glovebake.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using testing::contains;
using testing::exr_without_date;
using testing::glovebake;
using testing::Invocation;
using testing::shell_quoted;

class RenderCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const Invocation sample = testing::calibrated_sample(dir_.path());
    ASSERT_EQ(sample.exit_code, 0) << sample.output;
  }
  std::string render(const std::string& options) const {
    return "render " + shell_quoted(dir_.path() / "model.json") + " " +
           shell_quoted(dir_.path() / "s/takes/fist_to_open.csv") + " " + options;
  }
  std::string camera() const { return "--camera " + shell_quoted(dir_.path() / "s/camera.json"); }
  testing::TempDir dir_;
};

TEST_F(RenderCliTest, RendersTheFramesAskedForAsMultiChannelExrs) {
  const fs::path out = dir_.path() / "frames";
  const Invocation r =
      glovebake(render(camera() + " -o " + shell_quoted(out) + " --frames 0:200:100 --spp 4"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "wrote 3 frames of fist_to_open to " + out.string() +
                                     " (fist_to_open.0000.exr ... fist_to_open.0200.exr): "
                                     "1920x1080, 4 spp, 120 Hz"))
      << r.output;
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(out)) {
    ++files;
    EXPECT_EQ(entry.path().extension(), ".exr") << entry.path();  // no temporaries left
  }
  EXPECT_EQ(files, 3u);
  for (const char* name :
       {"fist_to_open.0000.exr", "fist_to_open.0100.exr", "fist_to_open.0200.exr"})
    EXPECT_TRUE(fs::exists(out / name)) << name;

  if (!testing::have_command("oiiotool")) GTEST_SKIP() << "oiiotool (openimageio-tools) missing";
  std::string info;
  ASSERT_EQ(testing::run_command(
                "oiiotool --info -v " + shell_quoted(out / "fist_to_open.0100.exr"), info),
            0)
      << info;
  for (const char* part :
       {"1920 x 1080, 24 channel", "R (half), G (half), B (half), A (half), Z (float)",
        "CryptoSegment00.R (float)", "CryptoSegment02.A (float)", "N.x (half)", "forward.u (float)",
        "backward.v (float)", "\"uint32_to_float32\"", "\"MurmurHash3_32\"", "\"CryptoSegment\"",
        "\"thumb_dist\":\"", "FramesPerSecond: 120/1", "glovebake/frame: 100",
        "glovebake/take: \"fist_to_open\"", "compression: \"zip\""})
    EXPECT_TRUE(contains(info, part)) << part << "\n" << info;
}

TEST_F(RenderCliTest, ErrorsComeBeforeAnyFrame) {
  const fs::path out = dir_.path() / "frames";
  const std::string o = " -o " + shell_quoted(out);
  struct Case {
    std::string options;
    int exit_code;
    std::string message;
  };
  std::ofstream(dir_.path() / "bad_camera.json")
      << R"({"format": "glovebake-camera/1", "width": 0})";
  std::ofstream(dir_.path() / "a_file") << "x";
  const std::vector<Case> cases = {
      {o, 2, "missing --camera camera.json"},
      {camera(), 2, "missing -o DIR"},
      {camera() + o + " --frames 0:480", 2, "has 480 frames at 120 Hz (0 to 479)"},
      {camera() + o + " --frames 5:2", 2, "expected 0 ≤ A ≤ B"},
      {camera() + o + " --frames 0:10:0", 2, "STEP must be at least 1"},
      {camera() + o + " --frames a:b", 2, "'a' is not a whole number"},
      {camera() + o + " --spp 0", 2, "--spp: a whole number of samples per pixel"},
      {camera() + o + " --spp 2.5", 2, "--spp: a whole number of samples per pixel"},
      {"--camera " + shell_quoted(dir_.path() / "bad_camera.json") + o, 3, "bad_camera.json"},
      {camera() + " -o " + shell_quoted(dir_.path() / "a_file"), 4, "is not a folder"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.options);
    const Invocation r = glovebake(render(c.options));
    EXPECT_EQ(r.exit_code, c.exit_code) << r.output;
    EXPECT_TRUE(contains(r.output, c.message)) << r.output;
    if (fs::exists(out)) {
      EXPECT_TRUE(fs::is_empty(out));
    }
  }
}

// batch --render: every take into its own folder, the frames those render writes; resumed
// frame by frame (a missing frame or a newer camera renders the take again).
TEST_F(RenderCliTest, BatchRendersEveryTakeAsRenderDoesAndResumes) {
  const fs::path takes = dir_.path() / "takes";
  fs::create_directories(takes);
  fs::copy_file(dir_.path() / "s/takes/fist_to_open.csv", takes / "fist_to_open.csv");
  {  // b: the first half of the take
    std::ifstream in(dir_.path() / "s/takes/fist_to_open.csv");
    std::ofstream b(takes / "b.csv");
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    for (std::size_t i = 0; i < lines.size() / 2; ++i) b << lines[i] << "\n";
  }
  const fs::path out = dir_.path() / "batch";
  const std::string batch = "batch " + shell_quoted(dir_.path() / "model.json") + " " +
                            shell_quoted(takes) + " -o " + shell_quoted(out) + " --render " +
                            camera() + " --frames 0:200:100 --spp 4 -j 2";
  const Invocation first = glovebake(batch);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_TRUE(contains(first.output, "batch: 2 takes, 2 to render, 0 up to date, 2 workers"))
      << first.output;
  EXPECT_TRUE(contains(first.output, "(3 frames, frames 0:200:100, ")) << first.output;
  EXPECT_TRUE(contains(first.output, "batch: 2 rendered, 0 up to date, 0 failed")) << first.output;
  const Invocation alone = glovebake(render(camera() + " -o " + shell_quoted(dir_.path() / "one") +
                                            " --frames 0:200:100 --spp 4"));
  ASSERT_EQ(alone.exit_code, 0) << alone.output;
  for (const char* frame : {"0000", "0100", "0200"}) {
    SCOPED_TRACE(frame);
    const std::string name = std::string("fist_to_open.") + frame + ".exr";
    ASSERT_TRUE(fs::exists(out / "fist_to_open" / name));
    ASSERT_TRUE(fs::exists(out / "b" / (std::string("b.") + frame + ".exr")));
    // Byte for byte render's frame (on one core per worker here, every core there).
    EXPECT_TRUE(exr_without_date(out / "fist_to_open" / name) ==
                exr_without_date(dir_.path() / "one" / name));
  }
  std::ifstream report_file(out / "batch-report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  ASSERT_EQ(report.at("takes").size(), 2u);
  for (const nlohmann::json& take : report.at("takes")) {
    EXPECT_EQ(take.at("status"), "ok");
    EXPECT_EQ(take.at("frames"), 3);
    EXPECT_EQ(take.at("frame_range"), "0:200:100");
  }
  EXPECT_TRUE(
      contains(report.at("settings").get<std::string>(), "--render --frames 0:200:100 --spp 4"));

  const Invocation again = glovebake(batch);
  EXPECT_TRUE(contains(again.output, "2 takes, 0 to render, 2 up to date")) << again.output;
  fs::remove(out / "b/b.0100.exr");
  const Invocation missing = glovebake(batch);
  EXPECT_TRUE(contains(missing.output, "2 takes, 1 to render, 1 up to date")) << missing.output;
  EXPECT_TRUE(fs::exists(out / "b/b.0100.exr"));
  fs::last_write_time(dir_.path() / "s/camera.json", fs::file_time_type::clock::now());
  const Invocation moved = glovebake(batch);
  EXPECT_TRUE(contains(moved.output, "2 takes, 2 to render, 0 up to date")) << moved.output;
  const Invocation other = glovebake(batch + " --preview");
  EXPECT_TRUE(contains(other.output, "2 takes, 2 to render, 0 up to date")) << other.output;
  EXPECT_TRUE(fs::exists(out / "fist_to_open/fist_to_open.0200.png"));
}

TEST_F(RenderCliTest, BatchRenderOptionsAreUsageErrorsOutOfPlace) {
  const std::string batch = "batch " + shell_quoted(dir_.path() / "model.json") + " " +
                            shell_quoted(dir_.path() / "s/takes") + " -o " +
                            shell_quoted(dir_.path() / "x") + " ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--frames 0:10", "--frames is for --render"},
      {"--spp 4", "--spp is for --render"},
      {"--preview", "--preview is for --render"},
      {"--render", "--render needs --camera camera.json"},
      {"--render " + camera() + " --tolerance-mm 0.5", "--tolerance-mm is for bakes"},
      {"--render " + camera() + " --draco", "--draco is for bakes"},
      {"--render " + camera() + " --frames-per-task 4", "--frames-per-task applies to --farm"},
      {"--frames-per-task 4 --farm tasks", "--frames-per-task is for --render"},
      {"--render " + camera() + " --farm tasks --frames-per-task 0", "a whole number >= 1"},
  };
  for (const auto& [options, message] : cases) {
    SCOPED_TRACE(options);
    const Invocation r = glovebake(batch + options);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_TRUE(contains(r.output, message)) << r.output;
  }
  EXPECT_FALSE(fs::exists(dir_.path() / "x"));
}

// A plate frame: a vertical gradient, 8-bit PNG (sRGB-encoded), `width` × `height`.
void write_plate(const fs::path& file, int width, int height) {
  std::vector<unsigned char> pixels(std::size_t(width) * std::size_t(height) * 3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 3; ++c)
        pixels[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3 + std::size_t(c)] =
            static_cast<unsigned char>((40 + 60 * c + y / 6) % 256);
  auto out = OIIO::ImageOutput::create(file.string());
  ASSERT_TRUE(out &&
              out->open(file.string(), OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::UINT8)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()) && out->close());
}

std::vector<float> channels_of(const fs::path& file, const std::vector<std::string>& names) {
  auto in = OIIO::ImageInput::open(file.string());
  if (!in) return {};
  const OIIO::ImageSpec& spec = in->spec();
  std::vector<float> all(std::size_t(spec.width) * std::size_t(spec.height) *
                         std::size_t(spec.nchannels));
  in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, all.data());
  std::vector<float> out;
  for (std::size_t p = 0; p < all.size(); p += std::size_t(spec.nchannels))
    for (const std::string& name : names) {
      const auto it = std::find(spec.channelnames.begin(), spec.channelnames.end(), name);
      out.push_back(all[p + std::size_t(it - spec.channelnames.begin())]);
    }
  return out;
}

// A moving camera (camera.json's "track"): the sample's camera sliding 30 mm along world x over
// the take's 4 s. Frame 240 (2 s) is seen as by a still camera halfway; its motion vectors carry
// the camera's motion on top of the hand's. The bake animates the glTF camera node.
TEST_F(RenderCliTest, AMovingCameraIsFollowedFrameByFrame) {
  const fs::path dir = dir_.path();
  // The sample camera: world→camera rotation [[0,1,0],[1,0,0],[0,0,-1]] (its own transpose, a
  // half turn about (1, 1, 0)), centre (−22, 0, 380) mm.
  const double h = std::sqrt(0.5);
  std::ofstream(dir / "track.csv") << "# units: mm\ntime,x,y,z,qw,qx,qy,qz\n"
                                   << "0,-22,0,380,0," << h << "," << h << ",0\n"
                                   << "4,8,0,380,0," << h << "," << h << ",0\n";
  nlohmann::json camera;
  {
    std::ifstream in(dir / "s/camera.json");
    camera = nlohmann::json::parse(in);
  }
  nlohmann::json moving = camera, halfway = camera;
  moving.erase("world_to_camera");
  moving["track"] = {{"file", "track.csv"}};
  halfway["world_to_camera"]["translation"] = {0.0, 7.0, 380.0};  // −R · (−7, 0, 380)
  std::ofstream(dir / "moving.json") << moving.dump(1);
  std::ofstream(dir / "halfway.json") << halfway.dump(1);

  const auto frame_with = [&](const std::string& camera_file, const std::string& folder) {
    const Invocation r = glovebake(render("--camera " + shell_quoted(dir / camera_file) + " -o " +
                                          shell_quoted(dir / folder) + " --frames 240 --spp 4"));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return dir / folder / "fist_to_open.0240.exr";
  };
  const fs::path moved = frame_with("moving.json", "moving");
  const fs::path still = frame_with("halfway.json", "halfway");
  const std::vector<float> a = channels_of(moved, {"A", "Z", "forward.u", "forward.v"});
  const std::vector<float> b = channels_of(still, {"A", "Z", "forward.u", "forward.v"});
  ASSERT_EQ(a.size(), b.size());
  std::size_t covered = 0, alpha_differs = 0;
  double depth_error = 0, du = 0, dv = 0;
  for (std::size_t p = 0; p < a.size(); p += 4) {
    alpha_differs += std::abs(a[p] - b[p]) > 1e-3f;
    if (!(a[p] == 1 && b[p] == 1)) continue;
    ++covered;
    depth_error = std::max(depth_error, double(std::abs(a[p + 1] - b[p + 1])));
    // The camera's own flow at this depth: it moves 7.5 mm/s along its own y (down), 1/120 s
    // a frame, so a still point goes up by fy · 0.0625 mm / Z (v is up; the lens's distortion
    // near the centre changes it by under 1 %).
    const double camera_flow_px = 1500.0 * 0.0625 / (1000.0 * a[p + 1]);
    du += a[p + 2] - b[p + 2];
    dv += (a[p + 3] - b[p + 3]) - camera_flow_px;
  }
  ASSERT_GT(covered, 10000u);
  // As the still camera halfway sees it (the poses differ only in rounding) ...
  EXPECT_LE(alpha_differs, covered / 1000) << alpha_differs << " of " << covered;
  EXPECT_LT(depth_error, 1e-5) << "m";
  // ... with the camera's motion added to the hand's in the motion vectors.
  EXPECT_NEAR(du / double(covered), 0.0, 0.005);
  EXPECT_NEAR(dv / double(covered), 0.0, 0.005);

  // Outside the track: a usage error naming the track, before any frame.
  std::ofstream(dir / "short.csv") << "# units: mm\ntime,x,y,z,qw,qx,qy,qz\n"
                                   << "0,-22,0,380,0," << h << "," << h << ",0\n"
                                   << "1,8,0,380,0," << h << "," << h << ",0\n";
  moving["track"] = {{"file", "short.csv"}};
  std::ofstream(dir / "short.json") << moving.dump(1);
  const Invocation outside =
      glovebake(render("--camera " + shell_quoted(dir / "short.json") + " -o " +
                       shell_quoted(dir / "outside") + " --frames 100:140:20"));
  EXPECT_EQ(outside.exit_code, 2) << outside.output;
  EXPECT_TRUE(contains(outside.output,
                       "frame 140 is at take time 1.16667 s, outside the camera "
                       "track " +
                           (dir / "short.csv").string() + " (0 to 1 s"))
      << outside.output;
  EXPECT_TRUE(!fs::exists(dir / "outside") || fs::is_empty(dir / "outside"));

  // The bake: the camera node keyed at every frame, first at the track's start.
  const fs::path gltf = dir / "moving.gltf";
  const Invocation baked =
      glovebake("bake " + shell_quoted(dir / "model.json") + " " +
                shell_quoted(dir / "s/takes/fist_to_open.csv") + " --camera " +
                shell_quoted(dir / "moving.json") + " -o " + shell_quoted(gltf));
  ASSERT_EQ(baked.exit_code, 0) << baked.output;
  nlohmann::json file;
  {
    std::ifstream in(gltf);
    file = nlohmann::json::parse(in);
  }
  int camera_node = -1;
  for (std::size_t n = 0; n < file["nodes"].size(); ++n)
    if (file["nodes"][n].contains("camera")) camera_node = int(n);
  ASSERT_GE(camera_node, 0);
  const nlohmann::json& animation = file["animations"][0];
  std::vector<std::string> paths;
  for (const nlohmann::json& channel : animation["channels"]) {
    if (channel["target"]["node"] != camera_node) continue;
    paths.push_back(channel["target"]["path"]);
    const nlohmann::json& sampler = animation["samplers"][channel["sampler"].get<int>()];
    EXPECT_EQ(file["accessors"][sampler["output"].get<int>()]["count"], 480);
  }
  EXPECT_EQ(paths, (std::vector<std::string>{"translation", "rotation"}));
  // The node at rest is the track's first pose: the centre (−22, 0, 380) mm, z up → glTF y up.
  const nlohmann::json& t = file["nodes"][camera_node]["translation"];
  EXPECT_NEAR(t[0].get<double>(), -0.022, 1e-9);
  EXPECT_NEAR(t[1].get<double>(), 0.380, 1e-9);
  EXPECT_NEAR(t[2].get<double>(), 0.0, 1e-9);
  if (testing::have_validator()) {
    std::string report;
    EXPECT_EQ(testing::run_command("node " + shell_quoted(testing::kExternal / "validate.mjs") +
                                       " " + shell_quoted(gltf),
                                   report),
              0)
        << report;
  }
}

// With a plate the output frames are the plate's: plate frame n is at take time S + n / fps, so
// plate frame 12 at 24 Hz with S = 0.5 s is the take's frame 120 (1 s at 120 Hz): the same
// picture. Its comp preview shows the plate unchanged where the hand is not.
TEST_F(RenderCliTest, PlateFramesAreAtTheirTakeTimeAndPreviewOverThePlate) {
  fs::create_directories(dir_.path() / "plate");
  for (int n : {12, 60}) {
    char name[32];
    std::snprintf(name, sizeof name, "plate.%04d.png", n);
    write_plate(dir_.path() / "plate" / name, 1920, 1080);
  }
  const std::string plate = " --plate " + shell_quoted(dir_.path() / "plate/plate.%04d.png") +
                            " --plate-fps 24 --plate-offset 0.5";
  const Invocation on_plate = glovebake(
      render(camera() + " -o " + shell_quoted(dir_.path() / "p") + plate + " --frames 12 --spp 4"));
  ASSERT_EQ(on_plate.exit_code, 0) << on_plate.output;
  EXPECT_TRUE(contains(on_plate.output, "1920x1080, 4 spp, 24 Hz")) << on_plate.output;
  EXPECT_TRUE(contains(on_plate.output, "comp previews over the plate: fist_to_open.0012.png"))
      << on_plate.output;
  const Invocation plain = glovebake(
      render(camera() + " -o " + shell_quoted(dir_.path() / "k") + " --frames 120 --spp 4"));
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  const std::vector<std::string> passes = {"A", "Z", "CryptoSegment00.R", "forward.u"};
  const std::vector<float> a = channels_of(dir_.path() / "p/fist_to_open.0012.exr", passes);
  const std::vector<float> b = channels_of(dir_.path() / "k/fist_to_open.0120.exr", passes);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a.size(), b.size());
  std::size_t same = 0, hand = 0;
  for (std::size_t i = 0; i + 3 < a.size() && i + 3 < b.size(); i += 4) {
    same += a[i] == b[i] && a[i + 1] == b[i + 1] && a[i + 2] == b[i + 2];
    hand += a[i] > 0;
  }
  EXPECT_EQ(same, a.size() / 4);  // alpha, depth and IDs of every pixel
  EXPECT_GT(hand, 50000u);
  // forward.u goes to the next plate frame's time: at 24 Hz (1/24 s on) not the take's next
  // key; a 120 Hz plate over the same time (frame 60, 0.5 + 60 / 120 = 1 s) gives the key's.
  const Invocation at_key_rate =
      glovebake(render(camera() + " -o " + shell_quoted(dir_.path() / "q") + " --plate " +
                       shell_quoted(dir_.path() / "plate/plate.%04d.png") +
                       " --plate-fps 120 --plate-offset 0.5 --frames 60 --spp 4"));
  ASSERT_EQ(at_key_rate.exit_code, 0) << at_key_rate.output;
  const std::vector<float> c = channels_of(dir_.path() / "q/fist_to_open.0060.exr", passes);
  ASSERT_EQ(c.size(), b.size());
  std::size_t same_motion = 0, plate_motion_differs = 0;
  for (std::size_t i = 0; i + 3 < b.size(); i += 4) {
    same_motion += c[i + 3] == b[i + 3];
    plate_motion_differs += b[i] == 1 && a[i + 3] != b[i + 3];
  }
  EXPECT_EQ(same_motion, b.size() / 4);
  EXPECT_GT(plate_motion_differs, hand / 4);  // the fingers (the forearm, the root, stays)
  const std::vector<float> preview =
      channels_of(dir_.path() / "p/fist_to_open.0012.png", {"R", "G", "B"});
  const std::vector<float> source =
      channels_of(dir_.path() / "plate/plate.0012.png", {"R", "G", "B"});
  ASSERT_EQ(preview.size(), source.size());
  std::size_t empty = 0, untouched = 0, covered = 0, changed = 0;
  for (std::size_t p = 0; p < a.size() / 4; ++p) {
    const bool same_pixel = preview[3 * p] == source[3 * p] &&
                            preview[3 * p + 1] == source[3 * p + 1] &&
                            preview[3 * p + 2] == source[3 * p + 2];
    if (a[4 * p] == 0) ++empty, untouched += same_pixel;
    if (a[4 * p] == 1) ++covered, changed += !same_pixel;
  }
  EXPECT_EQ(untouched, empty);  // the plate, exactly, wherever the hand is not
  EXPECT_GT(covered, 50000u);
  EXPECT_GT(changed, covered * 99 / 100);
}

TEST_F(RenderCliTest, PlateErrorsNameTheFileAndComeBeforeAnyFrame) {
  fs::create_directories(dir_.path() / "plate");
  write_plate(dir_.path() / "plate/plate.0012.png", 1920, 1080);
  write_plate(dir_.path() / "plate/small.0012.png", 640, 360);
  const fs::path out = dir_.path() / "frames";
  const std::string o = " -o " + shell_quoted(out);
  const std::string pattern = shell_quoted(dir_.path() / "plate/plate.%04d.png");
  struct Case {
    std::string options;
    int exit_code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {" --plate " + pattern, 2, "--plate needs --plate-fps HZ"},
      {" --plate-fps 24", 2, "--plate-fps is for --plate"},
      {" --plate " + shell_quoted(dir_.path() / "plate/plate.png") + " --plate-fps 24", 2,
       "expected one frame number conversion"},
      {" --plate " + pattern + " --plate-fps 24 --frames 12:13", 3,
       "plate.0013.png: plate frame 13 is missing"},
      {" --plate " + pattern + " --plate-fps 24 --frames 200", 2,
       "plate frame 200 is at take time 8.33333 s"},
      {" --plate " + shell_quoted(dir_.path() / "plate/small.%04d.png") +
           " --plate-fps 24 --frames 12",
       3, "the plate is 640x360, the camera's image 1920x1080"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.options);
    const Invocation r = glovebake(render(camera() + o + c.options));
    EXPECT_EQ(r.exit_code, c.exit_code) << r.output;
    EXPECT_TRUE(contains(r.output, c.message)) << r.output;
    if (fs::exists(out)) {
      EXPECT_TRUE(fs::is_empty(out));
    }
  }
}

// glovebake sheet: 12 tiles of 480 × 270 in 4 columns over the sensor strip; the tiles show the
// hand where it is (the first and the last frame differ), the grey elsewhere.
TEST_F(RenderCliTest, SheetShowsEvenlySpacedFramesOverTheSensorCurves) {
  const fs::path png = dir_.path() / "sheet.png";
  const Invocation r = glovebake("sheet " + shell_quoted(dir_.path() / "model.json") + " " +
                                 shell_quoted(dir_.path() / "s/takes/fist_to_open.csv") + " -o " +
                                 shell_quoted(png));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "12 of 480 frames of fist_to_open (120 Hz), seen from above"))
      << r.output;
  auto in = OIIO::ImageInput::open(png.string());
  ASSERT_TRUE(in);
  // 12 + 4 (480 + 12) wide; title 40, 3 rows of 270 + 24 + 12, 12, the strip 200, 12.
  EXPECT_EQ(in->spec().width, 1980);
  EXPECT_EQ(in->spec().height, 1182);
  std::vector<unsigned char> pixels(std::size_t(1980) * 1182 * 3);
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, pixels.data()));
  const auto tile = [&](int index) {  // the tile's pixels, row by row
    const int x0 = 12 + (index % 4) * 492, y0 = 40 + (index / 4) * 306;
    std::vector<unsigned char> out;
    for (int y = y0; y < y0 + 270; ++y)
      out.insert(out.end(), pixels.begin() + (std::ptrdiff_t(y) * 1980 + x0) * 3,
                 pixels.begin() + (std::ptrdiff_t(y) * 1980 + x0 + 480) * 3);
    return out;
  };
  const std::vector<unsigned char> first = tile(0), last = tile(11);
  const auto grey = [](const std::vector<unsigned char>& t) {
    std::size_t n = 0;
    for (std::size_t i = 0; i + 2 < t.size(); i += 3)
      n += t[i] == 118 && t[i + 1] == 118 && t[i + 2] == 118;
    return n;
  };
  EXPECT_GT(grey(first), first.size() / 3 / 2);  // sRGB of linear 0.18: 118
  EXPECT_LT(grey(first), first.size() / 3 * 95 / 100);
  EXPECT_NE(first, last);

  for (const std::string bad : {" --count 0", " --spp 0", " -o x.jpg"}) {
    const Invocation e = glovebake("sheet " + shell_quoted(dir_.path() / "model.json") + " " +
                                   shell_quoted(dir_.path() / "s/takes/fist_to_open.csv") +
                                   (bad == " -o x.jpg" ? bad : " -o " + shell_quoted(png) + bad));
    EXPECT_EQ(e.exit_code, 2) << bad << "\n" << e.output;
  }
}

}  // namespace
}  // namespace glovebake
