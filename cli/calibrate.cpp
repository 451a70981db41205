#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>

#include "bake/bake_takes.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "core/atomic_file.h"
#include "exporter/write_model.h"
#include "importers/read_hand.h"

namespace glovebake::cli {
namespace {

int run_calibrate(Args& args) {
  auto out = args.option("--output", "-o");
  CalibrateOptions options = default_calibrate_options();
  options.method = parse_method_option(args.option("--method"), options.method);
  if (auto reject = args.option("--reject")) {
    if (*reject == "none")
      options.reject = RejectMode::none;
    else if (*reject != "auto")
      throw UsageError("unknown --reject '" + *reject + "' (none, auto)");
  }
  if (auto extrapolation = args.option("--extrapolation")) {
    auto parsed = parse_extrapolation(*extrapolation);
    if (!parsed)
      throw UsageError("unknown --extrapolation '" + *extrapolation + "' (extend, clamp)");
    options.extrapolation = *parsed;
  }
  options.use = args.options("--use");
  options.exclude = args.options("--exclude");
  const bool embed_meshes = args.flag("--embed-meshes");
  auto files = args.positionals();
  args.finish();
  if (files.size() != 2) throw UsageError("expected HAND.json EXAMPLES.json");
  if (!out) throw UsageError("missing -o MODEL.json");
  require_extension(*out, {".json"});  // the model file is JSON, whatever the name says
  check_output(*out, std::vector<std::filesystem::path>(files.begin(), files.end()));

  const HandRig rig = read_hand(files[0]);
  std::vector<TriangleMesh> meshes = read_meshes(rig);  // a bad mesh fails here, not at bake
  const ExampleSet set = read_examples(files[1], rig);
  HandModel model = calibrate(rig, set.examples, options);
  if (embed_meshes) {
    for (std::size_t n = 0; n < meshes.size(); ++n) {
      Segment& segment = model.rig.segments[n];
      if (segment.mesh_path.empty()) continue;
      if (!meshes[n].texture_path.empty()) {
        throw UsageError("--embed-meshes: the mesh " + segment.mesh_path + " has a texture (" +
                         meshes[n].texture_path +
                         "), which the model file cannot carry yet; ship the model with its "
                         "mesh files instead");
      }
      segment.embedded_mesh = std::make_shared<const TriangleMesh>(std::move(meshes[n]));
      segment.mesh_path.clear();
    }
  }
  write_model(*out, model);

  std::cout << "wrote " << *out << ": " << rig.segments.size() << " segments, "
            << model.residuals.size() << " examples, method " << method_name(model.method) << "\n"
            << "rigid-fit residual per example (how well a rigid motion explains each segment's "
               "markers):\n";
  for (const auto& r : model.residuals) {
    std::cout << "  " << std::left << std::setw(26) << r.name << " mean " << std::fixed
              << std::setprecision(2) << r.mean_mm << " mm, worst segment " << r.max_mm << " mm\n";
  }
  if (options.reject == RejectMode::automatic) {
    std::cout << "rejected (example, segment) pairs: " << model.rejected.size()
              << (model.rejected.empty()
                      ? "\n"
                      : " (leave-one-out error of the robust fit > threshold)\n");
    for (const NegativeFinding& f : model.rejected) {
      std::cout << "  " << std::left << std::setw(26) << f.example_name << std::setw(16)
                << rig.segments[f.segment].name << std::right << std::fixed << std::setprecision(1)
                << f.loo_error_mm << " mm, " << f.rotation_deg << " deg (threshold "
                << f.threshold_mm << " mm)\n";
    }
  }
  return 0;
}

}  // namespace

const Command kCalibrateCommand = {
    "calibrate", "fit a hand model from the rig and its posture examples",
    "usage: glovebake calibrate HAND.json EXAMPLES.json -o MODEL.json\n"
    "                           [--method auto|coupled|kinematic|idw1|idw2|linear] [--reject "
    "auto|none]\n"
    "                           [--extrapolation extend|clamp] [--use NAME...] [--exclude "
    "NAME...]\n"
    "                           [--embed-meshes]\n\n"
    "Computes every example's per-segment transform relative to its parent (paper eq. 1-5) and\n"
    "writes the model: rig, reference markers, example tables (phi, q, t), method, sensor\n"
    "ranges, each example's rigid-fit residual, and the segments' mesh files as paths relative\n"
    "to the model (or the meshes themselves, with --embed-meshes).\n\n"
    "options:\n"
    "  -o, --output FILE  the model to write (.json)\n"
    "  --method M   completion method (default auto: per segment the best by leave-one-out\n"
    "               error of the paper's linear, the fitted-joint kinematic models and the\n"
    "               coupled models that add the sensors driving no segment, e.g. abduction;\n"
    "               see docs/method.md)\n"
    "  --reject R   auto (default): detect negative examples per segment (robust fit,\n"
    "               leave-one-out error) and leave them out of that segment's completion; lists\n"
    "               what was rejected and why. none: use every example (the paper's procedure)\n"
    "  --extrapolation E  glove values outside the examples' range: extend (default; each\n"
    "               method continues, kinematic along its tangent) or clamp (hold at the end)\n"
    "  --use NAME...      only these examples (names, space or comma separated)\n"
    "  --exclude NAME...  leave these examples out\n"
    "  --embed-meshes     put the segments' meshes into the model file (one file that travels\n"
    "                     alone, e.g. to a render farm; textured meshes are refused)\n\n"
    "example: glovebake calibrate hand/hand.json hand/examples.json -o model.json\n",
    run_calibrate};

}  // namespace glovebake::cli
