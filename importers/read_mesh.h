#pragma once
// Segment meshes (PLY ascii/binary, OBJ, STL ascii/binary, OFF) through OpenMesh.

#include <filesystem>

#include "core/mesh.h"

namespace glovebake {

/// Reads a mesh by extension (case-insensitive), triangulating polygons (fan), and scales
/// positions by `units_to_mm`. Keeps what the file has of:
///   PLY  vertex normals (nx ny nz), u,v or s,t, colours (uchar or float; 8-bit precision)
///   OFF  the same (NOFF/COFF/STOFF); '#' comment lines are refused (OpenMesh misreads them)
///   OBJ  vn and vt per face corner (a vertex with several becomes several vertices), and the
///        texture: the single map_Kd of the mtllib, resolved beside the .obj, must exist
///   STL  positions only; OpenMesh welds equal corners, so vertex order is not the file's
/// Colours are taken as sRGB-encoded (the files' convention) and converted to linear; alpha as
/// is, 1 when absent. Normals are normalised (unit ones pass unchanged).
/// Throws InputError naming the file for: a missing or unreadable file, an unknown extension,
/// an empty file, a file OpenMesh cannot read (malformed or truncated; for binary STL the
/// declared triangle count against the size), a face index out of range, a non-number or
/// non-finite coordinate ("line N" and the vertex for text formats, the vertex index for binary
/// ones, also when finite in file units but not as float millimetres), a zero-length normal,
/// no vertices or no faces, or more than one texture. OpenMesh's own messages are kept off
/// stderr (captured while reading; reads are serialised for that).
TriangleMesh read_mesh(const std::filesystem::path& path, double units_to_mm = 1.0);

}  // namespace glovebake
