// glovebake view end to end: the page it writes, opened in Debian's chromium (headless, over
// the DevTools protocol: tests/external/view_check.mjs with puppeteer-core), compared with the
// .glb as glovebake's glTF reader and the file's own JSON say; and the command's errors.
//
// GLOVEBAKE_VIEWER_SCREENSHOT=PATH makes ViewPage.PlaysEveryTakeOfTheFile copy its screenshot
// there: docs/images/viewer.png is made that way (docs/viewer.md).

#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "capture/hid_log.h"
#include "importers/read_glove_csv.h"
#include "importers/read_gltf_motion.h"
#include "tests/cli/run_glovebake.h"
#include "tests/png_image.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using testing::glovebake;
using testing::Invocation;
using testing::shell_quoted;

bool have_browser() {
  return testing::have_command("chromium") && testing::have_command("node") &&
         fs::exists(testing::kExternal / "node_modules/puppeteer-core/package.json");
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The JSON chunk of a .glb, read here rather than by the code under test.
nlohmann::json glb_json(const fs::path& path) {
  const std::string bytes = read_bytes(path);
  if (bytes.size() < 20 || bytes.compare(0, 4, "glTF") != 0) return {};
  std::uint32_t length = 0;
  for (int i = 3; i >= 0; --i) length = length << 8 | std::uint8_t(bytes[12 + i]);
  return nlohmann::json::parse(bytes.substr(20, length));
}

/// A take as the file says it is: its name, extras.frames, extras.fps and its last key time.
struct FileTake {
  std::string name;
  std::size_t frames = 0;
  double fps = 0.0;
  double duration_s = 0.0;
};

std::vector<FileTake> file_takes(const fs::path& glb) {
  const GltfMotion motion = read_gltf_motion(glb);
  const nlohmann::json json = glb_json(glb);
  std::vector<FileTake> takes;
  for (std::size_t i = 0; i < motion.animations.size(); ++i) {
    FileTake take;
    take.name = motion.animations[i].name;
    take.frames = json["animations"][i]["extras"]["frames"];
    take.fps = json["animations"][i]["extras"]["fps"];
    for (const GltfChannel& channel : motion.animations[i].channels) {
      take.duration_s = std::max(take.duration_s, channel.times_s.back());
    }
    takes.push_back(take);
  }
  return takes;
}

/// The sample calibrated, and two takes baked into one file: made once for the suite.
class ViewPage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    const fs::path& d = dir_->path();
    // Two takes: the sample's fist_to_open and a 5 s long take (long_5s).
    Invocation run = glovebake("sample -o " + shell_quoted(d / "s") + " --long-take 5");
    ASSERT_EQ(run.exit_code, 0) << run.output;
    run = glovebake("calibrate " + shell_quoted(d / "s/hand.json") + " " +
                    shell_quoted(d / "s/examples.json") + " -o " + shell_quoted(d / "model.json"));
    ASSERT_EQ(run.exit_code, 0) << run.output;
    takes_ = new std::vector<fs::path>;
    for (const auto& entry : fs::directory_iterator(d / "s/takes")) {
      if (entry.path().extension() == ".csv") takes_->push_back(entry.path());
    }
    std::sort(takes_->begin(), takes_->end());
    ASSERT_GE(takes_->size(), 2u);
    run = glovebake("bake " + shell_quoted(d / "model.json") + " " + shell_quoted((*takes_)[0]) +
                    " " + shell_quoted((*takes_)[1]) + " -o " + shell_quoted(d / "two.glb"));
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete takes_;
  }
  static fs::path dir() { return dir_->path(); }
  static fs::path glb() { return dir() / "two.glb"; }

  /// view_check.mjs on `page` with `arguments`; its result.json, from a folder of its own.
  static nlohmann::json check(const fs::path& page, const fs::path& out, const std::string& args) {
    fs::create_directories(out);
    std::string output;
    const int status =
        testing::run_command("node " + shell_quoted(testing::kExternal / "view_check.mjs") + " " +
                                 shell_quoted(page) + " " + shell_quoted(out) + " " + args,
                             output);
    EXPECT_EQ(status, 0) << output;
    if (!fs::exists(out / "result.json")) {
      ADD_FAILURE() << "view_check.mjs wrote no result\n" << output;
      return {};
    }
    return nlohmann::json::parse(testing::read_text(out / "result.json"));
  }

  static testing::TempDir* dir_;
  static std::vector<fs::path>* takes_;
};

testing::TempDir* ViewPage::dir_ = nullptr;
std::vector<fs::path>* ViewPage::takes_ = nullptr;

/// What the browser saw, against the file: no console errors, nothing fetched, every take in
/// the picker with the file's frame count and duration.
void expect_takes_shown(const nlohmann::json& seen, const std::vector<FileTake>& file) {
  EXPECT_EQ(seen["error"], nullptr) << seen.dump(1);
  EXPECT_TRUE(seen["ready"].get<bool>()) << seen.dump(1);
  EXPECT_TRUE(seen["console"].empty()) << seen["console"].dump(1);
  EXPECT_TRUE(seen["blocked"].empty()) << seen["blocked"].dump(1);
  ASSERT_EQ(seen["takes"].size(), file.size()) << seen.dump(1);
  for (std::size_t i = 0; i < file.size(); ++i) {
    const nlohmann::json& take = seen["takes"][i];
    EXPECT_EQ(take["name"], file[i].name);
    EXPECT_EQ(take["frames"], file[i].frames);
    EXPECT_EQ(take["last_frame"], std::to_string(file[i].frames - 1));
    EXPECT_NEAR(take["duration"].get<double>(), file[i].duration_s, 1e-6);
    // What a person reads: "480 frames · 120 fps · 3.992 s".
    char duration[32];
    std::snprintf(duration, sizeof duration, "%.3f s", file[i].duration_s);
    const std::string summary = take["summary"];
    EXPECT_EQ(summary.rfind(std::to_string(file[i].frames) + " frames", 0), 0u) << summary;
    EXPECT_NE(summary.find(duration), std::string::npos) << summary << " vs " << duration;
  }
}

using testing::Image;
using testing::read_png;

/// Pixels that differ between two screenshots of the canvas, inside the union of the hand's
/// screen boxes in both (2 px wider for antialiasing) and outside it.
struct PixelChange {
  std::size_t inside = 0, outside = 0, box_pixels = 0;
};

PixelChange changed_pixels(const nlohmann::json& shot_a, const nlohmann::json& shot_b) {
  PixelChange change;
  const Image image_a = read_png(shot_a["png"].get<std::string>());
  const Image image_b = read_png(shot_b["png"].get<std::string>());
  EXPECT_GT(image_a.width, 100);
  EXPECT_EQ(image_a.width, image_b.width);
  EXPECT_EQ(image_a.height, image_b.height);
  EXPECT_EQ(image_a.channels, image_b.channels);
  if (image_a.pixels.size() != image_b.pixels.size() || image_a.channels < 3) return change;
  const nlohmann::json &a = shot_a["box"], &b = shot_b["box"];
  const double x0 = std::min(a["x"].get<double>(), b["x"].get<double>()) - 2;
  const double y0 = std::min(a["y"].get<double>(), b["y"].get<double>()) - 2;
  const double x1 = std::max(a["x"].get<double>() + a["width"].get<double>(),
                             b["x"].get<double>() + b["width"].get<double>()) +
                    2;
  const double y1 = std::max(a["y"].get<double>() + a["height"].get<double>(),
                             b["y"].get<double>() + b["height"].get<double>()) +
                    2;
  EXPECT_GT(x1 - x0, 20) << a << b;
  EXPECT_GT(y1 - y0, 20) << a << b;
  for (int y = 0; y < image_a.height; ++y) {
    for (int x = 0; x < image_a.width; ++x) {
      const bool in_box = x + 0.5 >= x0 && x + 0.5 <= x1 && y + 0.5 >= y0 && y + 0.5 <= y1;
      change.box_pixels += in_box;
      bool differs = false;
      for (int c = 0; c < 3; ++c) {
        const std::size_t k = (std::size_t(y) * image_a.width + x) * image_a.channels + c;
        differs = differs || image_a.pixels[k] != image_b.pixels[k];
      }
      (in_box ? change.inside : change.outside) += differs;
    }
  }
  return change;
}

TEST_F(ViewPage, PlaysEveryTakeOfTheFile) {
  REQUIRE_TOOL(have_browser(), "chromium with node and puppeteer-core (tests/external)");
  const fs::path page = dir() / "two.html";
  const Invocation run = glovebake("view " + shell_quoted(glb()) + " -o " + shell_quoted(page));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("2 takes"), std::string::npos) << run.output;

  const std::vector<FileTake> file = file_takes(glb());
  ASSERT_EQ(file.size(), 2u);
  const std::size_t a = 0, b = file[0].frames / 2;
  const nlohmann::json seen =
      check(page, dir() / "inline", "--frames " + std::to_string(a) + "," + std::to_string(b));
  expect_takes_shown(seen, file);

  // The slider at two frames: the rendered hand changes inside its screen box, nowhere else.
  ASSERT_EQ(seen["shots"].size(), 2u) << seen.dump(1);
  const nlohmann::json& shot_a = seen["shots"][0];
  const nlohmann::json& shot_b = seen["shots"][1];
  EXPECT_EQ(shot_a["label"], "frame 0 / " + std::to_string(file[0].frames - 1));
  EXPECT_EQ(shot_b["label"],
            "frame " + std::to_string(b) + " / " + std::to_string(file[0].frames - 1));
  const PixelChange change = changed_pixels(shot_a, shot_b);
  EXPECT_GT(change.inside, change.box_pixels / 50)
      << "frames " << a << " and " << b << " look alike";
  EXPECT_EQ(change.outside, 0u) << "pixels changed outside the hand's box";
  // Under the view, one lane per sensor of the file's glove stream and one for the spread, the
  // cursor at the slider's frame.
  const GltfMotion motion = read_gltf_motion(glb());
  for (const nlohmann::json* shot : {&shot_a, &shot_b}) {
    const nlohmann::json& curves = (*shot)["curves"];
    ASSERT_TRUE(curves.is_object()) << shot->dump(1);
    ASSERT_EQ(curves["lanes"].size(), 19u) << curves.dump();
    EXPECT_EQ(curves["lanes"][0], "thumb_roll");
    EXPECT_EQ(curves["lanes"][18], "spread (mm)");
    const double frame = (*shot)["frame"].get<double>();
    const double expected = curves["plot_x"].get<double>() + (frame + 0.5) /
                                                                 double(file[0].frames) *
                                                                 curves["plot_width"].get<double>();
    EXPECT_NEAR(curves["cursor_x"].get<double>(), expected, 1e-6);
    EXPECT_EQ(curves["frame"], (*shot)["frame"]);
  }
  EXPECT_GT(shot_b["curves"]["cursor_x"].get<double>(),
            shot_a["curves"]["cursor_x"].get<double>() + 50.0);
  // Hover names a segment of the file.
  std::set<std::string> names;
  for (const GltfNodeInfo& node : motion.nodes) names.insert(node.name);
  EXPECT_TRUE(names.count(seen["hover"].get<std::string>())) << seen["hover"];
  EXPECT_EQ(seen["tooltip"], seen["hover"]);

  if (const char* copy = std::getenv("GLOVEBAKE_VIEWER_SCREENSHOT")) {
    fs::copy_file(seen["screenshot"].get<std::string>(), copy,
                  fs::copy_options::overwrite_existing);
  }
}

// A file above the inline limit (here: --no-inline) is read from beside the page: opened from
// disk the page asks for it and takes it from its file picker; served over http it fetches it.
TEST_F(ViewPage, ReadsTheGlbBesideThePage) {
  REQUIRE_TOOL(have_browser(), "chromium with node and puppeteer-core (tests/external)");
  const fs::path page = dir() / "linked.html";
  const Invocation run =
      glovebake("view " + shell_quoted(glb()) + " -o " + shell_quoted(page) + " --no-inline");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("reads two.glb"), std::string::npos) << run.output;
  EXPECT_LT(fs::file_size(page), fs::file_size(dir() / "two.glb") + 4'000'000);
  EXPECT_EQ(read_bytes(page).find("Z2xURg"), std::string::npos) << "the .glb is inside";  // "glTF"

  const std::vector<FileTake> file = file_takes(glb());
  expect_takes_shown(check(page, dir() / "picked", "--pick " + shell_quoted(glb())), file);
  expect_takes_shown(check(page, dir() / "served", "--serve"), file);
}

// The file's camera (bake --camera) is in the camera picker and shows the hand.
TEST_F(ViewPage, OffersTheFilesCamera) {
  REQUIRE_TOOL(have_browser(), "chromium with node and puppeteer-core (tests/external)");
  const fs::path& d = dir();
  // docs/formats.md's example: 700 mm in front of the rig's origin, looking along +Z.
  std::ofstream(d / "camera.json")
      << R"({"format": "glovebake-camera/1", "width": 1920, "height": 1080,
             "fx": 1500.0, "fy": 1500.0, "cx": 960.0, "cy": 540.0,
             "world_to_camera": {"rotation": [[1,0,0],[0,1,0],[0,0,1]],
                                 "translation": [0,0,700], "unit": "mm"}})";
  Invocation run = glovebake(
      "bake " + shell_quoted(d / "model.json") + " " + shell_quoted((*takes_)[0]) + " --camera " +
      shell_quoted(d / "camera.json") + " -o " + shell_quoted(d / "cam.glb"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  run = glovebake("view " + shell_quoted(d / "cam.glb") + " -o " + shell_quoted(d / "cam.html"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json seen = check(d / "cam.html", d / "camera", "");
  expect_takes_shown(seen, file_takes(d / "cam.glb"));
  EXPECT_EQ(seen["cameras"], nlohmann::json({"orbit", "camera"})) << seen.dump(1);
  ASSERT_EQ(seen["camera_shots"].size(), 1u) << seen.dump(1);
  const nlohmann::json& box = seen["camera_shots"][0]["box"];
  const double width = seen["canvas"]["width"], height = seen["canvas"]["height"];
  // The hand is in view: its box overlaps the canvas and is of a hand's size there.
  EXPECT_LT(box["x"].get<double>(), width) << box;
  EXPECT_GT(box["x"].get<double>() + box["width"].get<double>(), 0.0) << box;
  EXPECT_LT(box["y"].get<double>(), height) << box;
  EXPECT_GT(box["y"].get<double>() + box["height"].get<double>(), 0.0) << box;
  EXPECT_GT(box["width"].get<double>(), 10.0) << box;
}

// Big files stay usable: a one-hour take (432 000 frames at 120 Hz, ~200 MB) is over the inline
// limit, so the page reads it from beside itself; it opens with every frame, and the slider
// goes to its middle and its last frame and shows each (no decimated pose: the last frame is
// the file's last key).
TEST_F(ViewPage, OpensAndScrubsAOneHourTake) {
  REQUIRE_TOOL(have_browser(), "chromium with node and puppeteer-core (tests/external)");
  const fs::path& d = dir();
  Invocation run = glovebake("sample -o " + shell_quoted(d / "hour") + " --long-take 3600");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const fs::path take = d / "hour/takes/long_3600s.csv";
  run = glovebake("bake " + shell_quoted(d / "model.json") + " " + shell_quoted(take) + " -o " +
                  shell_quoted(d / "hour.glb"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  ASSERT_GT(fs::file_size(d / "hour.glb"), 50'000'000u);
  run = glovebake("view " + shell_quoted(d / "hour.glb") + " -o " + shell_quoted(d / "hour.html"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("over the 50 MB inline limit"), std::string::npos) << run.output;
  EXPECT_LT(fs::file_size(d / "hour.html"), 5'000'000u);

  const std::vector<FileTake> file = file_takes(d / "hour.glb");
  ASSERT_EQ(file.size(), 1u);
  EXPECT_EQ(file[0].frames, 432000u);
  const std::size_t last = file[0].frames - 1;
  const nlohmann::json seen = check(d / "hour.html", d / "hour_check",
                                    "--pick " + shell_quoted(d / "hour.glb") + " --frames " +
                                        std::to_string(last / 2) + "," + std::to_string(last));
  expect_takes_shown(seen, file);
  ASSERT_EQ(seen["shots"].size(), 2u) << seen.dump(1);
  EXPECT_EQ(seen["shots"][1]["label"],
            "frame " + std::to_string(last) + " / " + std::to_string(last));
  const PixelChange change = changed_pixels(seen["shots"][0], seen["shots"][1]);
  EXPECT_GT(change.inside, 0u);
  EXPECT_EQ(change.outside, 0u);
  fs::remove_all(d / "hour");
  fs::remove(d / "hour.glb");
}

TEST_F(ViewPage, ErrorsNameTheFile) {
  const fs::path& d = dir();
  // Not glTF: exit 3, the file and the place.
  std::ofstream(d / "text.glb") << "hello, this is not a glb\n";
  Invocation run =
      glovebake("view " + shell_quoted(d / "text.glb") + " -o " + shell_quoted(d / "x.html"));
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("text.glb:byte 0: not a binary glTF"), std::string::npos) << run.output;
  // A .glb cut short.
  const std::string bytes = read_bytes(glb());
  std::ofstream(d / "cut.glb", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  run = glovebake("view " + shell_quoted(d / "cut.glb") + " -o " + shell_quoted(d / "x.html"));
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("cut.glb:byte 8:"), std::string::npos) << run.output;
  // Missing.
  run = glovebake("view " + shell_quoted(d / "none.glb") + " -o " + shell_quoted(d / "x.html"));
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("none.glb: no such file"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(d / "x.html"));
  // Usage: no output, a format view does not write, two inputs.
  EXPECT_EQ(glovebake("view " + shell_quoted(glb())).exit_code, 2);
  EXPECT_EQ(glovebake("view " + shell_quoted(glb()) + " -o " + shell_quoted(d / "x.txt")).exit_code,
            2);
  EXPECT_EQ(glovebake("view " + shell_quoted(glb()) + " " + shell_quoted(glb()) + " -o " +
                      shell_quoted(d / "x.html"))
                .exit_code,
            2);
  // Output that cannot be written: exit 4 before any work.
  run = glovebake("view " + shell_quoted(glb()) + " -o " + shell_quoted(d / "no/such/x.html"));
  EXPECT_EQ(run.exit_code, 4) << run.output;
}

// A file baked with --draco: the page decodes its meshes with three's Draco decoder, from the
// page itself (nothing fetched), and shows the hand where the same take without Draco is.
TEST_F(ViewPage, PlaysADracoFile) {
  REQUIRE_TOOL(have_browser(), "chromium with node and puppeteer-core (tests/external)");
  const fs::path& d = dir();
  for (const char* name : {"plain", "draco"}) {
    const std::string draco = std::string(name) == "draco" ? " --draco" : "";
    Invocation run =
        glovebake("bake " + shell_quoted(d / "model.json") + " " + shell_quoted((*takes_)[0]) +
                  draco + " -o " + shell_quoted(d / (std::string(name) + ".glb")));
    ASSERT_EQ(run.exit_code, 0) << run.output;
    run = glovebake("view " + shell_quoted(d / (std::string(name) + ".glb")) + " -o " +
                    shell_quoted(d / (std::string(name) + ".html")));
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
  EXPECT_NE(glb_json(d / "draco.glb").dump().find("KHR_draco_mesh_compression"), std::string::npos);
  const std::vector<FileTake> file = file_takes(d / "draco.glb");
  ASSERT_EQ(file.size(), 1u);
  const std::string frames = "--frames 0," + std::to_string(file[0].frames / 2);
  const nlohmann::json draco = check(d / "draco.html", d / "draco_check", frames);
  const nlohmann::json plain = check(d / "plain.html", d / "plain_check", frames);
  expect_takes_shown(draco, file);
  ASSERT_EQ(draco["shots"].size(), 2u) << draco.dump(1);
  ASSERT_EQ(plain["shots"].size(), 2u) << plain.dump(1);
  const PixelChange change = changed_pixels(draco["shots"][0], draco["shots"][1]);
  EXPECT_GT(change.inside, change.box_pixels / 50);
  EXPECT_EQ(change.outside, 0u);
  // The hand's screen box as without Draco (its 14-bit positions move it by under a pixel).
  for (std::size_t i = 0; i < 2; ++i) {
    for (const char* key : {"x", "y", "width", "height"}) {
      SCOPED_TRACE(std::string(key) + " of shot " + std::to_string(i));
      EXPECT_NEAR(draco["shots"][i]["box"][key].get<double>(),
                  plain["shots"][i]["box"][key].get<double>(), 1.5);
    }
  }
}

// --- capture --live: the same page, served, posing the hand from a capture as it happens.

/// A raw report log of `take` as profiles/generic.json's glove would have sent it (report 1, an
/// 8-bit counter, 18 little-endian u16 values), played `repeats` times in a row.
void write_generic_log(const fs::path& take_csv, int repeats, const fs::path& log) {
  const GloveTake take = read_glove_csv(take_csv);
  HidLogHeader header;
  header.device.path = "/dev/hidraw-test";
  header.profile = "generic";
  std::string bytes = encode_hid_log_header(header);
  const double period = take.times_s.back() + (take.times_s[1] - take.times_s[0]);
  std::size_t counter = 0;
  for (int r = 0; r < repeats; ++r) {
    for (std::size_t f = 0; f < take.frame_count(); ++f) {
      std::vector<std::uint8_t> report = {1, static_cast<std::uint8_t>(counter++ & 0xFF)};
      for (std::size_t s = 0; s < take.sensors.size(); ++s) {
        const auto v = static_cast<std::uint16_t>(std::lround(take.at(f, s)));
        report.push_back(static_cast<std::uint8_t>(v & 0xFF));
        report.push_back(static_cast<std::uint8_t>(v >> 8));
      }
      const double t = r * period + take.times_s[f];
      append_hid_log_record(bytes, static_cast<std::uint64_t>(t * 1e9), report);
    }
  }
  std::ofstream(log, std::ios::binary) << bytes;
}

TEST_F(ViewPage, LivePreviewFollowsTheCapture) {
  REQUIRE_TOOL(have_browser(), "chromium with node and puppeteer-core (tests/external)");
  const fs::path log = dir() / "live.hidlog";
  write_generic_log((*takes_)[1], 6, log);  // the 5 s take six times: 30 s at its pace
  const fs::path output = dir() / "live-capture.txt";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int out = ::open(output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, STDOUT_FILENO);
    ::dup2(out, STDERR_FILENO);
    const std::string model = (dir() / "model.json").string();
    ::execl(GLOVEBAKE_PROGRAM, GLOVEBAKE_PROGRAM, "capture", "--replay", log.c_str(), "--profile",
            "generic", "--live", "0", "--model", model.c_str(), "--duration", "600s",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::string url;
  for (int i = 0; i < 6000 && url.empty(); ++i) {  // up to a minute for the server to start
    const std::string text = testing::read_text(output);
    const auto at = text.find("live preview at http://");
    if (at != std::string::npos) url = text.substr(at + 16, text.find(' ', at + 16) - at - 16);
    if (url.empty()) ::usleep(10000);
  }
  ASSERT_FALSE(url.empty()) << testing::read_text(output);

  const fs::path out = dir() / "live";
  fs::create_directories(out);
  std::string check_output;
  const int status =
      testing::run_command("node " + shell_quoted(testing::kExternal / "live_check.mjs") + " " +
                               shell_quoted(url) + " " + shell_quoted(out),
                           check_output);
  ::kill(pid, SIGINT);  // Ctrl-C: the capture command ends cleanly and prints its summary
  int exit_status = 0;
  ::waitpid(pid, &exit_status, 0);
  const std::string printed = testing::read_text(output);
  EXPECT_TRUE(WIFEXITED(exit_status) && WEXITSTATUS(exit_status) == 0) << printed;
  ASSERT_EQ(status, 0) << check_output;
  const nlohmann::json seen = nlohmann::json::parse(testing::read_text(out / "result.json"));
  EXPECT_EQ(seen["error"], nullptr) << seen.dump(1) << printed;
  EXPECT_TRUE(seen["ready"].get<bool>()) << seen.dump(1);
  EXPECT_TRUE(seen["console"].empty()) << seen["console"].dump(1);
  // Frames arrived (a busy page skips to the newest, so not necessarily every one).
  EXPECT_GT(seen["live"]["received"].get<int>(), 10) << seen.dump(1);
  // The browser's side of the latency (a frame's arrival to the image with it drawn), under
  // SwiftShader: information, not asserted (docs/viewer.md).
  if (seen["live"].contains("drawn_ms"))
    RecordProperty("browser_drawn_median_ms", seen["live"]["drawn_ms"]["median"].dump());
  EXPECT_NE(seen["summary"].get<std::string>().find("live replay: live"), std::string::npos)
      << seen["summary"];
  // Two moments of the capture a second apart: the hand moved inside its box, nowhere else.
  ASSERT_EQ(seen["shots"].size(), 2u) << seen.dump(1) << printed;
  EXPECT_GE(seen["shots"][1]["frame"].get<int>(), seen["shots"][0]["frame"].get<int>() + 120);
  const PixelChange change = changed_pixels(seen["shots"][0], seen["shots"][1]);
  EXPECT_GT(change.inside, change.box_pixels / 50) << "the hand did not move";
  EXPECT_EQ(change.outside, 0u) << "pixels changed outside the hand's box";
  // The sensors of the last seconds under the view, one lane each.
  ASSERT_TRUE(seen["curves"].is_object()) << seen.dump(1);
  EXPECT_EQ(seen["curves"]["lanes"].size(), 18u);
  // Another origin's page could not read the stream: refused, closed, never opened.
  EXPECT_FALSE(seen["cross_origin"]["opened"].get<bool>()) << seen["cross_origin"];
  EXPECT_EQ(seen["cross_origin"]["state"], 2) << seen["cross_origin"];  // EventSource.CLOSED
  EXPECT_NE(printed.find("live preview: "), std::string::npos) << printed;
  EXPECT_NE(printed.find("requests refused"), std::string::npos) << printed;
}

}  // namespace
}  // namespace glovebake
