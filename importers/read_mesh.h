#pragma once
// Segment meshes (PLY ascii/binary, OBJ, STL ascii/binary, OFF) through OpenMesh.

#include <filesystem>

#include "core/mesh.h"

namespace glovebake {

/// Reads a mesh, triangulating polygons, and scales positions by `units_to_mm`.
/// Keeps vertex normals, UVs and colours when the file has them. Throws InputError for an
/// unreadable file, an empty mesh, or a non-finite coordinate (naming the vertex).
TriangleMesh read_mesh(const std::filesystem::path& path, double units_to_mm = 1.0);

}  // namespace glovebake
