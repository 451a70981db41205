#include "bake/batch.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>

#include "cli/bake_options.h"
#include "cli/batch_farm.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "cli/status_line.h"
#include "core/atomic_file.h"
#include "importers/read_model.h"

namespace glovebake::cli {
namespace {

std::string clock_text(double seconds) {
  const auto s = static_cast<long long>(std::max(0.0, seconds) + 0.5);
  std::ostringstream out;
  if (s >= 3600)
    out << s / 3600 << ":" << std::setw(2) << std::setfill('0') << (s / 60) % 60;
  else
    out << s / 60;
  out << ":" << std::setw(2) << std::setfill('0') << s % 60;
  return out.str();
}

int run_batch(Args& args) {
  auto out_dir = args.option("--output", "-o");
  auto jobs_option = args.number("--jobs", "-j");
  auto format = args.option("--format");
  BatchRequest request;
  request.force = args.flag("--force");
  auto root_dir = args.option("--root-dir");
  auto report = args.option("--report");
  const bool render = args.flag("--render");
  const auto frames = args.option("--frames");
  const auto spp = args.number("--spp");
  const bool preview = args.flag("--preview");
  const FarmOptions farm = read_farm_options(args);
  GivenBakeOptions given = read_bake_options(args);
  if (!render && (frames || spp || preview))
    throw UsageError(std::string(frames ? "--frames"
                                 : spp  ? "--spp"
                                        : "--preview") +
                     " is for --render (a batch of renders)");
  if (!render && farm.frames_per_task)
    throw UsageError("--frames-per-task is for --render (a render's frames split into tasks)");
  if (render) {
    for (const char* bake_only :
         {"--tolerance-mm", "--rig", "--up", "--draco", "--position-bits", "--normal-bits",
          "--uv-bits", "--embed-buffers", "--format", "--no-frame-tables"}) {
      for (const GivenOption& option : args.given()) {
        if (option.name == bake_only)
          throw UsageError(std::string(bake_only) + " is for bakes; --render writes EXR frames");
      }
    }
    if (!given.settings.gltf.camera)
      throw UsageError("--render needs --camera camera.json (the studio camera)");
    BatchRender& r = request.render.emplace();
    r.camera = *given.settings.gltf.camera;
    given.settings.gltf.camera.reset();
    r.render.samples_per_pixel = whole_number_option(spp, "--spp", "samples per pixel", 1, 4096,
                                                     RenderSettings{}.samples_per_pixel);
    if (frames) r.frames = parse_frame_range(*frames, "--frames");
    r.preview = preview;
  }
  if (!given.roots.empty())
    throw UsageError("batch pairs takes with root files by name: --root-dir DIR, not --root");
  request.settings = std::move(given.settings);
  request.signature = std::move(given.signature);
  if (root_dir) request.root_dir = *root_dir;
  auto files = args.positionals();
  args.finish();
  if (files.size() != 2) throw UsageError("expected MODEL.json TAKES_DIR_OR_GLOB");
  if (!out_dir) throw UsageError("missing -o OUT_DIR");
  request.extension = format ? "." + *format : ".glb";
  if (request.extension != ".glb" && request.extension != ".gltf")
    throw UsageError("--format expects glb or gltf");
  if (request.extension == ".glb" && request.settings.gltf.embed_buffers)
    throw UsageError("--embed-buffers is for --format gltf (a .glb holds its buffer anyway)");
  request.jobs = std::max(1u, std::thread::hardware_concurrency());
  if (jobs_option) {
    if (*jobs_option < 1 || *jobs_option != std::floor(*jobs_option))
      throw UsageError("-j expects a whole number >= 1");
    request.jobs = unsigned(*jobs_option);
  }

  if (report && farm.mode)
    throw UsageError("--report: a farm's tasks write their own parts, the merge the report");
  if (report) request.report = *report;

  for (const GivenOption& option : args.given()) {
    if (option.name == "--camera" || option.name == "--columns" ||
        option.name == "--root-transform")
      request.inputs.insert(request.inputs.end(), option.values.begin(), option.values.end());
  }
  request.model_path = files[0];
  const HandModel model = apply_method(read_model(request.model_path), request.settings);
  if (request.render) request.settings.gltf.camera.reset();  // the render's, not a node
  std::vector<TriangleMesh> meshes;
  if (!farm.mode) meshes = read_meshes(model.rig);  // on a farm, the tasks read them
  request.takes = find_takes(files[1]);
  request.out_dir = *out_dir;
  if (farm.mode) return run_farm(args, farm, std::move(request), files[1], model);

  StatusLine status;
  const auto show_status = [&](std::size_t finished, std::size_t failed, std::size_t to_bake,
                               double eta_s) {
    std::string line = "batch " + progress_bar(finished, to_bake) + " takes";
    if (failed) line += ", " + std::to_string(failed) + " failed";
    if (eta_s >= 0) line += ", ETA " + clock_text(eta_s);
    status.show(line);
  };
  BatchEvents events;
  events.started = [&](std::span<const BatchEntry> entries, std::size_t to_bake, unsigned workers) {
    std::cout << "batch: " << entries.size() << (entries.size() == 1 ? " take, " : " takes, ")
              << to_bake << (request.render ? " to render, " : " to bake, ")
              << entries.size() - to_bake << " up to date, " << workers
              << (workers == 1 ? " worker\n" : " workers\n");
    show_status(0, 0, to_bake, -1.0);
    set_interrupt_message("batch: 0 of " + std::to_string(to_bake) +
                          " takes finished; the same command starts again");
  };
  events.finished = [&](const BatchEntry& e, std::size_t finished, std::size_t failed,
                        std::size_t to_bake, double eta_s) {
    status.clear();
    if (e.status == "ok") {
      std::cout << "batch: ok " << e.take << " -> " << e.output << " (" << e.frames << " frames, ";
      if (request.render)
        std::cout << "frames " << e.frame_range << ", ";
      else
        std::cout << e.keys << " keys, ";
      std::cout << human_bytes(e.bytes) << ", " << e.warnings.size()
                << (e.warnings.size() == 1 ? " warning)\n" : " warnings)\n");
    } else {
      std::cout << "batch: FAILED " << e.take << ": " << e.error << "\n";
    }
    std::cout.flush();
    set_interrupt_message("batch: " + std::to_string(finished) + " of " + std::to_string(to_bake) +
                          " takes finished (" + (request.out_dir / "batch-report.json").string() +
                          "); the same command resumes with the rest");
    show_status(finished, failed, to_bake, eta_s);
  };
  events.warning = [&](const std::string& warning) {
    status.clear();
    std::cerr << "glovebake batch: warning: " << warning << "\n";
  };
  const BatchResult result = run_batch(model, meshes, request, events);
  status.clear();
  std::cout << "batch: " << result.baked << (request.render ? " rendered, " : " baked, ")
            << result.up_to_date << " up to date, " << result.failed << " failed in " << std::fixed
            << std::setprecision(1) << result.seconds << " s; report " << result.report.string()
            << "\n";
  return result.failed ? 3 : 0;
}

}  // namespace

const Command kBatchCommand = {
    "batch", "bake every take of a folder or glob, in parallel, resumably",
    std::string(
        "usage: glovebake batch MODEL.json TAKES_DIR_OR_GLOB -o OUT_DIR [-j N] [--format "
        "glb|gltf]\n"
        "                       [--force] [--farm slurm|tasks|merge [farm options]] [bake "
        "options]\n\n"
        "Bakes each take (a folder's *.csv, or the files a quoted glob matches) to "
        "OUT_DIR/<take>.glb\n"
        "with N workers (default: all cores). A take whose output is newer than the take and the\n"
        "model, baked with the same options (OUT_DIR/batch-report.json), is skipped: re-running "
        "after\n"
        "an interruption only bakes what is left. A take that fails is reported and the others\n"
        "go on; the exit code is 3 when any failed. The report lists per take: status, error,\n"
        "frames, keys, bytes, seconds, notes and warnings.\n"
        "With --render each take is rendered as 'glovebake render' does, into\n"
        "OUT_DIR/<take>/<take>.<frame>.exr; a take is up to date when every frame is there and\n"
        "newer than the take and the model.\n"
        "On a farm (--farm) every take is a task of its own (a render: every --frames-per-task\n"
        "frames), the same resumable batch of that one take run on a node, writing\n"
        "OUT_DIR/farm/parts/task-N.json; the merge makes the report of the parts. Running the\n"
        "same command again submits only what is not up to date.\n\n"
        "options:\n"
        "  -o, --output DIR  the output folder (created)\n"
        "  -j, --jobs N      parallel workers (default: every core)\n"
        "  --format glb|gltf the output file type (default glb)\n"
        "  --force           bake every take again, also those up to date\n"
        "render (docs/render.md):\n"
        "  --render          render each take through --camera instead of baking it\n"
        "  --frames A:B:STEP output frames A to B inclusive, every STEP-th (default: all)\n"
        "  --spp N           samples per pixel (default 16)\n"
        "  --preview         also write each frame's comp preview over grey (PNG)\n") +
        kFarmUsage + "bake options:\n" + kTakeReadingUsage + kStreamOptionsUsage +
        kBakeOptionsUsage + "world placement (docs/world.md):\n" + kRootOptionsUsage +
        "  --root-dir DIR    each take's root file: DIR/<take>.trc, .c3d or .csv (one per take)\n"
        "\nexample: glovebake batch model.json hand/takes -o baked -j 2 --tolerance-mm 0.5\n"
        "example: glovebake batch model.json hand/takes -o baked --farm slurm --wait\n"
        "example: glovebake batch model.json hand/takes -o frames --render --camera "
        "hand/camera.json --frames 0:479:8\n",
    run_batch};

}  // namespace glovebake::cli
