#pragma once
// batch --farm slurm|tasks|merge: the options, and running the farm modes (bake/farm.h).

#include <optional>
#include <string>

#include "bake/batch.h"
#include "cli/args.h"

namespace glovebake::cli {

/// The farm options of batch as given; read before Args::finish.
struct FarmOptions {
  std::optional<std::string> mode;  // slurm, tasks or merge; absent: a local batch
  bool wait = false;
  std::optional<std::string> partition, time;
  std::optional<double> cpus, memory_mib;
  std::vector<std::string> path_map;
  std::optional<std::string> program;     // the tasks' command line (default: this glovebake)
  std::optional<double> frames_per_task;  // --render: frames per task
};
FarmOptions read_farm_options(Args& args);

/// The farm options' lines of batch --help.
extern const char* const kFarmUsage;

/// Runs a farm mode of `batch` (`request` as a local batch would run it, takes found); the
/// exit code.
int run_farm(const Args& args, const FarmOptions& farm, BatchRequest request,
             const std::string& takes_argument, const HandModel& model);

}  // namespace glovebake::cli
