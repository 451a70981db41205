#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <thread>

#include "cli/bake_options.h"
#include "cli/commands.h"
#include "cli/status_line.h"
#include "core/atomic_file.h"
#include "importers/read_model.h"

namespace glovebake::cli {
namespace {

int run_bake(Args& args) {
  auto out = args.option("--output", "-o");
  BakeRequest request;
  request.settings = read_bake_options(args).settings;
  request.settings.threads = std::max(1u, std::thread::hardware_concurrency());
  const bool timings = args.flag("--timings");
  auto files = args.positionals();
  args.finish();
  if (files.size() < 2) throw UsageError("expected MODEL.json TAKE.csv [TAKE2.csv ...]");
  if (!out) throw UsageError("missing -o OUT.glb|OUT.gltf");
  const std::string ext = std::filesystem::path(*out).extension().string();
  if (ext != ".glb" && ext != ".gltf") throw UsageError("output must end in .glb or .gltf");
  check_output(*out, std::vector<std::filesystem::path>(files.begin(), files.end()));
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
        "per take, named after it, keys at k / fps. The rest pose is reference pose 0. A status "
        "line\n"
        "on a terminal; at the end one summary line, then notes (repairs) and warnings.\n\n") +
        kTakeReadingUsage + kStreamOptionsUsage + kBakeOptionsUsage +
        "  --timings         print the wall time of each stage\n",
    run_bake};

}  // namespace glovebake::cli
