#include "cli/batch_farm.h"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <set>

#include "bake/farm.h"
#include "cli/bake_options.h"
#include "core/shell_words.h"

namespace glovebake::cli {
namespace {

namespace fs = std::filesystem;

// Slurm's time formats: MINUTES, MM:SS, H:MM:SS, D-H, D-H:MM, D-H:MM:SS; seconds.
double parse_slurm_time(const std::string& text) {
  const auto fail = [&]() -> double {
    throw UsageError("--time expects minutes or Slurm's [D-]H:MM:SS, got '" + text + "'");
  };
  std::string rest = text;
  double days = 0;
  bool with_days = false;
  if (const std::size_t dash = rest.find('-'); dash != std::string::npos) {
    days = parse_number("--time", rest.substr(0, dash));
    rest = rest.substr(dash + 1);
    with_days = true;
  }
  std::vector<double> parts;
  for (std::size_t start = 0;;) {
    const std::size_t colon = rest.find(':', start);
    const std::string part = rest.substr(start, colon - start);
    if (part.empty()) fail();
    parts.push_back(parse_number("--time", part));
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  for (double p : parts) {
    if (p < 0 || p != std::floor(p)) fail();
  }
  double seconds = 0;
  if (with_days) {  // D-H, D-H:MM, D-H:MM:SS
    if (parts.size() > 3) fail();
    const double scale[] = {3600, 60, 1};
    for (std::size_t i = 0; i < parts.size(); ++i) seconds += parts[i] * scale[i];
    seconds += days * 86400;
  } else if (parts.size() == 1) {
    seconds = parts[0] * 60;  // minutes
  } else if (parts.size() == 2) {
    seconds = parts[0] * 60 + parts[1];  // MM:SS
  } else if (parts.size() == 3) {
    seconds = parts[0] * 3600 + parts[1] * 60 + parts[2];
  } else {
    fail();
  }
  if (!(seconds > 0)) fail();
  return seconds;
}

// Options a farm task does not inherit from the batch that plans it: the task sets its own
// output, workers and report, and the farm options are the planner's.
// (--frames: each task has its own range of the render's frames.)
const std::set<std::string> kNotForTasks = {
    "--output", "--jobs",   "--farm",    "--wait",     "--partition",
    "--time",   "--cpus",   "--mem-mib", "--path-map", "--report",
    "--force",  "--format", "--program", "--frames",   "--frames-per-task"};
// Options whose values are paths: absolute in the tasks, which run from anywhere.
const std::set<std::string> kPathOptions = {"--camera", "--columns", "--root-transform",
                                            "--root-dir"};

std::vector<std::string> task_options(const Args& args, const std::string& extension) {
  std::vector<std::string> out;
  for (const GivenOption& option : args.given()) {
    if (kNotForTasks.count(option.name)) continue;
    out.push_back(option.name);
    std::string values;
    for (const std::string& v : option.values) {
      const std::string value =
          kPathOptions.count(option.name) ? fs::absolute(v).lexically_normal().string() : v;
      values += (values.empty() ? "" : ",") + value;
    }
    if (!option.values.empty()) out.push_back(values);
  }
  if (extension == ".gltf") out.insert(out.end(), {"--format", "gltf"});
  return out;
}

std::string seconds_text(double s) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(s < 10 ? 2 : 0) << s << " s";
  return out.str();
}

void print_entries(const BatchResult& result) {
  for (const BatchEntry& e : result.entries) {
    if (e.status != "ok" && e.status != "up to date")
      std::cout << "batch: " << (e.status == "failed" ? "FAILED" : e.status) << " " << e.take
                << ": " << e.error << "\n";
  }
}

}  // namespace

const char* const kFarmUsage =
    "farm (docs/farm.md):\n"
    "  --farm slurm|tasks|merge  slurm: submit a job array (a task per take) and a merge job\n"
    "                    after it; tasks: write OUT_DIR/farm/tasks.jsonl for another farm\n"
    "                    manager; merge: the tasks' report parts into OUT_DIR/batch-report.json\n"
    "  --wait            slurm: block until the merge ends; exit as a local batch would\n"
    "  --partition P     slurm: the partition (default the cluster's)\n"
    "  --time T          a task's time limit: minutes or [D-]H:MM:SS (default: measured)\n"
    "  --cpus N          a task's CPUs (default 1)\n"
    "  --mem-mib N       a task's memory in MiB (default: twice the measured peak, >= 256)\n"
    "  --path-map FROM=TO  the farm's nodes see path prefix FROM as TO (repeatable)\n"
    "  --program CMD     the command every task runs glovebake as, its first word an absolute\n"
    "                    path: a pinned install or a container, e.g. '/usr/bin/apptainer exec\n"
    "                    /images/glovebake-0.1.0.sif glovebake' (default: this glovebake)\n"
    "  --frames-per-task K  --render: a task per K output frames of a take (default: per take)\n"
    "  --report FILE     where the report goes (default OUT_DIR/batch-report.json)\n";

FarmOptions read_farm_options(Args& args) {
  FarmOptions farm;
  farm.mode = args.option("--farm");
  farm.wait = args.flag("--wait");
  farm.partition = args.option("--partition");
  farm.time = args.option("--time");
  farm.cpus = args.number("--cpus");
  farm.memory_mib = args.number("--mem-mib");
  farm.path_map = args.options("--path-map");
  farm.program = args.option("--program");
  farm.frames_per_task = args.number("--frames-per-task");
  if (farm.mode && *farm.mode != "slurm" && *farm.mode != "tasks" && *farm.mode != "merge")
    throw UsageError("--farm expects slurm, tasks or merge, got '" + *farm.mode + "'");
  const bool planning = farm.mode && *farm.mode != "merge";
  if (!planning && (farm.time || farm.cpus || farm.memory_mib || !farm.path_map.empty()))
    throw UsageError("--time, --cpus, --mem-mib and --path-map apply to --farm slurm|tasks");
  if (farm.program && !planning) throw UsageError("--program applies to --farm slurm|tasks");
  if (farm.frames_per_task && !farm.mode)
    throw UsageError("--frames-per-task applies to --farm (a local batch renders a take at once)");
  if (farm.frames_per_task &&
      (*farm.frames_per_task < 1 || *farm.frames_per_task != std::floor(*farm.frames_per_task)))
    throw UsageError("--frames-per-task expects a whole number >= 1");
  if (farm.program) {
    const auto words = split_shell_words(*farm.program);
    if (!words || words->empty() || (*words)[0].empty() || (*words)[0][0] != '/')
      throw UsageError("--program expects a command whose first word is an absolute path, got '" +
                       *farm.program + "'" + (words ? "" : " (a quote is not closed)"));
  }
  if ((farm.wait || farm.partition) && !(farm.mode && *farm.mode == "slurm"))
    throw UsageError("--wait and --partition apply to --farm slurm");
  if (farm.cpus && (*farm.cpus < 1 || *farm.cpus != std::floor(*farm.cpus)))
    throw UsageError("--cpus expects a whole number >= 1");
  if (farm.memory_mib && (*farm.memory_mib < 1 || *farm.memory_mib != std::floor(*farm.memory_mib)))
    throw UsageError("--mem-mib expects a whole number >= 1");
  if (farm.time) parse_slurm_time(*farm.time);
  for (const std::string& map : farm.path_map) {
    const std::size_t eq = map.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == map.size() || map[0] != '/' ||
        map[eq + 1] != '/')
      throw UsageError("--path-map expects FROM=TO, two absolute path prefixes, got '" + map + "'");
  }
  return farm;
}

int run_farm(const Args& args, const FarmOptions& farm, BatchRequest request,
             const std::string& takes_argument, const HandModel& model) {
  FarmRequest farm_request;
  if (farm.program)
    farm_request.program = *split_shell_words(*farm.program);
  else
    farm_request.program = {fs::canonical("/proc/self/exe").string()};
  if (farm.frames_per_task) farm_request.frames_per_task = std::size_t(*farm.frames_per_task);
  farm_request.takes_argument = fs::absolute(takes_argument).lexically_normal().string();
  farm_request.task_options = task_options(args, request.extension);
  // The tasks read their options again, with absolute paths: their signature is the one the
  // parts record.
  Args again(farm_request.task_options);
  request.signature = read_bake_options(again).signature;
  request.model_path = fs::absolute(request.model_path).lexically_normal().string();
  request.out_dir = fs::absolute(request.out_dir).lexically_normal();
  if (!request.root_dir.empty())
    request.root_dir = fs::absolute(request.root_dir).lexically_normal();
  for (std::string& take : request.takes) take = fs::absolute(take).lexically_normal().string();
  for (std::string& input : request.inputs) input = fs::absolute(input).lexically_normal().string();
  farm_request.batch = request;
  FarmSettings& settings = farm_request.settings;
  if (farm.partition) settings.partition = *farm.partition;
  if (farm.time) settings.time_limit_s = parse_slurm_time(*farm.time);
  if (farm.cpus) settings.cpus = unsigned(*farm.cpus);
  if (farm.memory_mib) settings.memory_mib = std::size_t(*farm.memory_mib);
  for (const std::string& map : farm.path_map) {
    const std::size_t eq = map.find('=');
    settings.path_map.emplace_back(map.substr(0, eq), map.substr(eq + 1));
  }

  if (*farm.mode == "merge") {
    const BatchResult merged = merge_farm_reports(farm_request, model);
    print_entries(merged);
    std::cout << "batch: merged " << merged.entries.size() << " tasks: " << merged.baked
              << " baked, " << merged.up_to_date << " up to date, " << merged.failed
              << " failed, cancelled or missing; report " << merged.report.string() << "\n";
    return merged.failed ? 3 : 0;
  }

  const FarmPlan plan = plan_farm(farm_request, model);
  const std::size_t takes = request.takes.size();
  std::cout << "batch: " << takes << (takes == 1 ? " take, " : " takes, ");
  if (plan.tasks.size() != takes) std::cout << plan.tasks.size() << " tasks, ";
  std::cout << plan.pending.size() << (plan.render ? " to render" : " to bake") << " on the farm, "
            << plan.tasks.size() - plan.pending.size() << " up to date\n";
  std::string why;
  const std::string version = program_version(farm_request.program, why);
  if (version.empty()) {
    std::cerr << "glovebake batch: warning: the tasks' program does not run here ("
              << shell_command(farm_request.program) << " --version: " << why
              << "); the report parts will name the version the nodes ran\n";
  } else {
    std::cout << "batch: the tasks run " << shell_command(farm_request.program) << " (" << version
              << ")\n";
  }
  TaskMeasure measured;
  if (!plan.pending.empty() && (settings.memory_mib == 0 || settings.time_limit_s <= 0)) {
    const FarmTask& first = plan.tasks[plan.pending[0]];
    measured = measure_task(farm_request, first);
    if (measured.exit_code != 0) {
      std::cerr << "glovebake batch: warning: measuring " << first.take << " failed (exit "
                << measured.exit_code << "); the farm will report it\n"
                << measured.output;
    }
    std::cout << "batch: measured " << first.take << " here: " << seconds_text(measured.wall_s)
              << ", peak " << measured.peak_mib << " MiB\n";
  }
  const FarmSettings resources = task_resources(farm_request, plan, measured);
  std::cout << "batch: per task " << resources.cpus << (resources.cpus == 1 ? " CPU, " : " CPUs, ")
            << resources.memory_mib << " MiB, " << seconds_text(resources.time_limit_s) << "\n";
  if (*farm.mode == "tasks") {
    const fs::path list = write_task_list(plan, resources);
    std::cout << "batch: wrote " << list.string() << " (" << plan.pending.size()
              << (plan.pending.size() == 1 ? " task" : " tasks")
              << "); when they have run, merge their reports with:\n  ";
    for (const std::string& a : plan.merge_argv) std::cout << a << " ";
    std::cout << "\n";
    return 0;
  }
  const SlurmSubmission submitted = submit_slurm(plan, resources, farm.wait);
  if (!submitted.array_job.empty())
    std::cout << "batch: submitted " << (plan.render ? "render" : "bake") << " array job "
              << submitted.array_job << " (" << plan.pending.size()
              << (plan.pending.size() == 1 ? " task)\n" : " tasks)\n");
  std::cout << "batch: submitted merge job " << submitted.merge_job
            << (submitted.array_job.empty() ? "" : " (after the array)") << "; logs in "
            << (plan.paths.dir / "logs").string() << "\n";
  if (!farm.wait) return 0;
  const BatchReport report = read_batch_report(request.out_dir / "batch-report.json");
  std::size_t ok = 0, up_to_date = 0, failed = 0;
  BatchResult result;
  for (const BatchEntry& e : report.takes) {
    ok += e.status == "ok";
    up_to_date += e.status == "up to date";
    failed += e.status != "ok" && e.status != "up to date";
    result.entries.push_back(e);
  }
  print_entries(result);
  std::cout << "batch: " << ok << (plan.render ? " rendered, " : " baked, ") << up_to_date
            << " up to date, " << failed << " failed, cancelled or missing (merge job exit "
            << submitted.merge_exit_code << "); report "
            << (request.out_dir / "batch-report.json").string() << "\n";
  return failed || submitted.merge_exit_code != 0 ? 3 : 0;
}

}  // namespace glovebake::cli
