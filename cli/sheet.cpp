// glovebake sheet: a take at a glance, as one PNG.

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <thread>

#include "bake/take_sheet.h"
#include "cli/bake_options.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "cli/status_line.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "importers/read_camera.h"
#include "importers/read_model.h"

namespace glovebake::cli {
namespace {

int run_sheet(Args& args) {
  const auto out = args.option("--output", "-o");
  const auto camera = args.option("--camera");
  const auto count = args.number("--count");
  const auto spp = args.number("--spp");
  GivenBakeOptions given = read_stream_options(args);
  const auto files = args.positionals();
  args.finish();
  if (files.size() != 2) throw UsageError("expected MODEL.json TAKE.csv");
  if (!out) throw UsageError("missing -o SHEET.png");
  require_extension(*out, {".png"});
  if (given.roots.size() > 1) throw UsageError("--root: one root file for the one take");

  SheetRequest request;
  request.take = files[1];
  request.root = given.roots.empty() ? std::string() : given.roots[0];
  request.settings = std::move(given.settings);
  request.settings.threads = std::max(1u, std::thread::hardware_concurrency());
  request.count = whole_number_option(count, "--count", "frames", 1, 100, request.count);
  request.samples_per_pixel =
      whole_number_option(spp, "--spp", "samples per pixel", 1, 4096, request.samples_per_pixel);
  std::vector<std::filesystem::path> inputs(files.begin(), files.end());
  if (camera) inputs.emplace_back(*camera);
  check_output(*out, inputs);
  if (camera) request.camera = read_camera(*camera);

  StatusLine status;
  const HandModel model = apply_method(read_model(files[0]), request.settings);
  status.show("reading meshes");
  const std::vector<TriangleMesh> meshes = read_meshes(model.rig);
  status.show("drawing the sheet of " + files[1]);
  const SheetResult result = write_take_sheet(model, meshes, request, *out);
  status.clear();
  std::cout << "wrote " << *out << ": " << result.frames.size() << " of " << result.take_frames
            << " frames of " << result.take << " (" << result.fps << " Hz), "
            << (camera ? "through " + *camera : std::string("seen from above"))
            << ", and the driving sensors' curves\n";
  for (const auto& n : result.notes) std::cout << "note: " << n << "\n";
  for (const auto& w : result.warnings) std::cout << "warning: " << w << "\n";
  return 0;
}

}  // namespace

const Command kSheetCommand = {
    "sheet", "a take at a glance: evenly spaced frames over its sensor curves, as one PNG",
    std::string(
        "usage: glovebake sheet MODEL.json TAKE.csv -o SHEET.png [options]\n\n"
        "Poses the take as bake does (stream stage, world placement) and draws N evenly spaced\n"
        "frames (the first and the last included) in a grid, each labelled with its frame number\n"
        "and time, over a strip of the driving sensors' curves (each scaled to its own range)\n"
        "with the frames marked: for reviewing a take before baking or rendering it.\n\n"
        "options:\n"
        "  -o, --output FILE    the PNG to write (its folder must exist)\n"
        "  --camera FILE.json   see the hand through the studio camera (default: from above,\n"
        "                       framing the hand)\n"
        "  --count N            frames shown (default 12)\n"
        "  --spp N              samples per pixel (default 4)\n") +
        kTakeReadingUsage + kStreamOptionsUsage + kRootFileUsage + kRootOptionsUsage +
        "\nexample: glovebake sheet model.json hand/takes/fist_to_open.csv -o fist_to_open.png\n",
    run_sheet};

}  // namespace glovebake::cli
