#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <thread>

#include "cli/bake_options.h"
#include "cli/commands.h"
#include "cli/status_line.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "importers/read_model.h"

namespace glovebake::cli {
namespace {

int run_bake(Args& args) {
  auto out = args.option("--output", "-o");
  BakeRequest request;
  GivenBakeOptions given = read_bake_options(args);
  request.settings = std::move(given.settings);
  request.roots = std::move(given.roots);
  request.settings.threads = std::max(1u, std::thread::hardware_concurrency());
  const bool timings = args.flag("--timings");
  auto files = args.positionals();
  args.finish();
  if (files.size() < 2) throw UsageError("expected MODEL.json TAKE.csv [TAKE2.csv ...]");
  if (!out) throw UsageError("missing -o OUT.glb|OUT.gltf");
  const std::string ext = std::filesystem::path(*out).extension().string();
  if (ext != ".glb" && ext != ".gltf") throw UsageError("output must end in .glb or .gltf");
  if (ext == ".glb" && request.settings.gltf.embed_buffers)
    throw UsageError("--embed-buffers is for .gltf output (a .glb holds its buffer anyway)");
  if (!request.roots.empty() && request.roots.size() != files.size() - 1) {
    throw UsageError("--root: " + std::to_string(request.roots.size()) + " root files for " +
                     std::to_string(files.size() - 1) + " takes (one per take, in order)");
  }
  std::vector<std::filesystem::path> inputs(files.begin(), files.end());
  inputs.insert(inputs.end(), request.roots.begin(), request.roots.end());
  check_output(*out, inputs);
  for (std::size_t i = 1; i < files.size(); ++i) {
    if (std::filesystem::is_directory(files[i]))  // the reader would say so; this says what to do
      throw InputError(files[i], "",
                       "is a directory, not a take (glovebake batch MODEL.json " + files[i] +
                           " -o OUT_DIR bakes every take in it)");
  }
  set_interrupt_message("nothing was written to " + *out);

  StatusLine status;
  const HandModel model = apply_method(read_model(files[0]), request.settings);
  status.show("reading meshes");
  const std::vector<TriangleMesh> meshes = read_meshes(model.rig);
  request.takes.assign(files.begin() + 1, files.end());
  request.output = *out;
  const BakeResult result = bake_takes(
      model, meshes, request, [&](const BakeProgress& p) { status.show(progress_text(p)); });
  status.clear();

  std::cout << "wrote " << *out << ": " << summary_line(result) << "\n";
  for (const auto& n : result.notes) std::cout << "note: " << n << "\n";
  for (const auto& w : result.warnings) std::cout << "warning: " << w << "\n";
  if (timings) {
    std::cout << "timings:" << std::setprecision(3);
    for (std::size_t i = 0; i < result.stage_seconds.size(); ++i) {
      std::cout << (i ? ", " : " ") << result.stage_seconds[i].first << " "
                << result.stage_seconds[i].second << " s";
    }
    std::cout << "\n";
  }
  return 0;
}

}  // namespace

const Command kBakeCommand = {
    "bake", "bake glove takes into an animated glTF of the measured hand",
    std::string(
        "usage: glovebake bake MODEL.json TAKE.csv [TAKE2.csv ...] -o OUT.glb|OUT.gltf "
        "[options]\n\n"
        "One node per segment (the rig tree) with its measured mesh, in metres, +Y up; one "
        "animation\n"
        "per take, named after its file (takes with the same file name in different folders get\n"
        "the folder as a prefix: a/take.csv, b/take.csv -> a_take, b_take), keys at k / fps. The\n"
        "rest pose is reference pose 0. A status line on a terminal; at the end one summary line,\n"
        "then notes (repairs) and warnings. A folder of takes: glovebake batch.\n\n"
        "options:\n"
        "  -o, --output FILE the .glb or .gltf to write (its folder must exist)\n") +
        kTakeReadingUsage + kStreamOptionsUsage + kBakeOptionsUsage + kRootFileUsage +
        kRootOptionsUsage +
        "  --timings         print the wall time of each stage\n\n"
        "example: glovebake bake model.json hand/takes/fist_to_open.csv -o hand.glb\n",
    run_bake};

}  // namespace glovebake::cli
