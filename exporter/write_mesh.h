#pragma once
// Writes a segment mesh (PLY, OBJ, STL, OFF) through OpenMesh, atomically.

#include <filesystem>

#include "core/mesh.h"

namespace glovebake {

/// Writes `mesh` in the format named by the extension (case-insensitive), positions multiplied
/// by `mm_to_units` (1 keeps millimetres, 0.001 writes metres):
///   .ply  binary little endian; vertex normals, float RGBA colours and u,v when present
///   .obj  ascii; vn and vt when present (no colours, no material file)
///   .stl  binary; positions only (facet normals computed from the triangles)
///   .off  ascii; vertex normals, float RGBA colours and texture coordinates when present
/// Ascii formats are written with 9 significant digits, so float coordinates read back exactly.
/// Goes through core/AtomicFile: on failure no partial file is left. Throws OutputError for an
/// unknown extension or a failed write. An attribute array must be empty or one per vertex, and
/// triangle indices must be < vertex_count() (asserted).
void write_mesh(const std::filesystem::path& path, const TriangleMesh& mesh,
                double mm_to_units = 1.0);

}  // namespace glovebake
