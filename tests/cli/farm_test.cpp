// batch --farm on a real scheduler: a single-node Slurm (Debian's slurm-wlm and munge) started
// for the test, the sample's takes baked as a job array, a cancelled task reported by the merge
// job and redone by the same command again, the outputs byte for byte those of a local batch;
// sbatch's refusal in the error; a render as an array of frame ranges. Also the task list for
// other farm managers (bakes and renders), a pinned --program, and the farm options' usage
// errors.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "tests/cli/run_glovebake.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using testing::glovebake;
using testing::Invocation;
using testing::shell_quoted;

using testing::contains;

std::string run(const std::string& command, int* exit_code = nullptr) {
  std::string output;
  const int code = testing::run_command(command, output);
  if (exit_code) *exit_code = code;
  return output;
}

// Four takes (copies of the sample's, under their own names) and the model.
class FarmTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const Invocation sample = testing::calibrated_sample(dir_.path());
    ASSERT_EQ(sample.exit_code, 0) << sample.output;
    fs::create_directories(dir_.path() / "takes");
    const std::vector<fs::path> sources = {dir_.path() / "s/takes/fist_to_open.csv"};
    for (const char* name : {"a", "b", "c", "d"}) {
      fs::copy_file(sources[0], dir_.path() / "takes" / (std::string(name) + ".csv"));
    }
    // Make the takes differ: every second row of b, the first half of c.
    std::ifstream in(sources[0]);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    std::ofstream b(dir_.path() / "takes/b.csv"), c(dir_.path() / "takes/c.csv");
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const bool header = i == 0 || lines[i].rfind("#", 0) == 0;
      if (header || i % 2 == 0) b << lines[i] << "\n";
      if (header || i < lines.size() / 2) c << lines[i] << "\n";
    }
  }
  std::string model() const { return shell_quoted(dir_.path() / "model.json"); }
  std::string takes() const { return shell_quoted(dir_.path() / "takes"); }
  testing::TempDir dir_;
};

TEST_F(FarmTest, TaskListHasOneSelfContainedCommandPerTake) {
  const fs::path out = dir_.path() / "tasks";
  const Invocation planned = glovebake("batch " + model() + " " + takes() + " -o " +
                                       shell_quoted(out) + " --farm tasks --tolerance-mm 0.5");
  ASSERT_EQ(planned.exit_code, 0) << planned.output;
  EXPECT_TRUE(contains(planned.output, "batch: 4 takes, 4 to bake on the farm, 0 up to date"))
      << planned.output;
  EXPECT_TRUE(contains(planned.output, "merge their reports with:")) << planned.output;
  std::ifstream list(out / "farm/tasks.jsonl");
  std::vector<nlohmann::json> tasks;
  for (std::string line; std::getline(list, line);) tasks.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(tasks.size(), 4u);
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    SCOPED_TRACE(i);
    const nlohmann::json& t = tasks[i];
    EXPECT_EQ(t.at("index"), i);
    const auto argv = t.at("argv").get<std::vector<std::string>>();
    ASSERT_GE(argv.size(), 10u);
    EXPECT_TRUE(fs::path(argv[0]).is_absolute()) << argv[0];
    EXPECT_EQ(argv[1], "batch");
    EXPECT_EQ(argv[3], (dir_.path() / "takes" / (std::string(1, char('a' + i)) + ".csv")).string());
    EXPECT_EQ(argv[8], "--report");
    EXPECT_EQ(argv[9], (out / "farm/parts" / ("task-" + std::to_string(i) + ".json")).string());
    EXPECT_NE(std::find(argv.begin(), argv.end(), "--tolerance-mm"), argv.end());
    EXPECT_GE(t.at("memory_mib").get<int>(), 256);
    EXPECT_GE(t.at("time_s").get<double>(), 60.0);
  }
  // Run one task as a farm node would, then merge: that take is baked, the others missing.
  std::string command;
  for (const std::string& a : tasks[1].at("argv").get<std::vector<std::string>>())
    command += shell_quoted(a) + " ";
  int code = -1;
  const std::string ran = run(command, &code);
  ASSERT_EQ(code, 0) << ran;
  const Invocation merged = glovebake("batch " + model() + " " + takes() + " -o " +
                                      shell_quoted(out) + " --farm merge --tolerance-mm 0.5");
  EXPECT_EQ(merged.exit_code, 3) << merged.output;
  EXPECT_TRUE(contains(merged.output, "merged 4 tasks: 1 baked, 0 up to date, 3 failed"))
      << merged.output;
  EXPECT_TRUE(contains(merged.output, "batch: missing " + (dir_.path() / "takes/a.csv").string()))
      << merged.output;
  std::ifstream report_file(out / "batch-report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  EXPECT_EQ(report.at("takes").at(1).at("status"), "ok");
  EXPECT_EQ(report.at("takes").at(0).at("status"), "missing");
  EXPECT_EQ(report.at("program").get<std::string>().rfind("glovebake ", 0), 0u);
  // Planned again: the baked take is up to date.
  const Invocation again = glovebake("batch " + model() + " " + takes() + " -o " +
                                     shell_quoted(out) + " --farm tasks --tolerance-mm 0.5");
  EXPECT_TRUE(contains(again.output, "4 takes, 3 to bake on the farm, 1 up to date"))
      << again.output;
}

// The tasks' JSON lines.
std::vector<nlohmann::json> task_lines(const fs::path& out) {
  std::ifstream list(out / "farm/tasks.jsonl");
  std::vector<nlohmann::json> tasks;
  for (std::string line; std::getline(list, line);) tasks.push_back(nlohmann::json::parse(line));
  return tasks;
}

// What a farm node does with a task line: runs its argv; the exit code.
int run_task(const nlohmann::json& task, std::string& output) {
  std::string command;
  for (const std::string& a : task.at("argv").get<std::vector<std::string>>())
    command += shell_quoted(a) + " ";
  int code = -1;
  output = run(command, &code);
  return code;
}

// A render of the four takes' frames 0, 100 and 200 (--frames 0:200:100) in `farm`, each frame
// present and byte for byte `local`'s but the header's date.
void expect_same_frames(const fs::path& farm, const fs::path& local) {
  for (const char* take : {"a", "b", "c", "d"})
    for (const char* frame : {"0000", "0100", "0200"}) {
      const std::string name = std::string(take) + "/" + take + "." + frame + ".exr";
      SCOPED_TRACE(name);
      ASSERT_TRUE(fs::exists(farm / name));
      EXPECT_TRUE(testing::exr_without_date(farm / name) ==
                  testing::exr_without_date(local / name));
    }
}

// A render on the farm: a task per range of frames, each the resumable batch of its take and
// frames; merged, the frames those of a local batch --render, byte for byte but the date.
TEST_F(FarmTest, RenderTasksCoverEachTakesFramesInRanges) {
  const std::string render = " --render --camera " + shell_quoted(dir_.path() / "s/camera.json") +
                             " --spp 4 --frames 0:200:100";
  const fs::path out = dir_.path() / "farm", local = dir_.path() / "local";
  const std::string farm = "batch " + model() + " " + takes() + " -o " + shell_quoted(out) +
                           render + " --frames-per-task 2";
  const Invocation planned = glovebake(farm + " --farm tasks");
  ASSERT_EQ(planned.exit_code, 0) << planned.output;
  EXPECT_TRUE(contains(planned.output, "batch: 4 takes, 8 tasks, 8 to render on the farm"))
      << planned.output;
  const std::vector<nlohmann::json> tasks = task_lines(out);
  ASSERT_EQ(tasks.size(), 8u);
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    SCOPED_TRACE(i);
    const auto argv = tasks[i].at("argv").get<std::vector<std::string>>();
    const std::string take = std::string(1, char('a' + i / 2));
    EXPECT_EQ(argv[3], (dir_.path() / "takes" / (take + ".csv")).string());
    ASSERT_GE(argv.size(), 2u);
    EXPECT_EQ(argv[argv.size() - 2], "--frames");
    EXPECT_EQ(argv.back(), i % 2 == 0 ? "0:100:100" : "200:200:100");
    EXPECT_EQ(tasks[i].at("outputs").at(0), (out / take).string());
    EXPECT_EQ(tasks[i].at("inputs").back(), (dir_.path() / "s/camera.json").string());
    std::string ran;
    ASSERT_EQ(run_task(tasks[i], ran), 0) << ran;
  }
  const Invocation merged = glovebake(farm + " --farm merge");
  ASSERT_EQ(merged.exit_code, 0) << merged.output;
  EXPECT_TRUE(contains(merged.output, "merged 8 tasks: 8 baked")) << merged.output;
  std::ifstream report_file(out / "batch-report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  ASSERT_EQ(report.at("takes").size(), 8u);
  EXPECT_EQ(report.at("takes").at(1).at("frame_range"), "200:200:100");
  EXPECT_EQ(report.at("takes").at(1).at("frames"), 1);

  const Invocation baked = glovebake("batch " + model() + " " + takes() + " -o " +
                                     shell_quoted(local) + render + " -j 2");
  ASSERT_EQ(baked.exit_code, 0) << baked.output;
  expect_same_frames(out, local);
  // Planned again: every range is up to date; a lost frame makes its range's task pending.
  fs::remove(out / "c/c.0200.exr");
  const Invocation again = glovebake(farm + " --farm tasks");
  EXPECT_TRUE(contains(again.output, "8 tasks, 1 to render on the farm, 7 up to date"))
      << again.output;
  ASSERT_EQ(task_lines(out).size(), 1u);
  EXPECT_EQ(task_lines(out)[0].at("index"), 5);

  // Without --frames the ranges come from each take's frame count (a: 480 frames at 120 Hz).
  const fs::path whole = dir_.path() / "whole";
  const Invocation counted = glovebake(
      "batch " + model() + " " + shell_quoted(dir_.path() / "takes/a.csv") + " -o " +
      shell_quoted(whole) + " --render --camera " + shell_quoted(dir_.path() / "s/camera.json") +
      " --frames-per-task 200 --farm tasks --mem-mib 512 --time 5");
  ASSERT_EQ(counted.exit_code, 0) << counted.output;
  std::vector<std::string> ranges;
  for (const nlohmann::json& t : task_lines(whole))
    ranges.push_back(t.at("argv").back().get<std::string>());
  EXPECT_EQ(ranges, (std::vector<std::string>{"0:199:1", "200:399:1", "400:479:1"}));
}

// --program: the tasks run a pinned command (here env in front of this glovebake, as a
// container's runtime would be), and the plan says which version it is.
TEST_F(FarmTest, ProgramPinsTheCommandEveryTaskRuns) {
  const fs::path out = dir_.path() / "pinned";
  const std::string program = "/usr/bin/env " + std::string(GLOVEBAKE_PROGRAM);
  const Invocation planned =
      glovebake("batch " + model() + " " + takes() + " -o " + shell_quoted(out) +
                " --farm tasks --program " + shell_quoted(program) + " --mem-mib 512 --time 5");
  ASSERT_EQ(planned.exit_code, 0) << planned.output;
  EXPECT_TRUE(contains(planned.output, "batch: the tasks run '/usr/bin/env' '" +
                                           std::string(GLOVEBAKE_PROGRAM) + "' (glovebake "))
      << planned.output;
  const std::vector<nlohmann::json> tasks = task_lines(out);
  ASSERT_EQ(tasks.size(), 4u);
  const auto argv = tasks[0].at("argv").get<std::vector<std::string>>();
  EXPECT_EQ(argv[0], "/usr/bin/env");
  EXPECT_EQ(argv[1], GLOVEBAKE_PROGRAM);
  EXPECT_EQ(argv[2], "batch");
  std::string ran;
  EXPECT_EQ(run_task(tasks[0], ran), 0) << ran;
  EXPECT_TRUE(fs::exists(out / "a.glb"));

  for (const std::string bad : {"glovebake", "'/usr/bin/env", ""}) {
    SCOPED_TRACE(bad);
    const Invocation r = glovebake("batch " + model() + " " + takes() + " -o " + shell_quoted(out) +
                                   " --farm tasks --program " + shell_quoted(bad));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_TRUE(contains(r.output, "--program expects a command whose first word is an absolute"))
        << r.output;
  }
  // A program that does not run here is a warning (the nodes may have it), not an error.
  const Invocation elsewhere = glovebake(
      "batch " + model() + " " + takes() + " -o " + shell_quoted(dir_.path() / "elsewhere") +
      " --farm tasks --mem-mib 512 --time 5 --program " +
      shell_quoted("/opt/not-here/bin/apptainer exec /images/glovebake.sif glovebake"));
  EXPECT_EQ(elsewhere.exit_code, 0) << elsewhere.output;
  EXPECT_TRUE(contains(elsewhere.output, "warning: the tasks' program does not run here"))
      << elsewhere.output;
}

TEST_F(FarmTest, PathMapRewritesTheTasksPathsAndRefusesAnAbsoluteMeshPath) {
  const std::string here = dir_.path().string();
  const fs::path out = dir_.path() / "mapped";
  const Invocation planned =
      glovebake("batch " + model() + " " + takes() + " -o " + shell_quoted(out) +
                " --farm tasks --path-map " + shell_quoted(here + "=/mnt/studio"));
  ASSERT_EQ(planned.exit_code, 0) << planned.output;
  std::ifstream list(out / "farm/tasks.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(list, line));
  const nlohmann::json task = nlohmann::json::parse(line);
  const auto argv = task.at("argv").get<std::vector<std::string>>();
  EXPECT_EQ(argv[2], "/mnt/studio/model.json");
  EXPECT_EQ(argv[3], "/mnt/studio/takes/a.csv");
  for (const std::string& a : argv) EXPECT_EQ(a.find(here), std::string::npos) << a;
  EXPECT_EQ(task.at("inputs").at(0), "/mnt/studio/model.json");

  // A model that names a mesh by an absolute path: every node would read that path as it is.
  nlohmann::json stored;
  {
    std::ifstream in(dir_.path() / "model.json");
    stored = nlohmann::json::parse(in);
  }
  const fs::path mesh = dir_.path() / stored["hand"]["segments"][3]["mesh"].get<std::string>();
  stored["hand"]["segments"][3]["mesh"] = fs::absolute(mesh).lexically_normal().string();
  const fs::path absolute_model = dir_.path() / "absolute.json";
  std::ofstream(absolute_model) << stored.dump(1);
  const fs::path refused_out = dir_.path() / "refused";
  const Invocation refused = glovebake(
      "batch " + shell_quoted(absolute_model) + " " + takes() + " -o " + shell_quoted(refused_out) +
      " --farm tasks --path-map " + shell_quoted(here + "=/mnt/studio"));
  EXPECT_EQ(refused.exit_code, 3) << refused.output;
  EXPECT_TRUE(contains(refused.output,
                       absolute_model.string() + ":/hand/segments/3/mesh: an absolute mesh path"))
      << refused.output;
  EXPECT_FALSE(fs::exists(refused_out / "farm/tasks.jsonl"));
  // Without a map the same model plans: the nodes see the storage where this machine does.
  const Invocation unmapped = glovebake("batch " + shell_quoted(absolute_model) + " " + takes() +
                                        " -o " + shell_quoted(refused_out) + " --farm tasks");
  EXPECT_EQ(unmapped.exit_code, 0) << unmapped.output;
}

TEST_F(FarmTest, FarmOptionsAreUsageErrorsOutOfPlace) {
  const std::string batch =
      "batch " + model() + " " + takes() + " -o " + shell_quoted(dir_.path() / "x") + " ";
  for (const std::string bad :
       {"--wait", "--farm tasks --wait", "--farm nope", "--partition p", "--farm merge --cpus 2",
        "--farm tasks --cpus 0", "--farm tasks --time 1:xx", "--farm tasks --path-map a=b",
        "--farm tasks --mem-mib 0.5", "--farm slurm --report r.json"}) {
    SCOPED_TRACE(bad);
    const Invocation r = glovebake(batch + bad);
    EXPECT_EQ(r.exit_code, 2) << r.output;
  }
  EXPECT_FALSE(fs::exists(dir_.path() / "x"));
}

// A single-node Slurm of its own (scripts/slurm-single-node.sh: ports, state and spool in a
// temporary folder), for one test.
class SlurmCluster {
 public:
  explicit SlurmCluster(const fs::path& dir) : dir_(dir) {}
  ~SlurmCluster() {
    script("stop");
    ::unsetenv("SLURM_CONF");
  }
  // "" when it runs, else why not.
  std::string start() {
    int code = -1;
    const std::string why = script("start", &code);
    if (code != 0) return why;
    ::setenv("SLURM_CONF", (dir_ / "slurm.conf").c_str(), 1);
    return "";
  }
  // The daemons' last lines: why a job did not launch.
  std::string logs() const { return script("logs"); }
  // Waits until no job is queued or running; false after two minutes.
  bool drain() const {
    for (int i = 0; i < 600; ++i) {
      if (run("timeout 10 squeue -h 2>&1").empty()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return false;
  }

 private:
  std::string script(const std::string& command, int* code = nullptr) const {
    const fs::path script = fs::path(GLOVEBAKE_SOURCE_DIR) / "scripts/slurm-single-node.sh";
    return run(shell_quoted(script) + " " + command + " " + shell_quoted(dir_) + " 2", code);
  }
  fs::path dir_;
};

std::string bytes_of(const fs::path& file) { return testing::read_text(file); }

TEST_F(FarmTest, SlurmBakesEqualALocalBatchAndRedoesACancelledTask) {
  SlurmCluster slurm(dir_.path() / "slurm");
  const std::string why = slurm.start();
  if (!why.empty()) GTEST_SKIP() << "no single-node Slurm here: " << why;

  const fs::path local = dir_.path() / "local", farm = dir_.path() / "farm";
  const Invocation baked = glovebake("batch " + model() + " " + takes() + " -o " +
                                     shell_quoted(local) + " -j 2 --tolerance-mm 0.5");
  ASSERT_EQ(baked.exit_code, 0) << baked.output;

  // Submitted while the partition holds every job, so task 2 is cancelled before it starts.
  run("timeout 30 scontrol update PartitionName=farm State=DOWN 2>&1");
  const std::string batch = "batch " + model() + " " + takes() + " -o " + shell_quoted(farm) +
                            " --farm slurm --tolerance-mm 0.5";
  const Invocation submitted = glovebake(batch);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.output;
  std::smatch job;
  const std::regex array_job("submitted bake array job ([0-9]+) \\(4 tasks\\)");
  ASSERT_TRUE(std::regex_search(submitted.output, job, array_job)) << submitted.output;
  EXPECT_TRUE(contains(submitted.output, "submitted merge job ")) << submitted.output;
  run("timeout 30 scancel " + job[1].str() + "_2 2>&1");
  run("timeout 30 scontrol update PartitionName=farm State=UP 2>&1");
  ASSERT_TRUE(slurm.drain()) << run("timeout 10 squeue 2>&1") << slurm.logs();

  std::ifstream report_file(farm / "batch-report.json");
  ASSERT_TRUE(report_file) << testing::read_text(farm / "farm/logs/merge.log");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  ASSERT_EQ(report.at("takes").size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(report.at("takes").at(i).at("status"), i == 2 ? "cancelled" : "ok");
  }
  const std::string merge_log = testing::read_text(farm / "farm/logs/merge.log");
  EXPECT_TRUE(contains(merge_log, "batch: cancelled " + (dir_.path() / "takes/c.csv").string()))
      << merge_log;
  EXPECT_FALSE(fs::exists(farm / "c.glb"));

  // The same command again, waiting: only the cancelled take is submitted.
  // Bounded, so a job that never ends fails the test with the daemons' logs instead of hanging.
  const Invocation again = glovebake(batch + " --wait", std::chrono::minutes(5));
  ASSERT_EQ(again.exit_code, 0) << again.output << slurm.logs();
  EXPECT_TRUE(contains(again.output, "4 takes, 1 to bake on the farm, 3 up to date"))
      << again.output;
  EXPECT_TRUE(contains(again.output, "submitted bake array job ")) << again.output;
  EXPECT_TRUE(contains(again.output, "batch: 1 baked, 3 up to date, 0 failed")) << again.output;
  for (const char* name : {"a.glb", "b.glb", "c.glb", "d.glb"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(fs::exists(farm / name));
    EXPECT_TRUE(bytes_of(farm / name) == bytes_of(local / name));  // byte for byte
  }

  // What sbatch says when it refuses is in the error.
  const Invocation refused = glovebake(batch + " --force --partition nosuch");
  EXPECT_EQ(refused.exit_code, 4) << refused.output;
  EXPECT_TRUE(contains(refused.output, "sbatch refused the task array (exit 1): sbatch: error: "))
      << refused.output;
  EXPECT_TRUE(contains(refused.output, "partition")) << refused.output;

  // A render as an array of frame ranges: the frames those of a local batch --render.
  const std::string render = " --render --camera " + shell_quoted(dir_.path() / "s/camera.json") +
                             " --spp 4 --frames 0:200:100";
  const fs::path frames = dir_.path() / "frames", local_frames = dir_.path() / "local_frames";
  const Invocation rendered =
      glovebake("batch " + model() + " " + takes() + " -o " + shell_quoted(frames) + render +
                    " --frames-per-task 2 --farm slurm --wait",
                std::chrono::minutes(5));
  ASSERT_EQ(rendered.exit_code, 0) << rendered.output << slurm.logs();
  EXPECT_TRUE(contains(rendered.output, "submitted render array job ")) << rendered.output;
  EXPECT_TRUE(contains(rendered.output, "(8 tasks)")) << rendered.output;
  EXPECT_TRUE(contains(rendered.output, "batch: 8 rendered, 0 up to date, 0 failed"))
      << rendered.output;
  const Invocation local_render = glovebake("batch " + model() + " " + takes() + " -o " +
                                            shell_quoted(local_frames) + render + " -j 2");
  ASSERT_EQ(local_render.exit_code, 0) << local_render.output;
  expect_same_frames(frames, local_frames);
}

}  // namespace
}  // namespace glovebake
