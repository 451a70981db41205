#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "cli/commands.h"
#include "cli/common.h"
#include "evaluation/evaluate.h"
#include "exporter/blender_script.h"
#include "exporter/write_model.h"
#include "importers/read_hand.h"
#include "samples/sample_hand.h"

namespace glovebake::cli {
namespace {

int run_demo(Args& args) {
  const std::filesystem::path out = args.option("--output", "-o").value_or("glovebake-demo");
  const bool overwrite = args.flag("--overwrite");
  auto rest = args.positionals();
  args.finish();
  if (!rest.empty()) throw UsageError("unexpected argument '" + rest[0] + "'");
  refuse_existing(out,
                  {"sample/hand.json", "sample/examples.json", "model.json", "fist_to_open.glb",
                   "fist_to_open_placed.glb", "glovebake_import.py"},
                  overwrite);

  // The demo goes through the files, as a user would: write the sample, read it back.
  const auto sample_dir = out / "sample";
  std::cout << "1. sample hand          -> " << sample_dir.string() << "\n";
  write_sample_hand(sample_dir, SampleOptions{});
  const HandRig rig = read_hand(sample_dir / "hand.json");
  const ExampleSet examples = read_examples(sample_dir / "examples.json", rig);
  const ExampleSet eval = read_examples(sample_dir / "eval" / "eval.json", rig);

  const CalibrateOptions options = default_calibrate_options();  // what calibrate does
  const HandModel model = calibrate(rig, examples.examples, options);
  const auto model_path = out / "model.json";
  write_model(model_path, model);
  std::cout << "2. calibrated model     -> " << model_path.string() << " ("
            << examples.examples.size() << " examples, method " << method_name(model.method) << ", "
            << model.rejected.size() << " (example, segment) pairs rejected)\n";

  const auto results = evaluate(rig, examples.examples, eval.examples);
  std::cout << "3. evaluation posture   marker error (mm):";
  for (const auto& r : results) {
    std::cout << "  " << method_name(r.method) << " mean " << std::fixed << std::setprecision(2)
              << r.error.mean_mm << " max " << r.error.max_mm;
  }
  std::cout << "\n";

  // 4. The main job: bake the take, exactly as `glovebake bake` does.
  const auto glb = out / "fist_to_open.glb";
  Args bake_args({(out / "model.json").string(),
                  (sample_dir / "takes" / "fist_to_open.csv").string(), "-o", glb.string()});
  std::cout << "4. baked animation      -> ";
  std::cout.flush();
  int status = kBakeCommand.run(bake_args);
  if (status != 0) return status;

  // 5. World placement: the same take with the forearm the studio's optical system tracked.
  const auto placed = out / "fist_to_open_placed.glb";
  char offset[32];
  std::snprintf(offset, sizeof offset, "%g", SampleHand::kRootLeadSeconds);
  Args placed_args({(out / "model.json").string(),
                    (sample_dir / "takes" / "fist_to_open.csv").string(), "--root",
                    (sample_dir / "roots" / "fist_to_open.trc").string(), "--root-offset", offset,
                    "-o", placed.string()});
  std::cout << "5. at the tracked wrist -> ";
  std::cout.flush();
  status = kBakeCommand.run(placed_args);
  if (status != 0) return status;
  // 6. The Blender import script: the take's frame rate and range, Debian's workarounds.
  const auto script = out / "glovebake_import.py";
  write_blender_import_script(script);
  std::cout << "6. Blender import script -> " << script.string() << "\n";
  std::cout << "\nopen " << std::filesystem::absolute(glb).lexically_normal().string()
            << " in any glTF viewer, or in Blender at the take's frame rate and range (the\n"
            << "script sets them, which Blender's importer does not):\n  "
            << blender_command(script, glb) << "\n"
            << "demo output is in " << std::filesystem::absolute(out).lexically_normal().string()
            << "\n";
  return 0;
}

}  // namespace

const Command kDemoCommand = {
    "demo", "run the main job on the bundled sample hand",
    "usage: glovebake demo [-o DIR] [--overwrite]\n\n"
    "Writes the sample hand, calibrates a model from its 16 posture examples exactly as\n"
    "`glovebake calibrate` does by default, evaluates it on the held-out evaluation posture,\n"
    "bakes the fist-to-open take into fist_to_open.glb and, placed at the forearm an optical\n"
    "system tracked (world placement, docs/world.md), into fist_to_open_placed.glb, writes the\n"
    "Blender import script (glovebake blender-script), says where everything is and prints the\n"
    "Blender command line that opens the take at its frame rate and range.\n\n"
    "options:\n"
    "  -o, --output DIR  the output folder (default ./glovebake-demo; created)\n"
    "  --overwrite       replace a demo already in DIR (without it, an existing one is an "
    "error)\n\n"
    "example: glovebake demo -o demo\n",
    run_demo};

}  // namespace glovebake::cli
