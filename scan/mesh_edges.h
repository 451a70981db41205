#pragma once
// The triangles around each edge of a mesh: what the split's clean-up and the cuts' move onto
// creases both walk.

#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/mesh.h"

namespace glovebake {

/// An edge's key: its two vertex indices, the smaller in the high half.
inline std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return a < b ? (std::uint64_t(a) << 32) | b : (std::uint64_t(b) << 32) | a;
}
inline std::pair<std::uint32_t, std::uint32_t> edge_vertices(std::uint64_t key) {
  return {std::uint32_t(key >> 32), std::uint32_t(key & 0xffffffffu)};
}

/// Per edge (edge_key), the triangles that have it: two on a manifold edge, one on a border.
inline std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> triangles_by_edge(
    const TriangleMesh& mesh) {
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> by_edge;
  by_edge.reserve(mesh.triangles.size() * 2);
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::size_t e = 0; e < 3; ++e)
      by_edge[edge_key(mesh.triangles[t][e], mesh.triangles[t][(e + 1) % 3])].push_back(t);
  return by_edge;
}

}  // namespace glovebake
