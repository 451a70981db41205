// AtomicFile: nothing partial is ever left, also when the process is interrupted mid-write, and
// check_output refuses outputs that are folders, devices, inputs or in a missing folder.

#include "core/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/errors.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

std::string output_error(const fs::path& out, std::span<const fs::path> inputs = {}) {
  try {
    check_output(out, inputs);
  } catch (const OutputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(CheckOutput, RefusesFoldersDevicesInputsAndMissingFolders) {
  TempDir dir;
  fs::create_directories(dir / "folder.glb");
  EXPECT_NE(output_error(dir / "folder.glb").find("is a folder"), std::string::npos);
  EXPECT_NE(output_error("/dev/full").find("not a regular file"), std::string::npos);
  fs::create_symlink("/dev/null", dir / "null.trc");
  EXPECT_NE(output_error(dir / "null.trc").find("not a regular file"), std::string::npos);
  EXPECT_NE(output_error(dir / "missing" / "x.glb").find("missing does not exist"),
            std::string::npos);
  const fs::path input = dir.write("take.csv", "time,a\n0,1\n");
  const fs::path inputs[] = {dir / "other.csv", input};
  EXPECT_NE(output_error(input, inputs).find("is also an input"), std::string::npos);
  // The same file by another name.
  fs::create_directories(dir / "sub");
  EXPECT_NE(output_error(dir / "sub" / ".." / "take.csv", inputs).find("is also an input"),
            std::string::npos);
  EXPECT_EQ(output_error(dir / "new.glb", inputs), "no error");
  EXPECT_EQ(output_error(input), "no error") << "replacing a file that is not an input is fine";
}

// Runs `body` in a child process; returns its wait status.
template <typename Body>
int in_child(Body body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    body();
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

TEST(AtomicFile, AnInterruptRemovesTheTemporaryAndKeepsCommittedFiles) {
  TempDir dir;
  for (int sig : {SIGINT, SIGTERM}) {
    const fs::path done = dir / ("done" + std::to_string(sig) + ".txt");
    const fs::path partial = dir / ("partial" + std::to_string(sig) + ".txt");
    const int status = in_child([&] {
      remove_temporaries_on_interrupt();
      set_interrupt_message("test: 1 of 2 files written");
      AtomicFile first(done);
      first.stream() << "complete\n";
      first.commit();
      AtomicFile second(partial);
      second.stream() << std::string(100000, 'x');
      second.stream().flush();
      if (!fs::exists(second.temp_path())) ::_exit(3);
      ::raise(sig);
      ::_exit(4);  // not reached: the handler ends the process with the signal
    });
    ASSERT_TRUE(WIFSIGNALED(status)) << "exit status " << status;
    EXPECT_EQ(WTERMSIG(status), sig);
    EXPECT_FALSE(fs::exists(partial));
    std::ifstream in(done);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "complete");
  }
  // Nothing but the committed files is left.
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
    ++files;
  }
  EXPECT_EQ(files, 2u);
}

TEST(AtomicFile, AFileSizeLimitIsAnOutputErrorAndLeavesNothing) {
  TempDir dir;
  const fs::path out = dir / "big.bin";
  const int status = in_child([&] {
    remove_temporaries_on_interrupt();  // SIGXFSZ ignored: write() fails with EFBIG instead
    rlimit limit{};
    limit.rlim_cur = limit.rlim_max = 4096;
    ::setrlimit(RLIMIT_FSIZE, &limit);
    try {
      AtomicFile file(out, true);
      file.stream() << std::string(1 << 20, 'x');
      file.commit();
    } catch (const OutputError& e) {
      ::_exit(std::string(e.what()).find("write failed") != std::string::npos ? 42 : 43);
    }
    ::_exit(44);
  });
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 42);
  EXPECT_TRUE(fs::is_empty(dir.path())) << "neither the output nor its temporary";
}

}  // namespace
}  // namespace glovebake
