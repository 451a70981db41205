// glovebake render: a glove take ray-traced through the studio camera into one multi-channel
// EXR per frame (beauty, depth, normals, motion vectors, Cryptomatte), for compositing.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "bake/render_take.h"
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

int run_render(Args& args) {
  const auto out = args.option("--output", "-o");
  const auto camera_file = args.option("--camera");
  const auto frames = args.option("--frames");
  const auto spp = args.number("--spp");
  const auto plate = args.option("--plate");
  const auto plate_fps = args.number("--plate-fps");
  const auto plate_offset = args.number("--plate-offset");
  const bool preview = args.flag("--preview");
  GivenBakeOptions given = read_stream_options(args);
  const auto files = args.positionals();
  args.finish();
  if (files.size() != 2) throw UsageError("expected MODEL.json TAKE.csv");
  if (!out) throw UsageError("missing -o DIR (the folder for the frames)");
  if (!camera_file) throw UsageError("missing --camera camera.json (the studio camera)");
  if (given.roots.size() > 1) throw UsageError("--root: one root file for the one take");
  const int samples = whole_number_option(spp, "--spp", "samples per pixel", 1, 4096,
                                          RenderSettings{}.samples_per_pixel);

  if (!plate && (plate_fps || plate_offset))
    throw UsageError(std::string(plate_fps ? "--plate-fps" : "--plate-offset") +
                     " is for --plate (the plate's rate and its time in the take)");
  if (plate && !plate_fps) throw UsageError("--plate needs --plate-fps HZ (the plate's rate)");
  if (plate_fps && !(*plate_fps > 0)) throw UsageError("--plate-fps: a rate above 0 Hz");

  RenderRequest request;
  if (plate) {
    request.plate = *plate;
    request.plate_fps = *plate_fps;
    request.plate_offset_s = plate_offset.value_or(0.0);
  }
  request.preview = preview;
  request.take = files[1];
  request.root = given.roots.empty() ? std::string() : given.roots[0];
  request.settings = std::move(given.settings);
  request.settings.threads = std::max(1u, std::thread::hardware_concurrency());
  if (frames) request.frames = parse_frame_range(*frames, "--frames");
  request.render.samples_per_pixel = samples;
  request.output_dir = *out;
  std::error_code ec;
  if (std::filesystem::exists(*out, ec) && !std::filesystem::is_directory(*out, ec))
    throw OutputError(*out, "is not a folder (-o names the folder the frames go into)");
  if (!std::filesystem::exists(*out, ec) && !std::filesystem::create_directory(*out, ec))
    throw OutputError(*out, "cannot create the folder: " + ec.message());
  request.camera = read_camera(*camera_file);
  set_interrupt_message("frames written so far in " + *out +
                        " are whole; the one in progress was not kept");

  StatusLine status;
  const HandModel model = apply_method(read_model(files[0]), request.settings);
  status.show("reading meshes");
  const std::vector<TriangleMesh> meshes = read_meshes(model.rig);
  status.show("posing " + files[1]);
  const auto start = std::chrono::steady_clock::now();
  const RenderResult result = render_take(model, meshes, request, [&](const RenderProgress& p) {
    status.show("rendering " + progress_bar(p.done, p.total));
  });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  status.clear();

  std::cout << "wrote " << result.files.size() << (result.files.size() == 1 ? " frame" : " frames")
            << " of " << result.take << " to " << *out << " (";
  if (result.files.size() == 1)
    std::cout << result.files[0].filename().string();
  else
    std::cout << result.files.front().filename().string() << " ... "
              << result.files.back().filename().string();
  std::cout << "): " << request.camera.width << "x" << request.camera.height << ", "
            << request.render.samples_per_pixel << " spp, " << result.fps << " Hz, "
            << human_bytes(result.bytes) << ", " << std::fixed << std::setprecision(1) << seconds
            << " s (" << std::setprecision(3) << seconds / double(result.files.size())
            << " s per frame)\n";
  std::cout.unsetf(std::ios::floatfield);
  if (!result.previews.empty())
    std::cout << "comp previews " << (plate ? "over the plate" : "over grey") << ": "
              << result.previews.front().filename().string()
              << (result.previews.size() > 1 ? " ... " + result.previews.back().filename().string()
                                             : std::string())
              << "\n";
  for (const auto& n : result.notes) std::cout << "note: " << n << "\n";
  for (const auto& w : result.warnings) std::cout << "warning: " << w << "\n";
  return 0;
}

}  // namespace

const Command kRenderCommand = {
    "render", "ray-trace a take through the studio camera into EXR frames for compositing",
    std::string(
        "usage: glovebake render MODEL.json TAKE.csv --camera camera.json -o DIR [options]\n\n"
        "Poses every frame of the take at its key rate (the stream stage as bake runs it; frame\n"
        "k is at time k / fps, as predict numbers them; full-rate poses, never reduced keys) and\n"
        "ray-traces the measured hand through the studio camera, lens distortion included, so\n"
        "the mattes line up with the filmed plate. One EXR per frame, DIR/<take>.<frame>.exr:\n"
        "RGBA (premultiplied, linear Rec.709, a neutral skin shading), Z (camera depth in\n"
        "metres, +inf where there is no surface), N (camera-space normals), forward/backward\n"
        "(motion vectors in pixels) and Cryptomatte layers CryptoSegment00-02 with the segment\n"
        "names in the manifest. docs/render.md has the channels and the header.\n\n"
        "options:\n"
        "  -o, --output DIR     the folder for the frames (created if missing)\n"
        "  --camera FILE.json   the studio camera (glovebake-camera/1) the frames are seen "
        "through\n"
        "  --frames A:B:STEP    output frames A to B inclusive, every STEP-th (default: all)\n"
        "  --spp N              samples per pixel (default 16; a square number is a jittered\n"
        "                       grid) where the pixel's neighbourhood changes segment, coverage,\n"
        "                       depth or normal; elsewhere its centre ray stands for it\n"
        "  --plate PATTERN      the filmed plate's frames, e.g. plate.%04d.jpg (any format\n"
        "                       OpenImageIO reads, the camera's image size): the output frames\n"
        "                       become the plate's, each with a comp preview "
        "DIR/<take>.<frame>.png\n"
        "  --plate-fps HZ       the plate's frame rate (needed with --plate)\n"
        "  --plate-offset S     plate frame n is at take time S + n / plate-fps (default 0)\n"
        "  --preview            also write the comp preview without a plate (over grey)\n") +
        kTakeReadingUsage + kStreamOptionsUsage + kRootFileUsage + kRootOptionsUsage +
        "\nexample: glovebake render model.json hand/takes/fist_to_open.csv --camera "
        "hand/camera.json -o frames --frames 0:100:10\n",
    run_render};

}  // namespace glovebake::cli
