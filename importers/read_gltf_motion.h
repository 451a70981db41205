#pragma once
// Reads a glTF file's node tree and samples its animations as world matrices: what a viewer
// would show, so tests and round-trip checks can recompute segment motions from an export.

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace glovebake {

struct GltfNodeInfo {
  std::string name;
  int parent = -1;               // node index, -1 for a scene root
  Eigen::Matrix4d rest_world;    // without animation, glTF frame, metres
  int skin = -1;                 // skin index when the node has a skinned mesh
  std::size_t vertex_count = 0;  // summed over the primitives of its mesh (after Draco decoding)
  std::size_t triangle_count = 0;
  std::vector<Eigen::Vector3f> positions;  // mesh POSITION values, node-local, all primitives
};

struct GltfSkinInfo {
  std::vector<int> joints;                    // node indices
  std::vector<Eigen::Matrix4d> inverse_bind;  // one per joint (identity when absent)
  int skeleton = -1;
};

struct GltfChannel {
  int node = -1;
  std::string path;  // "translation", "rotation", "scale" or "weights"
  std::string interpolation;
  std::vector<double> times_s;
  std::vector<double> values;  // as stored: per key `width` values (x y z w for rotation)
  int width = 0;
};

struct GltfAnimationSamples {
  std::string name;
  std::vector<GltfChannel> channels;
  std::vector<double> times_s;         // sorted union of every sampler's key times
  std::vector<Eigen::Matrix4d> world;  // [key * node_count + node], sampled at times_s
};

struct GltfMotion {
  std::vector<GltfNodeInfo> nodes;
  std::vector<GltfSkinInfo> skins;
  std::vector<GltfAnimationSamples> animations;
  std::vector<std::string> extensions_required;

  int find_node(const std::string& name) const;
};

/// Reads .glb or .gltf (decoding KHR_draco_mesh_compression). Animated properties follow
/// their samplers (STEP, LINEAR with quaternion slerp; CUBICSPLINE uses the keyed values and
/// their Hermite tangents); unanimated ones keep the node's rest TRS / matrix.
/// `world` is sampled at the union of the animation's key times, or, with sample_rate_hz > 0,
/// at every float(k / sample_rate_hz) up to its last key (how a reduced file is checked at
/// every original frame).
/// Throws InputError when the file cannot be parsed or references data that is not there.
GltfMotion read_gltf_motion(const std::filesystem::path& path, double sample_rate_hz = 0.0);

}  // namespace glovebake
