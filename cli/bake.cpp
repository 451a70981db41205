#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "animation/resample.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "core/errors.h"
#include "exporter/write_gltf.h"
#include "importers/model_file.h"
#include "importers/read_mesh.h"
#include "posing/pose.h"

namespace glovebake::cli {
namespace {

/// One status line on a terminal (rewritten in place); nothing when stderr is not a TTY.
class Progress {
 public:
  Progress() : tty_(::isatty(STDERR_FILENO) != 0) {}
  ~Progress() { done(); }
  void show(const std::string& text) {
    if (!tty_) return;
    std::cerr << "\r\033[K" << text << std::flush;
    shown_ = true;
  }
  void done() {
    if (shown_) std::cerr << "\r\033[K" << std::flush;
    shown_ = false;
  }

 private:
  bool tty_;
  bool shown_ = false;
};

std::string bar(std::size_t done, std::size_t total) {
  const int width = 30;
  const int filled = total ? int(width * done / total) : width;
  return "[" + std::string(filled, '#') + std::string(width - filled, '.') + "] " + std::to_string(done) + "/" +
         std::to_string(total);
}

std::string human_bytes(std::uintmax_t bytes) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1);
  if (bytes >= 1 << 20) {
    s << double(bytes) / double(1 << 20) << " MiB";
  } else {
    s << double(bytes) / 1024.0 << " KiB";
  }
  return s.str();
}

GltfOptions gltf_options(Args& args) {
  GltfOptions options;
  if (auto rig = args.option("--rig")) {
    if (*rig == "nodes") {
      options.rig = GltfOptions::Rig::nodes;
    } else if (*rig == "skin") {
      options.rig = GltfOptions::Rig::skin;
    } else {
      throw UsageError("--rig expects nodes or skin, got '" + *rig + "'");
    }
  }
  if (auto up = args.option("--up")) {
    if (*up == "z") {
      options.rig_up = GltfOptions::UpAxis::z_up;
    } else if (*up == "y") {
      options.rig_up = GltfOptions::UpAxis::y_up;
    } else {
      throw UsageError("--up expects z or y (the rig's up axis), got '" + *up + "'");
    }
  }
  options.draco = args.flag("--draco");
  const auto bits = [&](const char* name, int& target) {
    if (auto v = args.number(name)) {
      if (*v < 1 || *v > 30 || *v != std::floor(*v)) throw UsageError(std::string(name) + " expects 1..30");
      target = int(*v);
    }
  };
  bits("--position-bits", options.position_bits);
  bits("--normal-bits", options.normal_bits);
  bits("--uv-bits", options.uv_bits);
  return options;
}

std::vector<TriangleMesh> read_meshes(const HandRig& rig) {
  std::vector<TriangleMesh> meshes(rig.segments.size());
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    if (!rig.segments[n].mesh_path.empty()) meshes[n] = read_mesh(rig.segments[n].mesh_path, rig.mesh_units_to_mm);
  }
  return meshes;
}

int run_bake(Args& args) {
  const auto start = std::chrono::steady_clock::now();
  auto out = args.option("--output", "-o");
  auto fps_option = args.number("--fps");
  auto method = args.option("--method");
  const GltfOptions options = gltf_options(args);
  const bool timings = args.flag("--timings");
  auto files = args.positionals();
  args.finish();
  if (files.size() < 2) throw UsageError("expected MODEL.json TAKE.csv [TAKE2.csv ...]");
  if (!out) throw UsageError("missing -o OUT.glb|OUT.gltf");
  const std::string ext = std::filesystem::path(*out).extension().string();
  if (ext != ".glb" && ext != ".gltf") throw UsageError("output must end in .glb or .gltf");
  if (fps_option && *fps_option <= 0) throw UsageError("--fps expects a rate > 0");

  // Wall time per stage, for --timings (docs/performance.md).
  enum Stage { kModel, kMeshes, kParse, kResample, kPose, kRangeCheck, kWrite, kStages };
  static constexpr const char* kStageNames[kStages] = {"model", "meshes", "parse", "resample", "pose", "range check", "write"};
  double stage_s[kStages] = {};
  auto lap_start = std::chrono::steady_clock::now();
  const auto lap = [&](Stage stage) {
    const auto now = std::chrono::steady_clock::now();
    stage_s[stage] += std::chrono::duration<double>(now - lap_start).count();
    lap_start = now;
  };

  Progress progress;
  HandModel model = read_model(files[0]);
  if (method) {
    model.method = parse_method_option(method, model.method);
    model.completion = build_completion_model(model.rig, model.tables, model.method);
  }
  lap(kModel);
  progress.show("reading meshes");
  const std::vector<TriangleMesh> meshes = read_meshes(model.rig);
  lap(kMeshes);

  std::vector<PoseTrack> tracks;
  std::vector<std::string> warnings;
  std::size_t frames = 0;
  for (std::size_t i = 1; i < files.size(); ++i) {
    progress.show("posing " + bar(i - 1, files.size() - 1) + " " + files[i]);
    GloveTake take = read_take_for(model, files[i]);
    lap(kParse);
    const double fps = fps_option ? *fps_option : median_rate_hz(take);
    if (!(fps > 0)) throw InputError(files[i], "time", "cannot tell the take's rate (fewer than 2 distinct times); give --fps");
    GloveTake uniform = resample(take, fps);
    uniform.name = files[i];  // errors name the file
    lap(kResample);
    PoseTrack track = pose_take(model.rig, model.completion, uniform, fps);
    track.name = std::filesystem::path(files[i]).stem().string();
    lap(kPose);
    if (const std::size_t outside = count_out_of_range(model, uniform)) {
      warnings.push_back(track.name + ": " + std::to_string(outside) + " of " + std::to_string(uniform.frame_count()) +
                         " frames have sensor values outside the examples' range (extrapolated)");
    }
    frames += track.frame_count();
    tracks.push_back(std::move(track));
    lap(kRangeCheck);
  }
  progress.show("writing " + *out);
  const GltfSummary summary = write_gltf(*out, model.rig, meshes, tracks, options);
  progress.done();
  lap(kWrite);

  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  warnings.insert(warnings.end(), summary.warnings.begin(), summary.warnings.end());
  std::cout << "wrote " << *out << ": " << tracks.size() << (tracks.size() == 1 ? " take, " : " takes, ") << frames
            << " frames, " << summary.keys_written << " keys in " << summary.channels_written << " channels, "
            << human_bytes(summary.bytes_written) << ", " << std::fixed << std::setprecision(2) << seconds << " s"
            << (warnings.empty() ? "" : ", " + std::to_string(warnings.size()) + " warnings") << "\n";
  for (const auto& w : warnings) std::cout << "warning: " << w << "\n";
  if (timings) {
    std::cout << "timings:" << std::setprecision(3);
    for (int stage = 0; stage < kStages; ++stage) std::cout << (stage ? ", " : " ") << kStageNames[stage] << " " << stage_s[stage] << " s";
    std::cout << "\n";
  }
  return 0;
}

}  // namespace

const Command kBakeCommand = {
    "bake", "bake glove takes into an animated glTF of the measured hand",
    "usage: glovebake bake MODEL.json TAKE.csv [TAKE2.csv ...] -o OUT.glb|OUT.gltf\n"
    "                      [--fps HZ] [--method idw1|idw2|linear] [--rig nodes|skin] [--up z|y]\n"
    "                      [--draco [--position-bits 14] [--normal-bits 10] [--uv-bits 12]]\n\n"
    "One node per segment (the rig tree) with its measured mesh, in metres, +Y up; one animation\n"
    "per take, named after it, keys at k / fps. The rest pose is reference pose 0.\n"
    "  --fps     key rate (default: each take's own median rate; takes are resampled to it)\n"
    "  --rig     nodes (default) or skin: one skinned mesh with a joint per segment\n"
    "  --up      the rig's up axis: z (default, converted to glTF +Y up) or y\n"
    "  --draco   KHR_draco_mesh_compression with the given quantisation bits\n"
    "  --timings print the wall time of each stage (model, meshes, parse, resample, pose, range\n"
    "            check, write)\n",
    run_bake};

}  // namespace glovebake::cli
