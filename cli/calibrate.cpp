#include <filesystem>
#include <iomanip>
#include <iostream>

#include "cli/commands.h"
#include "cli/common.h"
#include "importers/model_file.h"
#include "importers/read_hand.h"

namespace glovebake::cli {
namespace {

int run_calibrate(Args& args) {
  auto out = args.option("--output", "-o");
  CalibrateOptions options;
  options.method = parse_method_option(args.option("--method"), CompletionMethod::linear);
  options.use = args.options("--use");
  options.exclude = args.options("--exclude");
  auto files = args.positionals();
  args.finish();
  if (files.size() != 2) throw UsageError("expected HAND.json EXAMPLES.json");
  if (!out) throw UsageError("missing -o MODEL.json");

  const HandRig rig = read_hand(files[0]);
  const ExampleSet set = read_examples(files[1], rig);
  const HandModel model = calibrate(rig, set.examples, options);
  write_model(*out, model);

  std::cout << "wrote " << *out << ": " << rig.segments.size() << " segments, " << model.residuals.size()
            << " examples, method " << method_name(model.method) << "\n"
            << "rigid-fit residual per example (how well a rigid motion explains each segment's markers):\n";
  for (const auto& r : model.residuals) {
    std::cout << "  " << std::left << std::setw(26) << r.name << " mean " << std::fixed << std::setprecision(2)
              << r.mean_mm << " mm, worst segment " << r.max_mm << " mm\n";
  }
  return 0;
}

}  // namespace

const Command kCalibrateCommand = {
    "calibrate", "fit a hand model from the rig and its posture examples",
    "usage: glovebake calibrate HAND.json EXAMPLES.json -o MODEL.json [--method idw1|idw2|linear]\n"
    "                           [--use NAME...] [--exclude NAME...]\n\n"
    "Computes every example's per-segment transform relative to its parent (paper eq. 1-5) and\n"
    "writes a self-contained model: rig, reference markers, example tables (phi, q, t), method,\n"
    "sensor ranges and each example's rigid-fit residual.\n"
    "  --method   completion method (default linear; see docs/method.md)\n"
    "  --use      only these examples (names, space or comma separated)\n"
    "  --exclude  leave these examples out\n",
    run_calibrate};

}  // namespace glovebake::cli
