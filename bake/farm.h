#pragma once
// Batch bakes and renders on a farm (docs/farm.md): one task per take (a render: per range of
// its frames), each task the same resumable local batch of its one take (`glovebake batch MODEL
// TAKE -o OUT -j 1 --report PART [--frames A:B:STEP]`), writing its own report part; a merge
// (`… --farm merge`) that makes OUT/batch-report.json of the parts.
// Slurm runs the tasks as a job array and the merge as a job after all of them; `tasks` writes
// the commands as JSON lines for any other farm manager. No scheduling of our own.

#include <cstddef>
#include <filesystem>
#include <optional>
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
  std::size_t take_index = 0;  // its take's place in the batch
  std::string take;            // as this machine sees it
  /// A render's frames for this task (absent: the batch's, all of the take by default).
  std::optional<FrameRange> frames;
  std::size_t frame_count = 0;    // how many frames that is, when known (0: not known)
  std::vector<std::string> argv;  // as the farm sees it
  std::vector<std::string> inputs, outputs;
};

struct FarmPlan {
  FarmPaths paths;
  std::vector<FarmTask> tasks;       // per take (a render: per range), in the batch's take order
  std::vector<std::size_t> pending;  // tasks that are not up to date (what a farm must run)
  std::vector<std::string> merge_argv;
  bool render = false;  // the tasks render (batch --render) rather than bake
};

/// What a farm batch is given: the batch itself (absolute paths), the program every task runs
/// (its words: an absolute path to glovebake, or a container's command whose first word is an
/// absolute path, e.g. /usr/bin/apptainer exec /images/glovebake-0.1.0.sif glovebake), and the
/// batch's own option tokens for the tasks (bake and render options with absolute paths; no -o,
/// -j, --report, --frames or farm options).
struct FarmRequest {
  BatchRequest batch;
  std::vector<std::string> program;
  std::string takes_argument;  // the batch's TAKES_DIR_OR_GLOB, absolute, for the merge
  std::vector<std::string> task_options;
  FarmSettings settings;
  /// A render's frames per task (0: one task per take). Needs the takes' frame counts unless
  /// batch.render->frames says which: each take is read through the stream stage to count them.
  std::size_t frames_per_task = 0;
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
/// `model`: for the tasks' frame ranges, as plan_farm makes them.
BatchResult merge_farm_reports(const FarmRequest& request, const HandModel& model);

/// The version line `program --version` prints ("glovebake 0.1.0"); empty when it cannot be run
/// here, with `error` saying why (what it printed).
std::string program_version(const std::vector<std::string>& program, std::string& error);

}  // namespace glovebake
