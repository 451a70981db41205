#pragma once
// Batch bakes on a farm (docs/farm.md): one task per take, each task the same resumable local
// batch of its one take (`glovebake batch MODEL TAKE -o OUT -j 1 --report PART`), writing its
// own report part; a merge (`… --farm merge`) that makes OUT/batch-report.json of the parts.
// Slurm runs the tasks as a job array and the merge as a job after all of them; `tasks` writes
// the commands as JSON lines for any other farm manager. No scheduling of our own.

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "bake/batch.h"

namespace glovebake {

/// The farm's layout under OUT_DIR: OUT_DIR/farm/{parts,logs}, the scripts and the task list.
struct FarmPaths {
  std::filesystem::path dir;  // OUT_DIR/farm
  std::filesystem::path part(std::size_t task) const;
  std::filesystem::path log(std::size_t task) const;  // what the task printed (Slurm: %a)
  std::filesystem::path jobs() const;                 // slurm-jobs.json: the submitted job ids
};
FarmPaths farm_paths(const std::filesystem::path& out_dir);

struct FarmSettings {
  std::string partition;       // Slurm partition; empty: the cluster's default
  double time_limit_s = 0.0;   // per task; 0: from the measured first take
  unsigned cpus = 1;           // per task
  std::size_t memory_mib = 0;  // per task; 0: from the measured first take
  /// Path prefixes rewritten in everything a task runs (FROM → TO): for nodes that mount the
  /// storage elsewhere. Applied in order, the first that matches.
  std::vector<std::pair<std::string, std::string>> path_map;
};

/// One task: the command a farm node runs (paths as the farm sees them).
struct FarmTask {
  std::size_t index = 0;
  std::string take;               // as this machine sees it
  std::vector<std::string> argv;  // as the farm sees it
  std::vector<std::string> inputs, outputs;
};

struct FarmPlan {
  FarmPaths paths;
  std::vector<FarmTask> tasks;       // one per take, in the batch's take order
  std::vector<std::size_t> pending;  // tasks that are not up to date (what a farm must run)
  std::vector<std::string> merge_argv;
};

/// What a farm batch is given: the batch itself (absolute paths), the program every task runs
/// (an absolute path, or a container's command), and the batch's own option tokens for the
/// tasks (bake options with absolute paths; no -o, -j, --report or --farm options).
struct FarmRequest {
  BatchRequest batch;
  std::string program;
  std::string takes_argument;  // the batch's TAKES_DIR_OR_GLOB, absolute, for the merge
  std::vector<std::string> task_options;
  FarmSettings settings;
};

/// The tasks of `request`. InputError when a path a task needs is not absolute once mapped, or
/// (with --path-map) the model names a mesh by an absolute path the map does not cover: a node
/// elsewhere could not read it.
FarmPlan plan_farm(const FarmRequest& request, const HandModel& model);

/// Resources of one task, measured by running it here into a scratch folder (its output and
/// report are thrown away: the farm's own run is the one that counts).
struct TaskMeasure {
  double wall_s = 0.0;
  std::size_t peak_mib = 0;
  int exit_code = 0;
  std::string output;  // what it printed
};
TaskMeasure measure_task(const FarmRequest& request, const FarmTask& task);

/// The farm settings a task gets: the given ones, else from `measured` (twice its memory, at
/// least 256 MiB; four times its time per input byte for the largest take, at least a minute).
FarmSettings task_resources(const FarmRequest& request, const FarmPlan& plan,
                            const TaskMeasure& measured);

/// Writes OUT_DIR/farm/tasks.jsonl: per pending task {"index", "argv", "inputs", "outputs",
/// "log", "cpus", "memory_mib", "time_s"}. Returns its path.
std::filesystem::path write_task_list(const FarmPlan& plan, const FarmSettings& resources);

struct SlurmSubmission {
  std::string array_job;  // empty when no task was pending
  std::string merge_job;
  int merge_exit_code = 0;  // with wait: the merge job's
};

/// Writes OUT_DIR/farm/bake-array.sh and merge.sh and submits them with sbatch: the pending
/// tasks as one array job, then the merge with --dependency=afterany on it (with `wait`: and
/// blocks until the merge ends). OutputError when sbatch is missing or refuses.
SlurmSubmission submit_slurm(const FarmPlan& plan, const FarmSettings& resources, bool wait);

/// The merge: every task's part as its entry in OUT_DIR/batch-report.json, in task order ("up
/// to date" for a part older than the last Slurm submission); a task without a part is
/// "cancelled" (its log or the scheduler says so) or "missing" (it did not run).
BatchResult merge_farm_reports(const FarmRequest& request);

}  // namespace glovebake
