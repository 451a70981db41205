#pragma once
// What read_mesh checks in a mesh file's bytes before OpenMesh reads it (importers/read_mesh.cpp).
// OpenMesh's readers trust their input: a PLY property before any element crashes its header
// parser, a count it cannot parse or a list length it reads from a misaligned record keeps it
// looping or allocating for ever, an OBJ face corner naming a vertex that does not exist makes
// it write outside its arrays, and an ascii number it reads only in part shifts every later
// value. So each file is checked here against what OpenMesh reads, and refused with its place.

#include <string>

namespace glovebake {

enum class MeshFileFormat { kPly, kObj, kStl, kOff };

struct MeshFileFacts {
  long ply_vertex_count = -1;  // PLY: the header's vertex count; -1 when it has none
};

/// Throws InputError(source, place, what) for a file OpenMesh would misread, crash on or not
/// finish: "line N" in text (and PLY headers), "byte N" in binary data. Checks, beyond the
/// coordinates (decimal numbers, finite as float):
///   PLY  the header grammar (format, element, property, comment, obj_info, end_header; known
///        types; counts no larger than the file), only face vertex_indices as a list property,
///        binary data starting where OpenMesh seeks to, and every record up to the faces
///        (each list's length) inside the file
///   OBJ  every face corner: v, v/vt, v//vn or v/vt/vn with integers, the vertex existing
///        (negative: relative to the vertices so far); an mtllib being a regular file
///   OFF  the keyword alone on line 1 (no BINARY: OpenMesh reads it in the wrong byte order),
///        the three counts on the next line, one vertex and one face per line, face indices in
///        range; no '#' comments
///   STL  a binary STL's size against its triangle count; ascii vertex coordinates
/// `source` is the path as OpenMesh is given it (an mtllib is looked for beside it).
MeshFileFacts check_mesh_file(const std::string& source, MeshFileFormat format,
                              const std::string& bytes);

}  // namespace glovebake
