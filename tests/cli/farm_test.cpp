// batch --farm on a real scheduler: a single-node Slurm (Debian's slurm-wlm and munge) started
// for the test, the sample's takes baked as a job array, a cancelled task reported by the merge
// job and redone by the same command again, the outputs byte for byte those of a local batch.
// Also the task list for other farm managers and the farm options' usage errors.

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

// A single-node Slurm of its own (ports, state and spool in a temporary folder), for one test.
class SlurmCluster {
 public:
  explicit SlurmCluster(const fs::path& dir) : dir_(dir) {}
  ~SlurmCluster() {
    std::error_code ec;
    if (!started_) {
      if (!spool_.empty()) fs::remove_all(spool_, ec);
      return;
    }
    run("timeout 30 scontrol shutdown 2>&1");
    for (int i = 0; i < 50 && run("pgrep -f " + shell_quoted(conf_.string()) + " || true") != "";
         ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ::unsetenv("SLURM_CONF");
    fs::remove_all(spool_, ec);
  }
  // "" when it runs, else why not.
  std::string start() {
    if (::geteuid() != 0) return "not root (slurmd runs as root)";
    if (!testing::have_command("slurmctld") || !testing::have_command("munged"))
      return "slurm-wlm and munge are not installed (scripts/install-deps.sh --test)";
    // A socket left by a munged that died does not answer: ask for a credential instead.
    if (!munge_answers()) {
      run("mkdir -p /run/munge && chown munge:munge /run/munge 2>&1");
      if (!fs::exists("/etc/munge/munge.key")) run("timeout 30 mungekey --create 2>&1");
      const std::string started = run("timeout 30 munged --force </dev/null 2>&1");
      if (!munge_answers()) return "munged did not start: " + started;
    }
    for (const char* sub : {"state", "log"}) fs::create_directories(dir_ / sub);
    // slurmstepd's sockets live in the spool folder, and a socket's path has at most 107 bytes.
    char spool[] = "/tmp/gbslurm-XXXXXX";
    if (::mkdtemp(spool) == nullptr) return "cannot create a spool folder in /tmp";
    spool_ = spool;
    conf_ = dir_ / "slurm.conf";
    // Named localhost at 127.0.0.1, not by the machine's host name: that name need not resolve,
    // and a daemon looking it up waits on the resolver.
    std::ofstream conf(conf_);
    conf << "ClusterName=glovebake-test\nSlurmctldHost=localhost(127.0.0.1)\nSlurmUser=root\n"
         << "AuthType=auth/munge\nProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n"
         << "SchedulerType=sched/backfill\nSelectType=select/cons_tres\n"
         << "SelectTypeParameters=CR_Core\nMpiDefault=none\nJobAcctGatherType=jobacct_gather/none\n"
         << "ReturnToService=2\nSlurmctldPort=16817\nSlurmdPort=16818\n"
         << "StateSaveLocation=" << (dir_ / "state").string() << "\n"
         << "SlurmdSpoolDir=" << spool_.string() << "\n"
         << "SlurmctldPidFile=" << (dir_ / "slurmctld.pid").string() << "\n"
         << "SlurmdPidFile=" << (dir_ / "slurmd.pid").string() << "\n"
         << "SlurmctldLogFile=" << (dir_ / "log/slurmctld.log").string() << "\n"
         << "SlurmdLogFile=" << (dir_ / "log/slurmd.log").string() << "\n"
         << "MinJobAge=600\n"
         << "NodeName=" << kNode << " NodeHostname=localhost NodeAddr=127.0.0.1 CPUs=2 "
         << "RealMemory=2000 State=UNKNOWN\n"
         << "PartitionName=farm Nodes=" << kNode << " Default=YES MaxTime=INFINITE State=UP\n";
    conf.close();
    ::setenv("SLURM_CONF", conf_.c_str(), 1);
    started_ = true;
    // Bounded: a daemon that cannot reach munge or its peer waits in the foreground for ever.
    const std::string conf_arg = " -f " + shell_quoted(conf_) + " </dev/null 2>&1";
    int code = 0;
    const std::string ctld = run("timeout 60 slurmctld" + conf_arg, &code);
    if (code != 0)
      return "slurmctld did not start (exit " + std::to_string(code) + "): " + ctld + logs();
    const std::string slurmd = run("timeout 60 slurmd -N " + std::string(kNode) + conf_arg, &code);
    if (code != 0)
      return "slurmd did not start (exit " + std::to_string(code) + "): " + slurmd + logs();
    for (int i = 0; i < 100; ++i) {
      if (contains(run("timeout 10 sinfo -h -o %T 2>&1"), "idle")) return "";
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return "the node did not come up: " + run("timeout 10 sinfo 2>&1") + logs();
  }
  // The daemons' last lines: why a job did not launch.
  std::string logs() const {
    return run("tail -n 15 " + shell_quoted(dir_ / "log/slurmctld.log") + " " +
               shell_quoted(dir_ / "log/slurmd.log") + " 2>&1");
  }
  // Waits until no job is queued or running; false after two minutes.
  bool drain() const {
    for (int i = 0; i < 600; ++i) {
      if (run("timeout 10 squeue -h 2>&1").empty()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return false;
  }

 private:
  static bool munge_answers() {
    int code = -1;
    run("timeout 10 munge -n </dev/null | timeout 10 unmunge >/dev/null 2>&1", &code);
    return code == 0;
  }
  static constexpr const char* kNode = "gbnode";
  fs::path dir_, conf_, spool_;
  bool started_ = false;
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
}

}  // namespace
}  // namespace glovebake
