#include <cmath>
#include <filesystem>
#include <iostream>

#include "cli/commands.h"
#include "cli/common.h"
#include "samples/sample_hand.h"

namespace glovebake::cli {
namespace {

SampleOptions sample_options(Args& args) {
  SampleOptions options;
  if (auto seed = args.number("--seed")) {
    if (*seed < 0 || *seed != std::floor(*seed))
      throw UsageError("--seed expects a whole number >= 0");
    options.seed = static_cast<std::uint64_t>(*seed);
  }
  if (auto seconds = args.number("--long-take")) {
    if (*seconds <= 0) throw UsageError("--long-take expects seconds > 0");
    options.long_take_seconds = *seconds;
  }
  if (auto rate = args.number("--long-take-rate")) {
    if (*rate <= 0) throw UsageError("--long-take-rate expects Hz > 0");
    options.long_take_rate_hz = *rate;
  }
  options.scan = args.flag("--scan");
  return options;
}

int run_sample(Args& args) {
  auto out = args.option("--output", "-o");
  const SampleOptions options = sample_options(args);
  const bool overwrite = args.flag("--overwrite");
  auto rest = args.positionals();
  args.finish();
  if (!rest.empty()) throw UsageError("unexpected argument '" + rest[0] + "'");
  if (!out) throw UsageError("missing -o DIR");
  refuse_existing(*out, {"hand.json", "examples.json", "reference.trc", "takes/fist_to_open.csv"},
                  overwrite);
  const HandRig rig = write_sample_hand(*out, options);
  std::cout << "wrote the sample hand (seed " << options.seed << ", " << rig.segments.size()
            << " segments, " << rig.marker_names.size() << " markers, " << rig.sensors.size()
            << " sensors) to " << *out << "\n"
            << "  rig " << (std::filesystem::path(*out) / "hand.json").string() << ", examples "
            << (std::filesystem::path(*out) / "examples.json").string() << ", take "
            << (std::filesystem::path(*out) / "takes/fist_to_open.csv").string() << "\n";
  return 0;
}

}  // namespace

const Command kSampleCommand = {
    "sample", "write the deterministic sample hand data set",
    "usage: glovebake sample -o DIR [--seed N] [--long-take SECONDS [--long-take-rate HZ]] "
    "[--scan] [--overwrite]\n\n"
    "Writes an 18-segment measured right hand with an 18-sensor glove: hand.json, reference.trc,\n"
    "meshes/, 16 posture examples (2 of them negative), an evaluation posture (eval/), the\n"
    "fist_to_open take and its ground truth (truth/). Same seed, same bytes.\n\n"
    "options:\n"
    "  -o, --output DIR       the output folder (created)\n"
    "  --seed N               the random seed (default 1)\n"
    "  --long-take SECONDS    also write takes/long_<SECONDS>s.csv, for benchmarks\n"
    "  --long-take-rate HZ    the long take's rate (default 120)\n"
    "  --scan                 also write scan/: the hand as one fused scan in a scanner's frame\n"
    "                         (metres) and its markers picked on it, for glovebake segment\n"
    "  --overwrite            replace a data set already in DIR (without it, an existing\n"
    "                         hand.json or examples.json is an error)\n\n"
    "example: glovebake sample -o hand\n",
    run_sample};

}  // namespace glovebake::cli
