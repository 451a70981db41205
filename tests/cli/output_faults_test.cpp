// Faults on output, as a user meets them: an output that is a folder, a device, one of the
// inputs or in a missing folder; a full disk, a read-only folder, a file-size limit; SIGINT
// during a batch. Each is a clear error (exit 4) or a clean stop, never a partial file, and
// the inputs stay untouched.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "tests/cli/run_glovebake.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using testing::glovebake;
using testing::Invocation;
using testing::shell_quoted;
using testing::TempDir;

std::string bytes_of(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Files in `dir` whose name holds ".tmp-": what an interrupted or failed write must not leave.
std::size_t temporaries(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    n += e.path().filename().string().find(".tmp-") != std::string::npos;
  return n;
}

class OutputFaultsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const Invocation sample = glovebake("sample -o " + s("hand").string());
    ASSERT_EQ(sample.exit_code, 0) << sample.output;
    const Invocation model =
        glovebake("calibrate " + s("hand/hand.json").string() + " " +
                  s("hand/examples.json").string() + " -o " + s("model.json").string());
    ASSERT_EQ(model.exit_code, 0) << model.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path s(const std::string& name) { return dir_->path() / name; }
  static std::string take() { return s("hand/takes/fist_to_open.csv").string(); }
  static std::string bake_to(const fs::path& out) {
    return "bake " + s("model.json").string() + " " + take() + " -o " + shell_quoted(out);
  }

  static TempDir* dir_;
  TempDir out_;
};
TempDir* OutputFaultsTest::dir_ = nullptr;

TEST_F(OutputFaultsTest, OutputThatIsAFolderOrADeviceOrInAMissingFolder) {
  fs::create_directories(out_ / "hand.glb");
  Invocation folder = glovebake(bake_to(out_ / "hand.glb"));
  EXPECT_EQ(folder.exit_code, 4) << folder.output;
  EXPECT_NE(folder.output.find("hand.glb: is a folder, not a file"), std::string::npos)
      << folder.output;

  Invocation missing = glovebake(bake_to(out_ / "no" / "hand.glb"));
  EXPECT_EQ(missing.exit_code, 4) << missing.output;
  EXPECT_NE(missing.output.find("the folder " + (out_ / "no").string() + " does not exist"),
            std::string::npos)
      << missing.output;

  // A device stays a device: /dev/full through a link with the right extension.
  fs::create_symlink("/dev/full", out_ / "full.glb");
  Invocation device = glovebake(bake_to(out_ / "full.glb"));
  EXPECT_EQ(device.exit_code, 4) << device.output;
  EXPECT_NE(device.output.find("not a regular file"), std::string::npos) << device.output;
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  EXPECT_EQ(temporaries(out_.path()), 0u);
}

TEST_F(OutputFaultsTest, AnOutputThatIsAnInputIsRefusedAndTheInputKept) {
  const fs::path copy = out_ / "take.csv";
  fs::copy_file(take(), copy);
  const std::string before = bytes_of(copy);
  Invocation predict = glovebake("predict " + s("model.json").string() + " " + copy.string() +
                                 " -o " + copy.string());
  EXPECT_EQ(predict.exit_code, 4) << predict.output;
  EXPECT_NE(predict.output.find("is also an input of this command"), std::string::npos)
      << predict.output;
  EXPECT_EQ(bytes_of(copy), before);

  const fs::path hand = out_ / "hand.json";
  fs::copy_file(s("hand/hand.json"), hand);
  Invocation calibrate =
      glovebake("calibrate " + hand.string() + " " + s("hand/examples.json").string() + " -o " +
                (out_ / "." / "hand.json").string());
  EXPECT_EQ(calibrate.exit_code, 4) << calibrate.output;
  EXPECT_NE(calibrate.output.find("is also an input"), std::string::npos) << calibrate.output;

  const fs::path trc = out_ / "ref.trc";
  fs::copy_file(s("hand/reference.trc"), trc);
  Invocation convert = glovebake("convert " + trc.string() + " -o " + trc.string());
  EXPECT_EQ(convert.exit_code, 4) << convert.output;
  EXPECT_EQ(bytes_of(trc), bytes_of(s("hand/reference.trc")));
}

TEST_F(OutputFaultsTest, AFileSizeLimitFailsTheWriteAndLeavesNoFile) {
  // dash's ulimit -f counts 512-byte blocks: 64 KiB, far less than the baked file.
  const fs::path out = out_ / "hand.glb";
  Invocation run;
  run.exit_code = testing::run_command(
      "ulimit -f 128; exec " + std::string(GLOVEBAKE_PROGRAM) + " " + bake_to(out), run.output);
  EXPECT_EQ(run.exit_code, 4) << run.output;
  EXPECT_NE(run.output.find("hand.glb: writing the glTF stream failed"), std::string::npos)
      << run.output;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(temporaries(out_.path()), 0u);
}

// A small tmpfs of our own (root only): a real full disk and a real read-only folder.
class Mount {
 public:
  Mount(const fs::path& at, const std::string& options, unsigned long flags = 0) : at_(at) {
    fs::create_directories(at_);
    mounted_ = ::mount("tmpfs", at_.c_str(), "tmpfs", flags, options.c_str()) == 0;
  }
  ~Mount() {
    if (mounted_) ::umount(at_.c_str());
  }
  bool mounted() const { return mounted_; }

 private:
  fs::path at_;
  bool mounted_ = false;
};

TEST_F(OutputFaultsTest, AFullDiskAndAReadOnlyFolderAreOutputErrors) {
  const Mount full(out_ / "full", "size=64k");
  if (!full.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  Invocation disk = glovebake(bake_to(out_ / "full" / "hand.glb"));
  EXPECT_EQ(disk.exit_code, 4) << disk.output;
  EXPECT_NE(disk.output.find("hand.glb: writing the glTF stream failed"), std::string::npos)
      << disk.output;
  EXPECT_TRUE(fs::is_empty(out_ / "full")) << "neither the file nor its temporary";

  const Mount read_only(out_ / "ro", "size=64k", MS_RDONLY);
  ASSERT_TRUE(read_only.mounted());
  Invocation ro = glovebake(bake_to(out_ / "ro" / "hand.glb"));
  EXPECT_EQ(ro.exit_code, 4) << ro.output;
  EXPECT_NE(ro.output.find("Read-only file system"), std::string::npos) << ro.output;
}

TEST_F(OutputFaultsTest, SigintStopsABatchCleanlyAndTheBatchResumes) {
  // Four copies of a two-minute take, reduced (about a second each), one worker.
  const Invocation longer = glovebake("sample -o " + (out_ / "long").string() + " --long-take 120");
  ASSERT_EQ(longer.exit_code, 0) << longer.output;
  fs::create_directories(out_ / "takes");
  for (const char* name : {"a", "b", "c", "d"})
    fs::copy_file(out_ / "long/takes/long_120s.csv", out_ / "takes" / (std::string(name) + ".csv"));
  const std::string batch = std::string(GLOVEBAKE_PROGRAM) + " batch " + s("model.json").string() +
                            " " + (out_ / "takes").string() + " -o " + (out_ / "baked").string() +
                            " -j 1 --tolerance-mm 0.5";
  const fs::path log = out_ / "batch.log";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", ("exec " + batch + " > " + log.string() + " 2>&1").c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait until the report lists the first finished take, then interrupt.
  const fs::path report = out_ / "baked" / "batch-report.json";
  bool one_done = false;
  for (int i = 0; i < 3000 && !one_done; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::ifstream in(report);
    std::stringstream text;
    text << in.rdbuf();
    one_done = text.str().find("\"status\": \"ok\"") != std::string::npos;
  }
  ASSERT_TRUE(one_done) << bytes_of(log);
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const std::string printed = bytes_of(log);
  ASSERT_TRUE(WIFSIGNALED(status)) << printed;
  EXPECT_EQ(WTERMSIG(status), SIGINT);
  EXPECT_NE(printed.find("glovebake: interrupted: batch: "), std::string::npos) << printed;
  EXPECT_NE(printed.find("takes finished"), std::string::npos) << printed;
  EXPECT_EQ(temporaries(out_.path()), 0u) << "no partial output, report included";
  const nlohmann::json parsed = nlohmann::json::parse(bytes_of(report));  // whole, not torn
  std::size_t ok = 0;
  for (const auto& e : parsed.at("takes")) ok += e.at("status") == "ok";
  EXPECT_GE(ok, 1u);

  Invocation again;
  again.exit_code = testing::run_command(batch, again.output);
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find(std::to_string(ok) + " up to date"), std::string::npos)
      << again.output;
  for (const char* name : {"a", "b", "c", "d"})
    EXPECT_TRUE(fs::exists(out_ / "baked" / (std::string(name) + ".glb"))) << name;
}

}  // namespace
}  // namespace glovebake
