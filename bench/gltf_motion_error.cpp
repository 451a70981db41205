// gltf_motion_error: how far a processed copy of a baked glTF (keyframe-reduced, or run through
// gltfpack / gltf-transform) moves the hand from the original, at every original frame.
//   gltf_motion_error ORIGINAL.glb OTHER.glb FPS
// For every node of ORIGINAL with a mesh, the node's motion from rest, M(k) = W(k) · W_rest⁻¹,
// is applied to its mesh vertices in rest world space, and compared with the same-named node of
// OTHER (whose own mesh may be quantised, re-ordered or moved under a child node: only the
// named node's motion is used). Prints the max and mean distance in mm over all vertices and
// frames k / FPS up to the original's last key. Exit 1 when a node is missing from OTHER.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "importers/read_gltf_motion.h"

int main(int argc, char** argv) {
  using namespace glovebake;
  if (argc != 4) {
    std::cerr << "usage: gltf_motion_error ORIGINAL.glb OTHER.glb FPS\n";
    return 2;
  }
  try {
    const double fps = std::stod(argv[3]);
    const GltfMotion a = read_gltf_motion(argv[1], fps);
    const GltfMotion b = read_gltf_motion(argv[2], fps);
    if (a.animations.empty() || b.animations.empty()) {
      std::cerr << "gltf_motion_error: both files need an animation\n";
      return 1;
    }
    const GltfAnimationSamples& sa = a.animations[0];
    const GltfAnimationSamples& sb = b.animations[0];
    const std::size_t frames = std::min(sa.times_s.size(), sb.times_s.size());
    double max_mm = 0.0, sum_mm = 0.0;
    std::size_t count = 0;
    for (std::size_t n = 0; n < a.nodes.size(); ++n) {
      const GltfNodeInfo& node = a.nodes[n];
      if (node.positions.empty()) continue;
      const int other = b.find_node(node.name);
      if (other < 0) {
        std::cerr << "gltf_motion_error: node '" << node.name << "' is not in " << argv[2] << "\n";
        return 1;
      }
      std::vector<Eigen::Vector4d> rest;
      for (const Eigen::Vector3f& p : node.positions)
        rest.push_back(node.rest_world * p.cast<double>().homogeneous());
      const Eigen::Matrix4d rest_a = node.rest_world.inverse();
      const Eigen::Matrix4d rest_b = b.nodes[std::size_t(other)].rest_world.inverse();
      for (std::size_t k = 0; k < frames; ++k) {
        const Eigen::Matrix4d ma = sa.world[k * a.nodes.size() + n] * rest_a;
        const Eigen::Matrix4d mb = sb.world[k * b.nodes.size() + std::size_t(other)] * rest_b;
        const Eigen::Matrix4d d = ma - mb;
        for (const Eigen::Vector4d& p : rest) {
          const double e = 1000.0 * (d * p).head<3>().norm();
          max_mm = std::max(max_mm, e);
          sum_mm += e;
          ++count;
        }
      }
    }
    std::cout << "max_mm " << max_mm << " mean_mm " << (count ? sum_mm / double(count) : 0.0)
              << " frames " << frames << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "gltf_motion_error: " << e.what() << "\n";
    return 1;
  }
}
