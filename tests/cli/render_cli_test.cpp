// glovebake render end to end on the sample: frames named and numbered as documented, the EXR
// as oiiotool (OpenImageIO's own tool) lists it, and every usage and input error before any
// frame is written.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/cli/run_glovebake.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using testing::contains;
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

}  // namespace
}  // namespace glovebake
