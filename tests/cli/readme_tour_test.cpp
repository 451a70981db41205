// The README's five-minute tour, run as written: every command of its shell block, in a fresh
// folder where `build/release/cli/glovebake` is the program under test and `tests/data` the
// repository's test data (what a clone has).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/cli/run_glovebake.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;

// The ```sh block under "## A five-minute tour".
std::string tour_block(const std::string& readme) {
  const std::size_t section = readme.find("## A five-minute tour");
  if (section == std::string::npos) return {};
  const std::size_t start = readme.find("```sh\n", section);
  if (start == std::string::npos) return {};
  const std::size_t end = readme.find("```", start + 6);
  return readme.substr(start + 6, end - start - 6);
}

TEST(ReadmeTour, EveryCommandRunsAsWritten) {
  const fs::path source(GLOVEBAKE_SOURCE_DIR);
  const std::string block = tour_block(testing::read_text(source / "README.md"));
  ASSERT_FALSE(block.empty()) << "README.md has no tour block";
  ASSERT_NE(block.find("G=build/release/cli/glovebake"), std::string::npos) << block;

  testing::TempDir dir;
  fs::create_directories(dir / "build/release/cli");
  fs::create_symlink(GLOVEBAKE_PROGRAM, dir / "build/release/cli/glovebake");
  fs::create_directories(dir / "tests");
  fs::create_directory_symlink(source / "tests/data", dir / "tests/data");
  std::ofstream(dir / "tour.sh") << "set -euo pipefail\nset -x\n" << block;

  std::string output;
  const int status =
      testing::run_command("cd " + testing::shell_quoted(dir.path()) + " && bash tour.sh", output);
  EXPECT_EQ(status, 0) << output;
  // What the tour says it makes is there.
  for (const char* made : {"model.json", "hand.glb", "placed.glb", "hand-skin.glb", "small.glb",
                           "baked/batch-report.json", "mid.obj", "Eb015pi.trc",
                           "glovebake_import.py", "travels.json", "plots/errors.png", "hand.html",
                           "frames/fist_to_open.0240.exr", "frames/fist_to_open.0240.png",
                           "my/meshes/palm.ply", "my/model.json", "plan.png", "my/take.glb"}) {
    EXPECT_TRUE(fs::exists(dir / made)) << made << "\n" << output;
  }
}

}  // namespace
}  // namespace glovebake
