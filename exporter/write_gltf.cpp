// write_gltf, write_gltf_streamed, write_gltf_pose: a thin orchestrator over one writer per
// glTF object kind (gltfpack's gltf/write.cpp), called in the order that lays out the file's
// buffer views and accessors:
//   nodes (gltf_nodes.cpp)  →  [the pose]  →  meshes, materials, textures (gltf_meshes.cpp)
//   →  scene  →  [skin]  →  one animation per take (gltf_animation.cpp)
//   →  validation (importers/validate_gltf.h, the checks run on files read back)
//   →  GLB or .gltf container (gltf_container.cpp)

#include "exporter/write_gltf.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/errors.h"
#include "exporter/gltf_animation.h"
#include "exporter/gltf_buffer.h"
#include "exporter/gltf_container.h"
#include "exporter/gltf_meshes.h"
#include "exporter/gltf_model.h"
#include "exporter/gltf_nodes.h"
#include "exporter/node_keys.h"
#include "importers/validate_gltf_model.h"

namespace glovebake {
namespace {

using detail::BufferWriter;
using detail::kMmToM;
using detail::RigPlacement;
using detail::take_source;
using detail::TakeKeys;

// A take's rate must be positive and its key times distinct once rounded to float. (Its
// motions are checked as node_keys reads them.)
void check_take_times(const TakeStream& take) {
  if (!std::isfinite(take.fps) || take.fps <= 0.0) {
    throw InputError(take_source(take), "fps",
                     "frame rate must be positive, is " + std::to_string(take.fps));
  }
  float previous = -std::numeric_limits<float>::infinity();
  for (std::size_t f = 0; f < take.frames; ++f) {
    const auto t = static_cast<float>(static_cast<double>(f) / take.fps);
    if (!(t > previous) || !std::isfinite(t)) {
      throw InputError(take_source(take), "frame " + std::to_string(f),
                       "key time is not distinct from the previous one in float seconds "
                       "(fps " +
                           std::to_string(take.fps) + " too high for the take length)");
    }
    previous = t;
  }
}

// The finished model through the checks a validator makes on a file read back
// (importers/validate_gltf.h), its views' bytes where the writer holds them. A problem is a
// bug here.
void validate(const tinygltf::Model& model, const BufferWriter& writer) {
  const std::vector<GltfProblem> problems =
      detail::validate_gltf_model(model, [&](int view) { return writer.view_bytes(view); });
  if (!problems.empty()) {
    throw std::logic_error("glTF validation: " + problems.front().pointer + ": " +
                           problems.front().what);
  }
}

// One animation per take with frames (a warning for each without), progress over all takes.
// Returns the takes' keys, which the buffer references.
std::vector<TakeKeys> write_animations(tinygltf::Model& model, BufferWriter& writer,
                                       const RigPlacement& placement,
                                       std::span<const TakeStream> takes,
                                       const GltfOptions& options,
                                       const KeyProgressFn& key_progress, GltfSummary& summary) {
  const unsigned threads = std::max(1u, options.threads);
  std::vector<TakeKeys> take_keys;
  take_keys.reserve(takes.size());
  std::size_t total_frames = 0, frames_before = 0;
  for (const TakeStream& take : takes) total_frames += take.frames;
  for (const TakeStream& take : takes) {
    if (take.frames == 0) {
      summary.warnings.push_back(take_source(take) + ": no frames; no animation written");
      continue;
    }
    std::function<void(std::size_t)> progress;
    if (key_progress) {
      progress = [&, before = frames_before](std::size_t done) {
        key_progress(before + done, total_frames);
      };
    }
    take_keys.push_back(
        detail::write_animation(model, writer, placement, take, threads, progress, summary));
    frames_before += take.frames;
  }
  return take_keys;
}

// The rig → glTF axes and the node origins (write_gltf.h).
RigPlacement placement_of(const HandRig& rig, GltfOptions::UpAxis rig_up,
                          std::span<const Eigen::Vector3d> pivots_mm) {
  assert(std::all_of(pivots_mm.begin(), pivots_mm.end(),
                     [](const Eigen::Vector3d& p) { return p.allFinite(); }));
  return {rig, rig_to_y_up(rig_up), {pivots_mm.begin(), pivots_mm.end()}};
}

// A static pose as a take of one frame, named "pose" (how errors about it name it).
PoseTrack one_frame_track(std::span<const RigidMotion> world) {
  PoseTrack pose;
  pose.name = "pose";
  pose.fps = 1.0;
  pose.segment_count = world.size();
  pose.motions.assign(world.begin(), world.end());
  return pose;
}

// write_gltf and write_gltf_streamed (pose == nullptr: rest = pose 0), and write_gltf_pose (one
// frame, no takes: the nodes' own transforms are that frame). pivots_mm: one per segment.
GltfSummary write_file(const std::filesystem::path& out, const HandRig& rig,
                       std::span<const TriangleMesh> meshes, std::span<const TakeStream> takes,
                       std::span<const Eigen::Vector3d> pivots_mm, const TakeStream* pose,
                       const GltfOptions& options, const KeyProgressFn& key_progress) {
  assert(!rig.segments.empty());
  assert(meshes.size() == rig.segments.size());
  assert(pivots_mm.size() == rig.segments.size());
  assert(!options.draco ||
         (options.position_bits >= 1 && options.position_bits <= 30 && options.normal_bits >= 1 &&
          options.normal_bits <= 30 && options.uv_bits >= 1 && options.uv_bits <= 30 &&
          options.color_bits >= 1 && options.color_bits <= 30));
  const bool binary = detail::is_glb(out);

  GltfSummary summary;
  const RigPlacement placement = placement_of(rig, options.rig_up, pivots_mm);

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = options.generator;
  BufferWriter writer(model);

  detail::write_nodes(model, placement);
  if (pose != nullptr) detail::write_pose(model, placement, *pose);
  const int skin_mesh =
      detail::write_meshes(model, writer, placement, meshes, options, summary.warnings);
  detail::write_scene(model, rig);
  if (options.rig == GltfOptions::Rig::skin)
    detail::write_skin(model, writer, placement, skin_mesh);
  if (options.camera) detail::write_camera(model, placement, *options.camera);

  // The key arrays stay where node_keys put them until the file is written (the buffer
  // references them).
  const std::vector<TakeKeys> take_keys =
      write_animations(model, writer, placement, takes, options, key_progress, summary);
  validate(model, writer);

  summary.nodes = model.nodes.size();
  summary.meshes = model.meshes.size();
  summary.animations = model.animations.size();
  summary.bytes_written =
      detail::write_container(model, writer, out, binary, options.embed_buffers);
  return summary;
}

}  // namespace

Eigen::Matrix3d rig_to_y_up(GltfOptions::UpAxis rig_up) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  if (rig_up == GltfOptions::UpAxis::z_up) {
    r << 1, 0, 0,  // glTF x =  X
        0, 0, 1,   // glTF y =  Z
        0, -1, 0;  // glTF z = -Y
  }
  return r;
}

Eigen::Matrix4d rig_to_gltf(GltfOptions::UpAxis rig_up) {
  Eigen::Matrix4d c = Eigen::Matrix4d::Identity();
  c.topLeftCorner<3, 3>() = kMmToM * rig_to_y_up(rig_up);
  return c;
}

GltfSummary write_gltf(const std::filesystem::path& out, const HandRig& rig,
                       std::span<const TriangleMesh> meshes, std::span<const PoseTrack> takes,
                       std::span<const Eigen::Vector3d> pivots_mm, const GltfOptions& options) {
  std::vector<TakeStream> streams;
  for (const PoseTrack& track : takes) {
    assert(track.segment_count == rig.segments.size());
    assert(track.motions.size() == track.frame_count() * track.segment_count);
    streams.push_back(stream_of(track));
  }
  return write_gltf_streamed(out, rig, meshes, streams, pivots_mm, options);
}

GltfSummary write_gltf_streamed(const std::filesystem::path& out, const HandRig& rig,
                                std::span<const TriangleMesh> meshes,
                                std::span<const TakeStream> takes,
                                std::span<const Eigen::Vector3d> pivots_mm,
                                const GltfOptions& options, const KeyProgressFn& progress) {
  for (const TakeStream& take : takes) check_take_times(take);
  return write_file(out, rig, meshes, takes, pivots_mm, nullptr, options, progress);
}

GltfSummary write_gltf_pose(const std::filesystem::path& out, const HandRig& rig,
                            std::span<const TriangleMesh> meshes,
                            std::span<const RigidMotion> world,
                            std::span<const Eigen::Vector3d> pivots_mm,
                            const GltfOptions& options) {
  assert(world.size() == rig.segments.size());
  const PoseTrack pose = one_frame_track(world);
  const TakeStream stream = stream_of(pose);
  return write_file(out, rig, meshes, {}, pivots_mm, &stream, options, {});
}

std::vector<NodeTrs> gltf_node_pose(const HandRig& rig, std::span<const RigidMotion> world,
                                    std::span<const Eigen::Vector3d> pivots_mm,
                                    GltfOptions::UpAxis rig_up) {
  assert(world.size() == rig.segments.size() && pivots_mm.size() == rig.segments.size());
  const RigPlacement placement = placement_of(rig, rig_up, pivots_mm);
  const PoseTrack pose = one_frame_track(world);
  const detail::TakeKeys local =
      detail::node_keys(rig, stream_of(pose), placement.axes, placement.pivots_mm, 1);
  std::vector<NodeTrs> nodes(rig.segments.size());
  for (std::size_t s = 0; s < nodes.size(); ++s) {
    nodes[s].translation_m = local.nodes[s].first_translation;
    nodes[s].rotation_xyzw = local.nodes[s].first_rotation.coeffs().normalized();
  }
  return nodes;
}

}  // namespace glovebake
