#pragma once
// Geometric checks of a segment mesh (CGAL): what a user should know before baking it.

#include <cstddef>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace glovebake {

/// Vertices with bit-identical positions count as one for the edge checks (so an unwelded STL is
/// not reported open). Degenerate triangles are counted and left out of the other checks.
struct MeshReport {
  std::size_t vertices = 0;
  std::size_t triangles = 0;
  std::size_t degenerate_triangles = 0;  // zero area (exactly collinear) or repeated vertex
  std::size_t border_edges = 0;          // edges of one triangle; 0 for a closed mesh
  std::size_t non_manifold_edges = 0;    // edges of more than two triangles
  std::size_t misoriented_edges = 0;     // edges whose two triangles run it the same way
  bool closed = false;                   // no border and no non-manifold edges
  bool self_intersecting = false;
  std::size_t self_intersection_pairs = 0;  // pairs of triangles that intersect
  bool outward = false;                     // closed, consistently oriented, positive volume
  double volume_mm3 = 0.0;                  // signed (negative when inward); meaningful when closed
  double area_mm2 = 0.0;                    // all triangles
  std::vector<std::string> findings;        // one human-readable line per problem, empty when fine
};

/// Pure analysis, never throws for any geometry (indices must be < vertex_count(), asserted).
/// On a non-manifold mesh, triangles meeting only at the non-manifold spot may also be counted
/// as self-intersecting (CGAL checks a copy whose non-manifold vertices were split), and so may
/// triangles beside a zero-area one (CGAL's copy lacks it, leaving a T-junction).
MeshReport check_mesh(const TriangleMesh& mesh);

}  // namespace glovebake
