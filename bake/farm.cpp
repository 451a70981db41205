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
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "bake/prepare_take.h"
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
  std::string errors;  // its standard error, when kept apart
  rusage usage{};
};

// Runs `argv` (looked up on PATH) and waits for it, its standard output captured; its errors are
// dropped, captured with the output, or kept apart (in a scratch file, so neither pipe can fill
// while the other is read).
enum class Errors { dropped, captured, kept };
Ran run_process(const std::vector<std::string>& argv, Errors errors) {
  Ran ran;
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) {
    ran.error = errno;
    return ran;
  }
  int errors_fd = -1;
  if (errors == Errors::kept) {
    char name[] = "/tmp/glovebake-stderr-XXXXXX";
    errors_fd = ::mkstemp(name);
    if (errors_fd >= 0) ::unlink(name);
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  if (errors == Errors::captured)
    posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDERR_FILENO);
  if (errors == Errors::kept && errors_fd >= 0)
    posix_spawn_file_actions_adddup2(&actions, errors_fd, STDERR_FILENO);
  if (errors == Errors::dropped || (errors == Errors::kept && errors_fd < 0))
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  pid_t pid = 0;
  std::vector<char*> args = c_argv(argv);
  ran.error = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  if (ran.error != 0) {
    ::close(pipe_fds[0]);
    if (errors_fd >= 0) ::close(errors_fd);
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
  if (errors_fd >= 0) {
    ::lseek(errors_fd, 0, SEEK_SET);
    for (ssize_t n; (n = ::read(errors_fd, buffer, sizeof buffer)) > 0;)
      ran.errors.append(buffer, std::size_t(n));
    ::close(errors_fd);
  }
  return ran;
}

// The command of one task: the same resumable batch a user runs, of its take alone (a render:
// of its frames), into `out_dir` with its report at `report` (paths as this machine sees them).
std::vector<std::string> task_argv(const FarmRequest& request, const FarmTask& task,
                                   const fs::path& out_dir, const fs::path& report) {
  std::vector<std::string> argv = request.program;
  argv.insert(argv.end(), {"batch", request.batch.model_path, task.take, "-o", out_dir.string(),
                           "-j", "1", "--report", report.string()});
  if (request.batch.force) argv.push_back("--force");
  argv.insert(argv.end(), request.task_options.begin(), request.task_options.end());
  if (task.frames) argv.insert(argv.end(), {"--frames", frame_range_text(*task.frames)});
  return argv;
}

// The batch one task runs, as a local batch of its take (and frames) would see it.
BatchRequest task_batch(const FarmRequest& request, const FarmTask& task, const fs::path& part) {
  BatchRequest one = request.batch;
  one.takes = {task.take};
  one.report = part;
  if (one.render) one.render->frames = task.frames;
  return one;
}

// The frames a render task covers: `range` cut into runs of `per_task` output frames.
std::vector<FrameRange> frame_chunks(const FrameRange& range, std::size_t per_task) {
  std::vector<FrameRange> chunks;
  const long span = long(per_task) * range.step;
  for (long first = range.first; first <= range.last; first += span)
    chunks.push_back({first, std::min(range.last, first + span - range.step), range.step});
  return chunks;
}

// The tasks (not yet mapped): per take, or per range of a render's frames. A take that cannot be
// read to count its frames is one task, which reports why it fails.
std::vector<FarmTask> farm_tasks(const FarmRequest& request, const HandModel& model) {
  const BatchRequest& batch = request.batch;
  std::vector<FarmTask> tasks;
  for (std::size_t t = 0; t < batch.takes.size(); ++t) {
    const std::string& take = batch.takes[t];
    FarmTask task;
    task.take_index = t;
    task.take = take;
    std::optional<FrameRange> range;
    if (batch.render) range = batch.render->frames;
    if (batch.render && request.frames_per_task > 0 && !range) {
      try {
        const PreparedTake prepared =
            prepare_take(model, take, batch.settings.stream, batch.settings.rezero_example,
                         batch.settings.threads, batch.settings.reading);
        const long frames = long(prepared.take.uniform.frame_count());
        if (frames > 0) range = FrameRange{0, frames - 1, 1};
      } catch (const InputError&) {
        // The take's task reads it again and reports why it fails.
      }
    }
    if (range && request.frames_per_task > 0) {
      for (const FrameRange& chunk : frame_chunks(*range, request.frames_per_task)) {
        task.frames = chunk;
        task.frame_count = std::size_t((chunk.last - chunk.first) / chunk.step + 1);
        task.index = tasks.size();
        tasks.push_back(task);
      }
      continue;
    }
    task.frames = range;
    if (range) task.frame_count = std::size_t((range->last - range->first) / range->step + 1);
    task.index = tasks.size();
    tasks.push_back(task);
  }
  return tasks;
}

// Blocks until Slurm's job `id` has ended; its exit code (a job that did not complete and says
// 0: 1). Polled with scontrol every second rather than `sbatch --wait`, whose polls back off to
// half a minute. A job whose record is gone (it ended longer than MinJobAge ago) counts as 0:
// the merge's report says the rest.
int wait_for_job(const std::string& id) {
  for (int polls = 0;; ++polls) {
    const Ran shown = run_process({"scontrol", "-o", "show", "job", id}, Errors::dropped);
    if (shown.exit_code != 0) return 0;
    const auto field = [&](const std::string& key) {
      const std::size_t at = shown.output.find(" " + key + "=");
      if (at == std::string::npos) return std::string();
      const std::size_t start = at + key.size() + 2;
      return shown.output.substr(start, shown.output.find_first_of(" \n", start) - start);
    };
    const std::string state = field("JobState");
    static const std::set<std::string> kWaiting = {
        "PENDING",      "CONFIGURING", "RUNNING",  "COMPLETING", "SUSPENDED", "REQUEUED",
        "REQUEUE_HOLD", "REQUEUE_FED", "RESIZING", "SIGNALING",  "STAGE_OUT"};
    if (!state.empty() && !kWaiting.count(state)) {
      const std::string exit = field("ExitCode");  // CODE:SIGNAL
      const int code = std::atoi(exit.c_str());
      const std::size_t colon = exit.find(':');
      const int signal = colon == std::string::npos ? 0 : std::atoi(exit.c_str() + colon + 1);
      if (signal != 0) return 128 + signal;
      return state == "COMPLETED" || code != 0 ? code : 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(polls < 10 ? 200 : 1000));
  }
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

}  // namespace

std::string program_version(const std::vector<std::string>& program, std::string& error) {
  std::vector<std::string> argv = program;
  argv.push_back("--version");
  const Ran ran = run_process(argv, Errors::captured);
  if (ran.exit_code != 0) {
    error = ran.exit_code < 0 ? std::string(std::strerror(ran.error))
                              : "exit " + std::to_string(ran.exit_code) + ": " + ran.output;
    return {};
  }
  std::string line = ran.output.substr(0, ran.output.find('\n'));
  if (line.rfind("glovebake ", 0) != 0) {
    error = "it printed '" + line + "', not glovebake's version";
    return {};
  }
  return line;
}

namespace {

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
  plan.render = batch.render.has_value();
  const auto absolute = [&](const std::string& path, const std::string& what) {
    const std::string seen = mapped(path, settings);
    if (!fs::path(seen).is_absolute()) {
      throw InputError(path, "farm",
                       what + " must be an absolute path for tasks on other machines");
    }
    return seen;
  };
  if (request.program.empty()) throw InputError("", "farm", "no program for the tasks to run");
  absolute(request.program[0], "the program");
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
  for (const std::string& take : batch.takes) absolute(take, "a take");
  for (FarmTask task : farm_tasks(request, model)) {
    const std::size_t i = task.index;
    const BatchEntry& entry = entries[task.take_index];
    for (const std::string& a : task_argv(request, task, batch.out_dir, plan.paths.part(i)))
      task.argv.push_back(mapped(a, settings));
    task.inputs = {mapped(batch.model_path, settings), mapped(task.take, settings)};
    if (!entry.root.empty()) task.inputs.push_back(mapped(entry.root, settings));
    for (const std::string& input : batch.inputs) task.inputs.push_back(mapped(input, settings));
    task.outputs = {mapped(entry.output, settings), mapped(plan.paths.part(i).string(), settings)};

    // Up to date as the task's own part says (it names paths as the farm saw them).
    const auto recorded = [&settings](const std::string& path) { return mapped(path, settings); };
    if (!up_to_date_takes(task_batch(request, task, plan.paths.part(i)), {}, recorded)[0])
      plan.pending.push_back(i);
    plan.tasks.push_back(std::move(task));
  }
  for (const std::string& word : request.program) plan.merge_argv.push_back(mapped(word, settings));
  plan.merge_argv.insert(
      plan.merge_argv.end(),
      {"batch", mapped(batch.model_path, settings), mapped(request.takes_argument, settings), "-o",
       mapped(batch.out_dir.string(), settings), "--farm", "merge"});
  for (const std::string& a : request.task_options) plan.merge_argv.push_back(mapped(a, settings));
  if (batch.render && batch.render->frames)
    plan.merge_argv.insert(plan.merge_argv.end(),
                           {"--frames", frame_range_text(*batch.render->frames)});
  if (request.frames_per_task > 0)
    plan.merge_argv.insert(plan.merge_argv.end(),
                           {"--frames-per-task", std::to_string(request.frames_per_task)});
  return plan;
}

TaskMeasure measure_task(const FarmRequest& request, const FarmTask& task) {
  const fs::path scratch =
      fs::temp_directory_path() / ("glovebake-farm-measure-" + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(scratch, ec);
  fs::create_directories(scratch, ec);
  if (ec) throw OutputError(scratch, "cannot create a scratch folder: " + ec.message());
  const std::vector<std::string> argv = task_argv(request, task, scratch, scratch / "part.json");
  const auto start = std::chrono::steady_clock::now();
  const Ran ran = run_process(argv, Errors::captured);
  if (ran.exit_code < 0) {
    fs::remove_all(scratch, ec);
    throw OutputError(argv[0], "cannot run the first task here to measure it: " +
                                   std::string(std::strerror(ran.error)) +
                                   " (give --mem-mib and --time to submit without measuring)");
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
    // A render's time goes with its frames, a bake's with its take's size.
    const FarmTask* first = plan.pending.empty() ? nullptr : &plan.tasks[plan.pending[0]];
    const bool by_frames = first && first->frame_count > 0 &&
                           std::all_of(plan.tasks.begin(), plan.tasks.end(),
                                       [](const FarmTask& t) { return t.frame_count > 0; });
    std::error_code ec;
    const auto size = [&](const FarmTask& task) -> double {
      if (by_frames) return double(task.frame_count);
      const std::uintmax_t bytes = fs::file_size(task.take, ec);
      return ec ? 1.0 : double(std::max<std::uintmax_t>(1, bytes));
    };
    double largest = 1.0;
    for (const FarmTask& task : plan.tasks) largest = std::max(largest, size(task));
    const double per_unit = measured.wall_s / (first ? size(*first) : 1.0);
    resources.time_limit_s = std::max(60.0, 4.0 * per_unit * largest);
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
        << "# Written by glovebake batch --farm slurm (docs/farm.md): one array task per take\n"
        << "# (a render: per range of its frames), numbered as the batch orders its takes; each\n"
        << "# is the resumable batch of its take.\n"
        << "#SBATCH --job-name=glovebake-" << (plan.render ? "render" : "bake") << "\n"
        << "#SBATCH --output=" << logs << "/task-%a.log\n"
        << header.str() << "case \"$SLURM_ARRAY_TASK_ID\" in\n";
  for (const FarmTask& task : plan.tasks)
    array << "  " << task.index << ") exec " << shell_command(task.argv) << " ;;\n";
  array << "  *) echo \"glovebake farm: no task $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\nesac\n";
  const fs::path array_script =
      plan.paths.dir / (plan.render ? "render-array.sh" : "bake-array.sh");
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
    const Ran ran = run_process(argv, Errors::kept);
    if (ran.exit_code < 0)
      throw OutputError("sbatch", "cannot run sbatch (is Slurm installed and on PATH?)");
    // What sbatch said: its warnings when it took the job, its reasons in the error when not.
    if (ran.exit_code == 0 && !ran.errors.empty()) std::fputs(ran.errors.c_str(), stderr);
    std::string said = trimmed(ran.errors);
    for (std::size_t at; (at = said.find('\n')) != std::string::npos;) said.replace(at, 1, "; ");
    const std::string output = trimmed(ran.output);
    struct Submitted {
      int code;
      std::string id, said;
    };
    return Submitted{ran.exit_code, output.substr(0, output.find(';')), said};
  };
  const auto refused = [](const char* what, int code, const std::string& said) {
    return std::string("sbatch refused the ") + what + " (exit " + std::to_string(code) + ")" +
           (said.empty() ? std::string() : ": " + said);
  };
  if (!plan.pending.empty()) {
    std::string list;
    for (std::size_t i : plan.pending) list += (list.empty() ? "" : ",") + std::to_string(i);
    const auto [code, id, said] = sbatch({"--array=" + list}, array_script);
    if (code != 0 || id.empty()) throw OutputError(array_script, refused("task array", code, said));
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
  const auto [code, id, said] = sbatch(merge_options, merge_script);
  if (code != 0 || id.empty()) throw OutputError(merge_script, refused("merge job", code, said));
  submission.merge_job = id;
  if (wait) submission.merge_exit_code = wait_for_job(id);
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

BatchResult merge_farm_reports(const FarmRequest& request, const HandModel& model) {
  const BatchRequest& batch = request.batch;
  const FarmPaths paths = farm_paths(batch.out_dir);
  const Submission submission = last_submission(paths);
  BatchResult result;
  const std::vector<BatchEntry> entries = batch_entries(batch);
  for (const FarmTask& task : farm_tasks(request, model)) {
    const std::size_t i = task.index;
    BatchEntry entry = entries[task.take_index];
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
            report.settings == settings_signature(task_batch(request, task, part))) {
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
  write_batch_report(result.report,
                     {batch.model_path, settings_signature(batch), result.entries, {}});
  return result;
}

}  // namespace glovebake
