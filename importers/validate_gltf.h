#pragma once
// A validation pass over a glTF file as a reader sees it (cgltf's cgltf_validate): the checks
// glovebake's writer (exporter/write_gltf.cpp) runs on its model before it writes, usable on
// any .glb / .gltf read back.

#include <filesystem>
#include <string>
#include <vector>

namespace glovebake {

struct GltfProblem {
  std::string pointer;  // JSON pointer (RFC 6901) to the element, e.g. "/animations/0/samplers/3"
  std::string what;     // e.g. "input has 60 keys, output 59"

  friend bool operator==(const GltfProblem&, const GltfProblem&) = default;
};

/// Reads .glb or .gltf (decoding KHR_draco_mesh_compression; images are not decoded) and checks:
/// - buffer views lie inside their buffers; accessors inside their buffer views, with a known
///   type and component type; an accessor's min and max, when present, have one value per
///   component and equal the data's per-component minimum and maximum (as stored: the
///   normalized flag does not apply to them: glTF 2.0 accessor.schema.json);
/// - animations: at least one channel; each channel's sampler and node exist and its output
///   fits its path (translation / scale: FLOAT VEC3, rotation: VEC4 FLOAT or normalized
///   BYTE / SHORT, weights: SCALAR);
/// - samplers: interpolation LINEAR, STEP or CUBICSPLINE; input FLOAT SCALAR with at least one
///   key, finite and strictly increasing; output count = input count (3 × for CUBICSPLINE);
///   every output value finite; rotation keys unit quaternions (length within 1e-4, which
///   normalized shorts meet; the Khronos validator allows 0.00674).
/// Accessors without a buffer view (sparse or all zeros) are not checked against data.
/// @return every problem found, in file order (buffer views, accessors, then animations);
///         empty when the file passes
/// Throws InputError when the file cannot be read as glTF at all.
std::vector<GltfProblem> validate_gltf(const std::filesystem::path& path);

}  // namespace glovebake
