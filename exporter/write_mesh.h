#pragma once
// Writes a segment mesh (PLY, OBJ, STL, OFF) through OpenMesh, atomically.

#include <Eigen/Core>
#include <filesystem>
#include <span>
#include <string>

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

/// How a posed hand is laid out in a mesh file, for the application that imports it.
struct MeshLayout {
  double mm_to_units = 1.0;                            // 0.001 writes metres
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // rig frame → the file's axes, a rotation
  std::string description;  // a comment line of the file, e.g. "units m, +Y up"
};

/// Writes `meshes` (millimetres, rig frame; one per segment, named by `names`) as one file with
/// a part per non-empty mesh:
///   .obj  ascii; per part an object and a group (`o`, `g` with the segment's name: Blender
///         makes an object of each `o`, Maya and others a group of each `g`); vt and vn when
///         the meshes have them, as one index per vertex
///   .ply  binary little endian; one mesh whose faces carry `segment` (the index into `names`),
///         named by a `comment segment <index> <name>` line each; normals, s t and 8-bit sRGB
///         colours when present
/// Attributes are written when every non-empty mesh has them (core/mesh.h shared_attributes).
/// Floats are written as the shortest text that reads back exactly. Atomic (core/AtomicFile);
/// throws OutputError for another extension or a failed write.
void write_segment_meshes(const std::filesystem::path& path, std::span<const std::string> names,
                          std::span<const TriangleMesh> meshes, const MeshLayout& layout);

}  // namespace glovebake
