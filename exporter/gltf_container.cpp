#include "exporter/gltf_container.h"

#include <cstddef>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <system_error>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace glovebake::detail {
namespace {

// GLB (glTF 2.0 binary container): a 12-byte header, the JSON chunk (padded with spaces) and
// the BIN chunk (padded with zeros), each 4-byte aligned. Written here rather than by tinygltf,
// whose writer wants the whole buffer as one array (and copies it once more): the JSON is
// tinygltf's for the model without buffer data, the byteLength put in, the BIN chunk the
// writer's views as they are.
void write_glb(tinygltf::Model& model, const BufferWriter& writer, const std::filesystem::path& out,
               std::ostream& stream) {
  std::ostringstream text;
  tinygltf::TinyGLTF gltf;
  if (!gltf.WriteGltfSceneToStream(&model, text, false, false)) {
    throw OutputError(out.string(), "serialising the glTF JSON failed");
  }
  nlohmann::json root = nlohmann::json::parse(text.str());
  root["buffers"][0] = {{"byteLength", writer.size()}};
  std::string json_chunk = root.dump();
  while (json_chunk.size() % 4 != 0) json_chunk.push_back(' ');
  const std::size_t bin_padded = (writer.size() + 3) / 4 * 4;
  const std::uint64_t total = 12 + 8 + json_chunk.size() + 8 + bin_padded;
  if (total > 0xFFFFFFFFu)
    throw OutputError(out.string(), "larger than the 4 GiB a GLB file can hold; use .gltf");
  const auto u32 = [&](std::uint64_t v) {
    const std::uint32_t x = static_cast<std::uint32_t>(v);
    const unsigned char le[4] = {static_cast<unsigned char>(x), static_cast<unsigned char>(x >> 8),
                                 static_cast<unsigned char>(x >> 16),
                                 static_cast<unsigned char>(x >> 24)};
    stream.write(reinterpret_cast<const char*>(le), 4);
  };
  stream.write("glTF", 4);
  u32(2);
  u32(total);
  u32(json_chunk.size());
  stream.write("JSON", 4);
  stream.write(json_chunk.data(), static_cast<std::streamsize>(json_chunk.size()));
  u32(bin_padded);
  stream.write("BIN\0", 4);
  writer.write(stream);
  const char zeros[3] = {0, 0, 0};
  stream.write(zeros, static_cast<std::streamsize>(bin_padded - writer.size()));
}

// .gltf with its buffer in <stem>.bin beside it (the usual layout; a viewer loads it by its
// relative uri). Both are written to temporaries first; the .bin is renamed first and removed
// again if the .gltf cannot be, so a failure leaves neither.
std::uintmax_t write_gltf_and_bin(tinygltf::Model& model, const BufferWriter& writer,
                                  const std::filesystem::path& out) {
  const std::filesystem::path bin = std::filesystem::path(out).replace_extension(".bin");
  std::ostringstream text;
  tinygltf::TinyGLTF gltf;
  if (!gltf.WriteGltfSceneToStream(&model, text, true, false))
    throw OutputError(out.string(), "serialising the glTF JSON failed");
  nlohmann::json root = nlohmann::json::parse(text.str());
  root["buffers"][0] = {{"uri", bin.filename().string()}, {"byteLength", writer.size()}};
  AtomicFile bin_file(bin, true);
  writer.write(bin_file.stream());
  if (!bin_file.stream()) throw OutputError(bin.string(), "writing the glTF buffer failed");
  AtomicFile json_file(out);
  json_file.stream() << root.dump(2) << "\n";
  if (!json_file.stream()) throw OutputError(out.string(), "writing the glTF JSON failed");
  bin_file.commit();
  try {
    json_file.commit();
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(bin, ignored);
    throw;
  }
  std::error_code error;
  return std::filesystem::file_size(out, error) + std::filesystem::file_size(bin, error);
}

}  // namespace

bool is_glb(const std::filesystem::path& out) {
  const std::string extension = out.extension().string();
  const bool binary = extension == ".glb" || extension == ".GLB";
  if (!binary && extension != ".gltf" && extension != ".GLTF") {
    throw OutputError(out.string(), "the output must end in .glb or .gltf");
  }
  return binary;
}

std::uintmax_t write_container(tinygltf::Model& model, const BufferWriter& writer,
                               const std::filesystem::path& out, bool binary, bool embed_buffers) {
  if (!binary && !embed_buffers && writer.size() > 0) return write_gltf_and_bin(model, writer, out);
  AtomicFile file(out, binary);
  if (binary && writer.size() > 0) {
    write_glb(model, writer, out, file.stream());
  } else {
    model.buffers[0].data = writer.bytes();
    tinygltf::TinyGLTF gltf;
    if (!gltf.WriteGltfSceneToStream(&model, file.stream(), !binary, binary)) {
      throw OutputError(out.string(), "writing the glTF stream failed");
    }
  }
  if (!file.stream()) throw OutputError(out.string(), "writing the glTF stream failed");
  file.commit();
  std::error_code error;
  return std::filesystem::file_size(out, error);
}

}  // namespace glovebake::detail
