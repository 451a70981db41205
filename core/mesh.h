#pragma once
// A triangle mesh of one segment, in the rig's frame, millimetres.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace glovebake {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> positions_mm;
  std::vector<Eigen::Vector3f> normals;  // empty or one unit normal per vertex
  std::vector<Eigen::Vector2f> uvs;      // empty or one per vertex
  std::vector<Eigen::Vector4f> colors;   // empty or one linear RGBA per vertex, 0..1
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::string texture_path;  // resolved image path, empty when none

  std::size_t vertex_count() const { return positions_mm.size(); }
};

/// The vertex attributes every mesh with vertices in `meshes` has (none when there is none): what
/// one file holding them all can carry.
struct SharedAttributes {
  bool normals = false, uvs = false, colors = false;
};
inline SharedAttributes shared_attributes(std::span<const TriangleMesh> meshes) {
  SharedAttributes shared{true, true, true};
  bool any = false;
  for (const TriangleMesh& m : meshes) {
    if (m.vertex_count() == 0) continue;
    any = true;
    shared.normals = shared.normals && !m.normals.empty();
    shared.uvs = shared.uvs && !m.uvs.empty();
    shared.colors = shared.colors && !m.colors.empty();
  }
  return any ? shared : SharedAttributes{};
}

}  // namespace glovebake
