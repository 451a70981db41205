#include "bake/farm.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/shell_words.h"

extern char** environ;

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string mapped(const std::string& path, const FarmSettings& settings) {
  for (const auto& [from, to] : settings.path_map) {
    if (path.rfind(from, 0) == 0) return to + path.substr(from.size());
  }
  return path;
}

std::vector<char*> c_argv(const std::vector<std::string>& argv) {
  std::vector<char*> out;
  for (const std::string& a : argv) out.push_back(const_cast<char*>(a.c_str()));
  out.push_back(nullptr);
  return out;
}

// What a child process did: its exit code (128 + signal; -1: it could not be started, `error`
// says why), its standard output, and its resource use.
struct Ran {
  int exit_code = -1;
  int error = 0;
  std::string output;
  rusage usage{};
};

// Runs `argv` (looked up on PATH) and waits for it, its standard output captured; its errors are
// shown, dropped, or captured with the output.
enum class Errors { shown, dropped, captured };
Ran run_process(const std::vector<std::string>& argv, Errors errors = Errors::shown) {
  Ran ran;
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) {
    ran.error = errno;
    return ran;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  if (errors == Errors::captured)
    posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDERR_FILENO);
  if (errors == Errors::dropped)
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  pid_t pid = 0;
  std::vector<char*> args = c_argv(argv);
  ran.error = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  if (ran.error != 0) {
    ::close(pipe_fds[0]);
    return ran;
  }
  char buffer[4096];
  for (ssize_t n; (n = ::read(pipe_fds[0], buffer, sizeof buffer)) > 0;)
    ran.output.append(buffer, std::size_t(n));
  ::close(pipe_fds[0]);
  int status = 0;
  while (::wait4(pid, &status, 0, &ran.usage) < 0 && errno == EINTR) {
  }
  ran.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return ran;
}

// The command of one take's batch: the same resumable batch a user runs, of that take alone,
// into `out_dir` with its report at `report` (paths as this machine sees them).
std::vector<std::string> task_argv(const FarmRequest& request, const std::string& take,
                                   const fs::path& out_dir, const fs::path& report) {
  std::vector<std::string> argv = {request.program,
                                   "batch",
                                   request.batch.model_path,
                                   take,
                                   "-o",
                                   out_dir.string(),
                                   "-j",
                                   "1",
                                   "--report",
                                   report.string()};
  if (request.batch.force) argv.push_back("--force");
  argv.insert(argv.end(), request.task_options.begin(), request.task_options.end());
  return argv;
}

// Slurm's time limit: whole minutes, at least one.
std::string slurm_minutes(double seconds) {
  return std::to_string(std::max<long long>(1, std::llround(std::ceil(seconds / 60.0))));
}

void write_script(const fs::path& path, const std::string& text) {
  AtomicFile file(path);
  file.stream() << text;
  file.commit();
  ::chmod(path.c_str(), 0755);
}

std::string trimmed(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' '))
    text.pop_back();
  return text;
}

// The scheduler's word on a task that left no part: "CANCELLED", "TIMEOUT", … or "".
std::string slurm_state(const fs::path& jobs_file, std::size_t task) {
  std::error_code ec;
  if (!fs::exists(jobs_file, ec)) return {};
  std::string array;
  try {
    std::ifstream in(jobs_file);
    array = json::parse(in).at("array").get<std::string>();
  } catch (const std::exception&) {
    return {};
  }
  if (array.empty()) return {};
  const Ran shown = run_process(
      {"scontrol", "-o", "show", "job", array + "_" + std::to_string(task)}, Errors::dropped);
  if (shown.exit_code != 0) return {};
  const std::size_t at = shown.output.find("JobState=");
  if (at == std::string::npos) return {};
  return shown.output.substr(at + 9, shown.output.find(' ', at) - at - 9);
}

bool log_says_cancelled(const fs::path& log) {
  std::ifstream in(log);
  for (std::string line; std::getline(in, line);) {
    if (line.find("CANCELLED") != std::string::npos) return true;
  }
  return false;
}

}  // namespace

fs::path FarmPaths::part(std::size_t task) const {
  return dir / "parts" / ("task-" + std::to_string(task) + ".json");
}
fs::path FarmPaths::log(std::size_t task) const {
  return dir / "logs" / ("task-" + std::to_string(task) + ".log");
}
fs::path FarmPaths::jobs() const { return dir / "slurm-jobs.json"; }

FarmPaths farm_paths(const fs::path& out_dir) { return {out_dir / "farm"}; }

FarmPlan plan_farm(const FarmRequest& request, const HandModel& model) {
  const BatchRequest& batch = request.batch;
  const FarmSettings& settings = request.settings;
  FarmPlan plan;
  plan.paths = farm_paths(batch.out_dir);
  const auto absolute = [&](const std::string& path, const std::string& what) {
    const std::string seen = mapped(path, settings);
    if (!fs::path(seen).is_absolute()) {
      throw InputError(path, "farm",
                       what + " must be an absolute path for tasks on other machines");
    }
    return seen;
  };
  absolute(request.program, "the program");
  absolute(batch.model_path, "the model");
  absolute(batch.out_dir.string(), "the output folder");
  if (!settings.path_map.empty()) {
    // A node elsewhere resolves mesh paths relative to the model it reads (mapped), but reads
    // an absolute one as it is: the map cannot reach inside the model.
    for (std::size_t s = 0; s < model.rig.segments.size(); ++s) {
      const Segment& segment = model.rig.segments[s];
      if (!segment.mesh_path_absolute_in_file) continue;
      throw InputError(batch.model_path, "/hand/segments/" + std::to_string(s) + "/mesh",
                       "an absolute mesh path ('" + segment.mesh_path +
                           "') is read as it is on every node, which --path-map cannot "
                           "rewrite: calibrate again (paths relative to the model) or with "
                           "--embed-meshes");
    }
  }

  const std::vector<BatchEntry> entries = batch_entries(batch);
  for (std::size_t i = 0; i < batch.takes.size(); ++i) {
    FarmTask task;
    task.index = i;
    task.take = batch.takes[i];
    absolute(task.take, "a take");
    for (const std::string& a : task_argv(request, task.take, batch.out_dir, plan.paths.part(i)))
      task.argv.push_back(mapped(a, settings));
    task.inputs = {mapped(batch.model_path, settings), mapped(task.take, settings)};
    task.outputs = {mapped(entries[i].output, settings),
                    mapped(plan.paths.part(i).string(), settings)};
    plan.tasks.push_back(std::move(task));

    // Up to date as the task's own part says (it names paths as the farm saw them).
    BatchRequest one = batch;
    one.takes = {batch.takes[i]};
    one.report = plan.paths.part(i);
    const auto recorded = [&settings](const std::string& path) { return mapped(path, settings); };
    if (!up_to_date_takes(one, {}, recorded)[0]) plan.pending.push_back(i);
  }
  plan.merge_argv = {mapped(request.program, settings),
                     "batch",
                     mapped(batch.model_path, settings),
                     mapped(request.takes_argument, settings),
                     "-o",
                     mapped(batch.out_dir.string(), settings),
                     "--farm",
                     "merge"};
  for (const std::string& a : request.task_options) plan.merge_argv.push_back(mapped(a, settings));
  return plan;
}

TaskMeasure measure_task(const FarmRequest& request, const FarmTask& task) {
  const fs::path scratch =
      fs::temp_directory_path() / ("glovebake-farm-measure-" + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(scratch, ec);
  fs::create_directories(scratch, ec);
  if (ec) throw OutputError(scratch, "cannot create a scratch folder: " + ec.message());
  const std::vector<std::string> argv =
      task_argv(request, task.take, scratch, scratch / "part.json");
  const auto start = std::chrono::steady_clock::now();
  const Ran ran = run_process(argv, Errors::captured);
  if (ran.exit_code < 0) {
    fs::remove_all(scratch, ec);
    throw OutputError(argv[0], "cannot run the first task here to measure it: " +
                                   std::string(std::strerror(ran.error)));
  }
  TaskMeasure measure;
  measure.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  measure.peak_mib = static_cast<std::size_t>((ran.usage.ru_maxrss + 1023) / 1024);  // KiB → MiB
  measure.exit_code = ran.exit_code;
  measure.output = ran.output;
  fs::remove_all(scratch, ec);
  return measure;
}

FarmSettings task_resources(const FarmRequest& request, const FarmPlan& plan,
                            const TaskMeasure& measured) {
  FarmSettings resources = request.settings;
  if (resources.memory_mib == 0) {
    const std::size_t twice = 2 * measured.peak_mib;
    resources.memory_mib = std::max<std::size_t>(256, (twice + 63) / 64 * 64);
  }
  if (resources.time_limit_s <= 0.0) {
    std::error_code ec;
    std::uintmax_t largest = 1, measured_bytes = 1;
    for (const FarmTask& task : plan.tasks) {
      const std::uintmax_t size = fs::file_size(task.take, ec);
      if (!ec) largest = std::max(largest, size);
    }
    if (!plan.pending.empty()) {
      measured_bytes =
          std::max<std::uintmax_t>(1, fs::file_size(plan.tasks[plan.pending[0]].take, ec));
    }
    const double per_byte = measured.wall_s / double(measured_bytes);
    resources.time_limit_s = std::max(60.0, 4.0 * per_byte * double(largest));
  }
  return resources;
}

fs::path write_task_list(const FarmPlan& plan, const FarmSettings& resources) {
  const fs::path path = plan.paths.dir / "tasks.jsonl";
  std::error_code ec;
  fs::create_directories(plan.paths.dir, ec);
  AtomicFile file(path);
  for (std::size_t i : plan.pending) {
    const FarmTask& task = plan.tasks[i];
    const json line = {{"index", task.index},
                       {"argv", task.argv},
                       {"inputs", task.inputs},
                       {"outputs", task.outputs},
                       {"log", mapped(plan.paths.log(i).string(), resources)},
                       {"cpus", resources.cpus},
                       {"memory_mib", resources.memory_mib},
                       {"time_s", std::ceil(resources.time_limit_s)}};
    file.stream() << line.dump() << "\n";
  }
  file.commit();
  return path;
}

SlurmSubmission submit_slurm(const FarmPlan& plan, const FarmSettings& resources, bool wait) {
  std::error_code ec;
  fs::create_directories(plan.paths.dir / "logs", ec);
  fs::create_directories(plan.paths.dir / "parts", ec);
  if (ec) throw OutputError(plan.paths.dir, "cannot create the farm folder: " + ec.message());
  const std::string logs = mapped((plan.paths.dir / "logs").string(), resources);
  std::ostringstream header;
  header << "#SBATCH --cpus-per-task=" << resources.cpus << "\n"
         << "#SBATCH --mem=" << resources.memory_mib << "M\n"
         << "#SBATCH --time=" << slurm_minutes(resources.time_limit_s) << "\n";
  if (!resources.partition.empty()) header << "#SBATCH --partition=" << resources.partition << "\n";

  std::ostringstream array;
  array << "#!/bin/bash\n"
        << "# Written by glovebake batch --farm slurm (docs/farm.md): one array task per take,\n"
        << "# numbered as the batch orders its takes; each is the resumable batch of its take.\n"
        << "#SBATCH --job-name=glovebake-bake\n"
        << "#SBATCH --output=" << logs << "/task-%a.log\n"
        << header.str() << "case \"$SLURM_ARRAY_TASK_ID\" in\n";
  for (const FarmTask& task : plan.tasks)
    array << "  " << task.index << ") exec " << shell_command(task.argv) << " ;;\n";
  array << "  *) echo \"glovebake farm: no task $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\nesac\n";
  const fs::path array_script = plan.paths.dir / "bake-array.sh";
  write_script(array_script, array.str());

  std::ostringstream merge;
  merge << "#!/bin/bash\n"
        << "# Written by glovebake batch --farm slurm: merges the tasks' report parts into the\n"
        << "# batch's report once every task has ended (docs/farm.md).\n"
        << "#SBATCH --job-name=glovebake-merge\n"
        << "#SBATCH --output=" << logs << "/merge.log\n"
        << "#SBATCH --cpus-per-task=1\n#SBATCH --mem=256M\n#SBATCH --time=10\n";
  if (!resources.partition.empty()) merge << "#SBATCH --partition=" << resources.partition << "\n";
  merge << "exec " << shell_command(plan.merge_argv) << "\n";
  const fs::path merge_script = plan.paths.dir / "merge.sh";
  write_script(merge_script, merge.str());

  SlurmSubmission submission;
  const auto sbatch = [&](std::vector<std::string> argv, const fs::path& script) {
    argv.insert(argv.begin(), {"sbatch", "--parsable"});
    argv.push_back(mapped(script.string(), resources));
    const Ran ran = run_process(argv);
    if (ran.exit_code < 0)
      throw OutputError("sbatch", "cannot run sbatch (is Slurm installed and on PATH?)");
    const std::string output = trimmed(ran.output);
    return std::pair{ran.exit_code, output.substr(0, output.find(';'))};
  };
  if (!plan.pending.empty()) {
    std::string list;
    for (std::size_t i : plan.pending) list += (list.empty() ? "" : ",") + std::to_string(i);
    const auto [code, id] = sbatch({"--array=" + list}, array_script);
    if (code != 0 || id.empty()) {
      throw OutputError(array_script,
                        "sbatch refused the bake array (exit " + std::to_string(code) + ")");
    }
    submission.array_job = id;
  }
  {
    AtomicFile jobs(plan.paths.jobs());
    json tasks = json::array();
    for (std::size_t i : plan.pending) tasks.push_back(i);
    jobs.stream() << json{{"array", submission.array_job}, {"tasks", tasks}}.dump(1) << "\n";
    jobs.commit();
  }
  std::vector<std::string> merge_options;
  if (!submission.array_job.empty())
    merge_options.push_back("--dependency=afterany:" + submission.array_job);
  if (wait) merge_options.push_back("--wait");
  const auto [code, id] = sbatch(merge_options, merge_script);
  if (id.empty()) {
    throw OutputError(merge_script,
                      "sbatch refused the merge job (exit " + std::to_string(code) + ")");
  }
  submission.merge_job = id;
  submission.merge_exit_code = code;
  return submission;
}

namespace {

// The tasks the last Slurm submission ran (slurm-jobs.json), and when it was made.
struct Submission {
  bool known = false;
  std::set<std::size_t> tasks;
  fs::file_time_type time;
};

Submission last_submission(const FarmPaths& paths) {
  Submission last;
  std::error_code ec;
  if (!fs::exists(paths.jobs(), ec)) return last;
  try {
    std::ifstream in(paths.jobs());
    const json jobs = json::parse(in);  // (a range-for over parse(in).at() would dangle)
    for (const json& t : jobs.at("tasks")) last.tasks.insert(t.get<std::size_t>());
    last.time = fs::last_write_time(paths.jobs());
    last.known = true;
  } catch (const std::exception&) {
    last = {};
  }
  return last;
}

}  // namespace

BatchResult merge_farm_reports(const FarmRequest& request) {
  const BatchRequest& batch = request.batch;
  const FarmPaths paths = farm_paths(batch.out_dir);
  const Submission submission = last_submission(paths);
  BatchResult result;
  const std::vector<BatchEntry> entries = batch_entries(batch);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    BatchEntry entry = entries[i];
    const fs::path part = paths.part(i);
    const fs::path log = paths.log(i);
    std::error_code ec;
    // A part older than the last submission: not written by it. Up to date when that
    // submission left the task out, else the task did not finish (its old part does not count).
    const bool old_part =
        submission.known && fs::exists(part, ec) && fs::last_write_time(part, ec) < submission.time;
    const bool unfinished = old_part && submission.tasks.count(i) > 0;
    if (fs::exists(part, ec) && !unfinished) {
      try {
        const BatchReport report = read_batch_report(part);
        if (report.takes.size() == 1 && report.takes[0].take == entry.take &&
            report.settings == batch.signature) {
          entry = report.takes[0];
          if (entry.status == "failed") entry.error += " (log: " + log.string() + ")";
          if (entry.status == "ok" && old_part) entry.status = "up to date";  // as batch says
        } else {
          entry.status = "missing";
          entry.error = part.string() + " is another batch's part (another take or settings)";
        }
      } catch (const InputError& e) {
        entry.status = "missing";
        entry.error = e.what();
      }
    } else {
      const std::string state = slurm_state(paths.jobs(), i);
      // Under afterany the merge runs once every submitted task has ended: one that has no log
      // ended without starting, which only a cancel does (Slurm keeps no record of it).
      const bool logged = fs::exists(log, ec) &&
                          (!submission.known || fs::last_write_time(log, ec) >= submission.time);
      const bool never_started = submission.tasks.count(i) > 0 && !logged;
      if ((logged && log_says_cancelled(log)) || state == "CANCELLED") {
        entry.status = "cancelled";
        entry.error =
            "the task was cancelled before it wrote its report part (log: " + log.string() + ")";
      } else if (never_started) {
        entry.status = "cancelled";
        entry.error = "the task was cancelled before it started (no log)";
      } else {
        entry.status = "missing";
        entry.error = "no report part: the task did not run or did not finish" +
                      (state.empty() ? std::string() : " (Slurm: " + state + ")") +
                      (fs::exists(log, ec) ? " (log: " + log.string() + ")" : std::string());
      }
    }
    result.baked += entry.status == "ok";
    result.up_to_date += entry.status == "up to date";
    result.failed += entry.status != "ok" && entry.status != "up to date";
    result.entries.push_back(std::move(entry));
  }
  result.report = batch.out_dir / "batch-report.json";
  write_batch_report(result.report, {batch.model_path, batch.signature, result.entries, {}});
  return result;
}

}  // namespace glovebake
