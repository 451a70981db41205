#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "bake/place_root.h"
#include "bake/predict_markers.h"
#include "cli/bake_options.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "exporter/write_markers.h"
#include "importers/read_model.h"

namespace glovebake::cli {
namespace {

std::string format_rate(double fps) {
  std::ostringstream text;
  text << fps << " Hz";
  return text.str();
}

// The stream-stage options a list of postures cannot take (it has no stream stage).
void refuse_stream_options(const std::string& signature) {
  for (const char* option : {"--fps", "--no-repair", "--max-gap", "--stuck", "--adc", "--rezero",
                             "--trim", "--smooth"}) {
    const std::size_t at = (signature + " ").find(std::string(" ") + option + " ");
    if (at != std::string::npos) {
      throw UsageError(std::string("--as-postures takes every row as written: ") + option +
                       " (a stream stage option) does not apply");
    }
  }
}

int run_predict(Args& args) {
  auto out = args.option("--output", "-o");
  const bool as_postures = args.flag("--as-postures");
  const GivenBakeOptions given = read_stream_options(args);
  const BakeSettings& settings = given.settings;
  if (given.roots.size() > 1) throw UsageError("--root: one root file for the one take");
  auto files = args.positionals();
  args.finish();
  if (files.size() != 2) throw UsageError("expected MODEL.json TAKE.csv");
  if (!out) throw UsageError("missing -o OUT.trc|OUT.csv");
  if (as_postures) refuse_stream_options(" " + given.signature);
  require_extension(*out, {".trc", ".csv"});
  std::vector<std::filesystem::path> inputs(files.begin(), files.end());
  inputs.insert(inputs.end(), given.roots.begin(), given.roots.end());
  check_output(*out, inputs);

  const HandModel model = apply_method(read_model(files[0]), settings);
  PreparedTake prepared = as_postures ? prepare_postures(model, files[1], settings.reading)
                                      : prepare_take(model, files[1], settings.stream,
                                                     settings.rezero_example, 1, settings.reading);
  place_take(model.rig, files[1], given.roots.empty() ? std::string() : given.roots[0],
             settings.root, prepared);
  const MarkerData markers = predict_markers(model, prepared);
  write_markers(*out, markers);
  std::cout << "wrote " << *out << ": " << markers.frame_count()
            << (as_postures ? " postures (one per row)"
                            : " frames at " + format_rate(prepared.take.fps))
            << ", " << markers.labels.size() << " markers (mm, "
            << (!given.roots.empty()            ? "root from " + given.roots[0]
                : prepared.root_motions.empty() ? std::string("root at the reference pose")
                                                : std::string("root from the glove's IMU"))
            << "), method " << method_name(model.method) << "\n";
  for (const auto& n : prepared.notes) std::cout << "note: " << n << "\n";
  for (const auto& w : prepared.warnings) std::cout << "warning: " << w << "\n";
  return 0;
}

}  // namespace

const Command kPredictCommand = {
    "predict", "predict marker positions for every frame of a glove take",
    std::string(
        "usage: glovebake predict MODEL.json TAKE.csv -o OUT.trc|OUT.csv [options]\n\n"
        "Runs the take through the same stream stage as bake (so its frames are bake's keys:\n"
        "times k / fps from 0), completes each segment's transform from the model's examples\n"
        "and moves the reference markers with it (root at the reference pose, or placed by\n"
        "--root). Millimetres.\n\n"
        "options:\n"
        "  -o, --output FILE the .trc or .csv marker file to write\n"
        "  --as-postures     every row is one posture as written: no repair, resampling or\n"
        "                    filtering, one output frame per row at the row's own time (for\n"
        "                    lists of independent postures, e.g. evaluation data)\n") +
        kTakeReadingUsage + kStreamOptionsUsage + kRootFileUsage + kRootOptionsUsage +
        "\nexample: glovebake predict model.json hand/takes/fist_to_open.csv -o pred.trc\n",
    run_predict};

}  // namespace glovebake::cli
