#pragma once
// Internal to the exporter: the file around the model, GLB (binary) or .gltf (JSON).

#include <cstdint>
#include <filesystem>

#include "exporter/gltf_buffer.h"
#include "exporter/gltf_model.h"

namespace glovebake::detail {

/// True when `out` ends in .glb, false for .gltf (either case); throws OutputError otherwise.
bool is_glb(const std::filesystem::path& out);

/// Writes `model` and the writer's buffer to `out` atomically (core/AtomicFile): GLB when
/// `binary` (the JSON chunk, then the views as they are as the BIN chunk), else JSON with the
/// buffer in `out` with the extension .bin beside it (its uri the file name), or embedded as a
/// base64 data URI when `embed_buffers`. Throws OutputError when a file cannot be written (and
/// leaves none of them).
/// @return the bytes written, .gltf and .bin together (file_size's error value if unknown)
std::uintmax_t write_container(tinygltf::Model& model, const BufferWriter& writer,
                               const std::filesystem::path& out, bool binary, bool embed_buffers);

}  // namespace glovebake::detail
