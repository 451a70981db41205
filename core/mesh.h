#pragma once
// A triangle mesh of one segment, in the rig's frame, millimetres.

#include <Eigen/Core>
#include <array>
#include <cstdint>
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

}  // namespace glovebake
