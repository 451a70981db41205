#pragma once
// What a binary glTF (.glb) holds, from its header and JSON chunk only: the buffer is not read,
// so this costs the same for a one-hour take as for a short one (glovebake view).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace glovebake {

struct GlbTake {
  std::string name;         // the animation's name ("" when it has none)
  double fps = 0.0;         // extras.fps (glovebake's bakes, docs/formats.md), 0 when absent
  std::size_t frames = 0;   // extras.frames, 0 when absent
  double duration_s = 0.0;  // the latest key time: the largest `max` of its samplers' inputs
};

struct GlbInfo {
  std::uintmax_t bytes = 0;  // the file's size
  std::size_t nodes = 0;
  std::size_t meshes = 0;
  std::size_t cameras = 0;
  std::vector<GlbTake> takes;  // one per animation, in the file's order
  std::vector<std::string> extensions_required;
};

/// Reads the 12-byte header and the JSON chunk of `path` (glTF 2.0 binary container).
/// Throws InputError naming the file and the place (byte offset or JSON pointer) when it is
/// missing, not a .glb (no "glTF" magic: a .gltf, say), truncated, of another version, or
/// when its JSON is not JSON or not glTF 2.0.
GlbInfo read_glb_info(const std::filesystem::path& path);

}  // namespace glovebake
