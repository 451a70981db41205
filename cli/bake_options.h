#pragma once
// The options of the commands that run the bake pipeline (bake, batch, predict), read into
// bake/bake_takes.h's settings, and the words its progress is shown in.

#include <sstream>
#include <string>

#include "bake/bake_takes.h"
#include "cli/args.h"

namespace glovebake::cli {

/// Settings read from the command line, and the options as given in a canonical order: batch
/// compares that with its report to tell whether an output is up to date.
struct GivenBakeOptions {
  BakeSettings settings;
  std::string signature;
  std::vector<std::string> roots;  // --root FILE, repeatable: one per take, in take order
};

/// Reads --columns FILE.json and --time-unit s|ms|us (kTakeReadingUsage): how take files are
/// read. `signature` (may be null) gets the options as given, each after a space.
TakeReading read_take_reading(Args& args, std::string* signature = nullptr);

/// Reads the take reading, stream and method options (kTakeReadingUsage, kStreamOptionsUsage):
/// what predict takes.
GivenBakeOptions read_stream_options(Args& args);
/// Reads every bake option (kStreamOptionsUsage and kBakeOptionsUsage).
GivenBakeOptions read_bake_options(Args& args);

/// The --root-* settings alone (kRootOptionsUsage), appending them in canonical form to
/// `signature`: for commands that place one pose (pose --frame).
RootSettings read_root_settings(Args& args, std::ostringstream& signature);

/// Option lines of the usage texts: reading takes (bake, batch, predict, pose, inspect), the
/// stream stage (bake, batch, predict) and the output.
extern const char* const kTakeReadingUsage;
extern const char* const kStreamOptionsUsage;
extern const char* const kBakeOptionsUsage;
/// World placement: --root FILE (bake, predict; batch has --root-dir) and how it is read.
extern const char* const kRootFileUsage;
extern const char* const kRootOptionsUsage;

/// A status line for a BakeProgress report.
std::string progress_text(const BakeProgress& progress);

}  // namespace glovebake::cli
