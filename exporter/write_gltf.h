#pragma once
// Bakes a posed hand into glTF 2.0 (.glb or .gltf): the rig's segment meshes as a node tree
// (or one skinned mesh) and one animation per PoseTrack.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/hand.h"
#include "core/mesh.h"
#include "core/motion.h"
#include "core/take_stream.h"

namespace glovebake {

struct GltfOptions {
  /// nodes: one node per segment, each with its own mesh, hierarchy = the rig tree.
  /// skin:  the same node tree as joints of one skin, plus one mesh node (not a joint) whose
  ///        mesh has one primitive per segment, each vertex weighted 1.0 to its segment.
  enum class Rig { nodes, skin };
  /// The rig frame's up axis. The rig is in millimetres either way; glTF gets metres, +Y up.
  ///   z_up: glTF (x, y, z) = 0.001 · (X, Z, -Y)   (right-handed Z-up, as Blender; the default)
  ///   y_up: glTF (x, y, z) = 0.001 · (X, Y, Z)
  enum class UpAxis { z_up, y_up };

  Rig rig = Rig::nodes;
  UpAxis rig_up = UpAxis::z_up;

  /// KHR_draco_mesh_compression (required extension) with these quantisation bits (1..30;
  /// 14 bits over a 100 mm segment is a 6 µm step). Joints and weights stay exact.
  bool draco = false;
  int position_bits = 14;
  int normal_bits = 10;
  int uv_bits = 12;
  int color_bits = 10;
  int draco_compression_level = 7;  // 0 (fast) .. 10 (small), Draco's encoder speed = 10 - level

  /// Threads that turn a take's motions into node keys (each reads its own run of frames:
  /// with TakeStreams, poses them); the file is the same for any count ≥ 1.
  unsigned threads = 1;

  /// Base colour of meshes without vertex colours or texture (linear RGBA).
  Eigen::Vector4f skin_color = {0.80f, 0.52f, 0.40f, 1.0f};
  std::string generator = "glovebake";

  /// The studio camera as a glTF camera node (a scene root named "camera"): perspective yfov and
  /// aspect ratio from the intrinsics, placed by the extrinsics in the rig frame. glTF cannot
  /// carry the principal point's offset from the centre or the distortion; the camera's extras
  /// keep every intrinsic (glovebake_intrinsics) for tools that can.
  std::optional<StudioCamera> camera;

  /// .gltf output: the buffer as a base64 data URI inside the JSON instead of <stem>.bin beside it.
  bool embed_buffers = false;
};

/// Told (from the calling thread, now and then) how many frames of all takes have been turned
/// into keys so far, and of how many: for a progress bar.
using KeyProgressFn = std::function<void(std::size_t done, std::size_t total)>;

struct GltfSummary {
  std::uintmax_t bytes_written = 0;
  std::size_t nodes = 0;
  std::size_t meshes = 0;
  std::size_t animations = 0;
  std::size_t channels_written = 0;
  std::size_t channels_omitted = 0;             // constant over a take and equal to the rest value
  std::size_t keys_written = 0;                 // sum over all written samplers of their key count
  std::size_t quantised_rotation_channels = 0;  // rotation keys written as normalised shorts
  std::vector<std::string> warnings;
};

/// Writes `out` atomically (core/AtomicFile); the format follows the extension (.glb binary,
/// .gltf JSON with the buffer embedded as a data URI; textures are embedded in both).
///
/// `meshes`: one per rig segment (same order), millimetres, rig frame, in reference pose 0.
/// A mesh without triangles gives a node without mesh (and a warning). Normals are computed
/// (area-weighted) when absent; colours become COLOR_0; UVs (origin bottom-left, as OBJ/PLY)
/// become TEXCOORD_0 with v flipped; `texture_path` (PNG/JPEG embedded as is, anything stb can
/// read re-encoded to PNG) becomes the base colour texture when the mesh has UVs.
///
/// `pivots_mm`: the node origins, one per rig segment, rig frame, mm, finite (the bake
/// chooses them: exporter/estimate_pivots.h).
///
/// Frames: C = the rig→glTF conversion above (a rotation and a scale of 0.001). Node n's rest
/// world matrix is a pure translation to C·pivot_n; its mesh vertices are C·v − C·pivot_n.
/// For take T, key k is at time float(k / T.fps) seconds and node n's animated world matrix is
///   W_k = C · M_k · C⁻¹ · W_rest,   M_k = T.at(k, n) (x ↦ R x + t, rig frame, mm),
/// so W_k · W_rest⁻¹ is the segment's motion from pose 0 in glTF space. Local TRS per key comes
/// from the parent's W_k. Channels are LINEAR, quaternions hemisphere-continuous; a channel that
/// is constant over a take is omitted when it equals the rest value, else written with one key.
///
/// `takes`: each with segment_count == rig.segments.size(); several takes → several animations,
/// named after the take. Throws InputError for non-finite or non-unit motions, fps <= 0, or
/// bad mesh data (source = the segment's mesh_path); OutputError when `out` cannot be written
/// or does not end in .glb/.gltf.
GltfSummary write_gltf(const std::filesystem::path& out, const HandRig& rig,
                       std::span<const TriangleMesh> meshes, std::span<const PoseTrack> takes,
                       std::span<const Eigen::Vector3d> pivots_mm, const GltfOptions& options = {});

/// write_gltf from takes read block by block: the same file for the same motions, but no
/// PoseTrack is materialised; each thread (options.threads) turns its run of frames into float
/// keys as it reads them. A take with `keys` (a keyframe reduction, one selection per segment)
/// writes those: key values given are written as they are (rig frame, already rounded to their
/// storage: they map to the file exactly), rotations as normalised shorts when the selection
/// says so; without values the take's own values at the selected frames are written. A channel
/// whose selection is one key holds that value (omitted when it is the rest value).
/// (write_gltf is this, reading the tracks' rows.)
GltfSummary write_gltf_streamed(const std::filesystem::path& out, const HandRig& rig,
                                std::span<const TriangleMesh> meshes,
                                std::span<const TakeStream> takes,
                                std::span<const Eigen::Vector3d> pivots_mm,
                                const GltfOptions& options = {},
                                const KeyProgressFn& progress = {});

/// A static posed hand: what write_gltf writes without takes (no animation), except that every
/// node's own TRS is the pose, so a viewer shows the hand posed (in Blender: posed objects, or
/// a posed armature with --rig skin, ready to edit). `world`: one motion from pose 0 per rig
/// segment (rig frame, mm), as pose_frame gives. Node n's world matrix is
///   W = C · world[n] · C⁻¹ · W_rest,   W_rest = translate(C·pivot_n)   (as a baked key),
/// and the mesh vertices and skin bind matrices are those of write_gltf (pose 0). Throws as
/// write_gltf (source "take 'pose'" for a bad motion).
GltfSummary write_gltf_pose(const std::filesystem::path& out, const HandRig& rig,
                            std::span<const TriangleMesh> meshes,
                            std::span<const RigidMotion> world,
                            std::span<const Eigen::Vector3d> pivots_mm,
                            const GltfOptions& options = {});

/// One node's own TRS as glTF stores it: translation in metres, rotation x y z w.
struct NodeTrs {
  Eigen::Vector3d translation_m;
  Eigen::Vector4d rotation_xyzw;
};

/// Every segment node's own TRS (rig segment order) for one pose, exactly as write_gltf_pose
/// writes it: what moves the nodes of a file written with the same rig, pivots and up axis
/// (the live preview poses the page's rest-pose file with it). Throws as write_gltf_pose.
std::vector<NodeTrs> gltf_node_pose(const HandRig& rig, std::span<const RigidMotion> world,
                                    std::span<const Eigen::Vector3d> pivots_mm,
                                    GltfOptions::UpAxis rig_up = GltfOptions::UpAxis::z_up);

/// C above as a homogeneous matrix: rig millimetres → glTF metres.
Eigen::Matrix4d rig_to_gltf(GltfOptions::UpAxis rig_up);

/// C's rotation alone: the rig's axes → +Y up (glTF's x y z, right-handed; the rig's up → +Y).
Eigen::Matrix3d rig_to_y_up(GltfOptions::UpAxis rig_up);

}  // namespace glovebake
