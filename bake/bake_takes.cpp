#include "bake/bake_takes.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "animation/reduce_keys.h"
#include "bake/frame_tables.h"
#include "bake/prepare_take.h"
#include "core/camera.h"
#include "core/errors.h"
#include "exporter/estimate_pivots.h"
#include "importers/read_mesh.h"
#include "posing/pose.h"

namespace glovebake {
namespace {

// A take posed block by block as the exporter reads it.
class PosingReader final : public MotionReader {
 public:
  PosingReader(const HandModel& model, const GloveTake& take, std::span<const RigidMotion> roots)
      : poser_(model.rig, model.completion),
        take_(take),
        roots_(roots),
        rows_(TakePoser::kBlockFrames * model.rig.segments.size()) {}
  std::span<const RigidMotion> read(std::size_t begin) override {
    const std::size_t n = poser_.pose(take_, begin, rows_, roots_);
    return std::span<const RigidMotion>(rows_).first(n * (rows_.size() / TakePoser::kBlockFrames));
  }

 private:
  TakePoser poser_;
  const GloveTake& take_;
  std::span<const RigidMotion> roots_;
  std::vector<RigidMotion> rows_;
};

// Wall time per stage, lap by lap.
class StageClock {
 public:
  explicit StageClock(std::vector<std::string> names) : last_(std::chrono::steady_clock::now()) {
    for (std::string& name : names) seconds_.emplace_back(std::move(name), 0.0);
  }
  void lap(std::size_t stage) {
    const auto now = std::chrono::steady_clock::now();
    seconds_[stage].second += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }
  const std::vector<std::pair<std::string, double>>& seconds() const { return seconds_; }

 private:
  std::chrono::steady_clock::time_point last_;
  std::vector<std::pair<std::string, double>> seconds_;
};

std::string jitter_note(const std::string& take, double jitter_mm, double tolerance_mm) {
  std::ostringstream note;
  note << std::setprecision(2) << take << ": the animation jitters by " << jitter_mm
       << " mm from frame to frame (median), more than --tolerance-mm " << tolerance_mm
       << ", so the keys follow the noise; smoothing first (e.g. --smooth 4,0.01) makes the file "
          "much smaller";
  return note.str();
}

// The animations' names: each take's file stem; takes that share a stem get their folder's
// name in front (a/take.csv, b/take.csv -> a_take, b_take), so a Blender user tells the actions
// apart (Blender itself would call them take and take.001). Still equal (the same file twice,
// or two folders of the same name): a SettingsError naming both, before any work.
std::vector<std::string> animation_names(const std::vector<std::string>& takes) {
  namespace fs = std::filesystem;
  std::vector<std::string> names;
  std::map<std::string, int> uses;
  for (const std::string& take : takes) ++uses[names.emplace_back(fs::path(take).stem().string())];
  for (std::size_t i = 0; i < takes.size(); ++i) {
    if (uses[names[i]] < 2) continue;
    const fs::path folder = fs::absolute(takes[i]).lexically_normal().parent_path().filename();
    if (!folder.empty()) names[i] = folder.string() + "_" + names[i];
  }
  std::map<std::string, std::size_t> first;
  for (std::size_t i = 0; i < takes.size(); ++i) {
    const auto [at, inserted] = first.emplace(names[i], i);
    if (!inserted) {
      throw SettingsError("takes " + takes[at->second] + " and " + takes[i] +
                          " would both become animation '" + names[i] +
                          "': give each take once, or rename one");
    }
  }
  return names;
}

}  // namespace

HandModel apply_method(HandModel model, const BakeSettings& settings) {
  if (settings.method && *settings.method != model.method) {
    model.method = *settings.method;
    model.completion = build_completion_model(model.rig, model.tables, model.method);
  }
  return model;
}

std::vector<TriangleMesh> read_meshes(const HandRig& rig) {
  std::vector<TriangleMesh> meshes(rig.segments.size());
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    if (rig.segments[n].embedded_mesh) {  // checked by read_model
      meshes[n] = *rig.segments[n].embedded_mesh;
      continue;
    }
    const std::string& path = rig.segments[n].mesh_path;
    if (path.empty()) continue;
    meshes[n] = read_mesh(path, rig.mesh_units_to_mm);
    // Binary formats carry any float: what the exporter would refuse later is refused here,
    // when calibrate or a bake first reads the mesh.
    const TriangleMesh& mesh = meshes[n];
    for (std::size_t v = 0; v < mesh.positions_mm.size(); ++v) {
      if (!mesh.positions_mm[v].allFinite())
        throw InputError(path, "vertex " + std::to_string(v), "non-finite position");
    }
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      for (const std::uint32_t i : mesh.triangles[t]) {
        if (i >= mesh.positions_mm.size())
          throw InputError(path, "triangle " + std::to_string(t),
                           "vertex index " + std::to_string(i) + " is out of range (" +
                               std::to_string(mesh.positions_mm.size()) + " vertices)");
      }
    }
  }
  return meshes;
}

BakeResult bake_takes(const HandModel& model, std::span<const TriangleMesh> meshes,
                      const BakeRequest& request, const BakeProgressFn& progress) {
  using Stage = BakeProgress::Stage;
  const auto start = std::chrono::steady_clock::now();
  const BakeSettings& settings = request.settings;
  const std::vector<std::string>& takes = request.takes;
  const std::filesystem::path& out = request.output;
  const bool streamed = settings.tolerance_mm <= 0;
  // A reduced bake poses each take twice as it reduces it (reduce_keys reads its stream twice)
  // and writes the selected keys: neither holds the posed track.
  StageClock clock(streamed ? std::vector<std::string>{"read + stream", "pose + write"}
                            : std::vector<std::string>{"read + stream", "pose + reduce", "write"});
  const auto tell = [&](BakeProgress p) {
    if (progress) progress(p);
  };

  if (!request.roots.empty() && request.roots.size() != takes.size()) {
    throw SettingsError("--root: " + std::to_string(request.roots.size()) + " root files for " +
                        std::to_string(takes.size()) + " takes (one per take, in order)");
  }
  const std::vector<std::string> names = animation_names(takes);
  BakeResult result;
  std::vector<PreparedTake> prepared(takes.size());
  for (std::size_t i = 0; i < takes.size(); ++i) {
    tell({Stage::reading, takes[i], i + 1, takes.size(), 0, 0});
    prepared[i] = prepare_take(model, takes[i], settings.stream, settings.rezero_example,
                               settings.threads, settings.reading);
    if (prepared[i].name != names[i]) {  // the notes name the take as its animation is named
      for (std::vector<std::string>* lines : {&prepared[i].notes, &prepared[i].warnings}) {
        for (std::string& line : *lines) {
          if (line.rfind(prepared[i].name + ":", 0) == 0)
            line = names[i] + line.substr(prepared[i].name.size());
        }
      }
      prepared[i].name = names[i];
    }
    place_take(model.rig, takes[i], request.roots.empty() ? std::string() : request.roots[i],
               settings.root, prepared[i]);
    result.notes.insert(result.notes.end(), prepared[i].notes.begin(), prepared[i].notes.end());
    result.warnings.insert(result.warnings.end(), prepared[i].warnings.begin(),
                           prepared[i].warnings.end());
    result.frames += prepared[i].take.uniform.frame_count();
    clock.lap(0);
  }
  result.takes = takes.size();

  GltfOptions gltf = settings.gltf;
  gltf.threads = std::max(1u, settings.threads);
  const KeyProgressFn writing = [&](std::size_t done, std::size_t total) {
    tell({Stage::writing, out.string(), 0, 0, done, total});
  };
  // The node origins: functional joint centres over an even sample of every take's frames
  // (posed first). A reduction must see the origins the file will use.
  std::vector<TakeStream> streams;
  const std::optional<SpreadModel> spread =
      settings.frame_tables ? std::optional(spread_model(model)) : std::nullopt;
  for (const PreparedTake& take : prepared) {
    const GloveTake& glove = take.take.uniform;
    const std::span<const RigidMotion> roots = take.root_motions;
    streams.push_back(TakeStream{
        take.name,
        take.take.fps,
        glove.frame_count(),
        [&model, &glove, roots] { return std::make_unique<PosingReader>(model, glove, roots); },
        {},
        spread ? frame_tables(model, *spread, glove, std::max(1u, settings.threads))
               : std::vector<FrameTable>{},
        {}});
    if (spread) result.notes.push_back(spread_note(take.name, streams.back().tables.back()));
    if (gltf.camera && gltf.camera->track) {  // on the take's own clock, as root files
      for (std::size_t k = 0; k < glove.frame_count(); ++k)
        streams.back().camera_poses.push_back(camera_pose_for_frame(
            *gltf.camera, take.take.start_s + double(k) / take.take.fps, long(k)));
    }
  }
  if (streamed) tell({Stage::writing, out.string(), 0, 0, 0, 0});
  const std::vector<Eigen::Vector3d> pivots_mm = estimate_pivots_mm(model.rig, streams);
  if (!streamed) {
    for (std::size_t i = 0; i < streams.size(); ++i) {
      TakeStream& stream = streams[i];
      tell({Stage::reducing, stream.name, 0, 0, 0, 0});
      const auto reducing = [&](std::size_t done, std::size_t total) {
        tell({Stage::reducing, stream.name, 0, 0, done, total});
      };
      KeyReduction reduction =
          reduce_keys(stream, model.rig, pivots_mm, settings.tolerance_mm, meshes,
                      progress ? reducing : std::function<void(std::size_t, std::size_t)>{},
                      std::max(1u, settings.threads));
      result.keys_full += reduction.keys_before;
      result.max_reduction_error_mm =
          std::max(result.max_reduction_error_mm, reduction.max_error_mm);
      if (reduction.jitter_mm > settings.tolerance_mm)
        result.notes.push_back(
            jitter_note(stream.name, reduction.jitter_mm, settings.tolerance_mm));
      stream.keys = std::move(reduction.segments);
      // The keys hold their values, so the writer poses nothing: the take's glove samples can
      // go before the file is assembled (on a raw one-hour take, 62 of its 428 MiB peak).
      if (keys_hold_values(stream)) {
        std::vector<double>().swap(prepared[i].take.uniform.values);
        stream.open = [name = stream.name]() -> std::unique_ptr<MotionReader> {
          throw std::logic_error("take '" + name + "': posed again after its reduction");
        };
      }
    }
    clock.lap(1);
    tell({Stage::writing, out.string(), 0, 0, 0, 0});
  }
  const GltfSummary summary = write_gltf_streamed(out, model.rig, meshes, streams, pivots_mm, gltf,
                                                  progress ? writing : KeyProgressFn{});
  clock.lap(streamed ? 1 : 2);
  result.keys = summary.keys_written;
  if (streamed) result.keys_full = summary.keys_written;
  result.channels = summary.channels_written;
  result.bytes = summary.bytes_written;
  result.warnings.insert(result.warnings.end(), summary.warnings.begin(), summary.warnings.end());
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.stage_seconds = clock.seconds();
  return result;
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

std::string summary_line(const BakeResult& r) {
  std::ostringstream s;
  s << r.takes << (r.takes == 1 ? " take, " : " takes, ") << r.frames << " frames, " << r.keys
    << " keys";
  if (r.keys != r.keys_full) {
    s << " (of " << r.keys_full << ", max " << std::fixed << std::setprecision(3)
      << r.max_reduction_error_mm << " mm off)";
  }
  s << " in " << r.channels << " channels, " << human_bytes(r.bytes) << ", " << std::fixed
    << std::setprecision(2) << r.seconds << " s";
  if (!r.warnings.empty())
    s << ", " << r.warnings.size() << (r.warnings.size() == 1 ? " warning" : " warnings");
  return s.str();
}

}  // namespace glovebake
