// check_input_file: what every reader says before it opens a path that is not a file.

#include "core/input_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <string>

#include "core/errors.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

std::string input_error(const fs::path& path) {
  try {
    check_input_file(path);
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), path.string());
    return e.detail();
  }
  return "no error";
}

TEST(InputFile, ARegularFileOrALinkToOnePasses) {
  TempDir dir;
  const fs::path file = dir.write("take.csv", "time\n");
  EXPECT_NO_THROW(check_input_file(file));
  fs::create_symlink(file, dir / "link.csv");
  EXPECT_NO_THROW(check_input_file(dir / "link.csv"));
}

TEST(InputFile, AFolderAMissingFileAndADeviceAreNamed) {
  TempDir dir;
  EXPECT_EQ(input_error(dir.path()), "is a directory");
  fs::create_directory(dir / "takes.csv");
  EXPECT_EQ(input_error(dir / "takes.csv"), "is a directory");
  fs::create_directory_symlink(dir / "takes.csv", dir / "link.csv");
  EXPECT_EQ(input_error(dir / "link.csv"), "is a directory");
  EXPECT_EQ(input_error(dir / "absent.csv"), "no such file");
  EXPECT_EQ(input_error(dir.write("file", "x") / "below.csv"), "no such file");  // not a folder
  EXPECT_EQ(input_error("/dev/null"), "not a regular file");
  ASSERT_EQ(::mkfifo((dir / "fifo.csv").c_str(), 0600), 0);
  EXPECT_EQ(input_error(dir / "fifo.csv"), "not a regular file");
}

}  // namespace
}  // namespace glovebake
