// libextern_draco.so for Blender's glTF importer (io_scene_gltf2, Blender 3.4): the decoder half
// of the C interface its gltf2_io_draco_compression_extension.py calls through ctypes, on top
// of Debian's libdraco. Blender loads it from BLENDER_EXTERN_DRACO_LIBRARY_PATH.
//
// Protocol (from that Python file): decoderCreate → decoderDecode(bytes) → for the indices
// decoderReadIndices(glTF component type) / GetIndicesByteLength / CopyIndices, and per
// attribute decoderReadAttribute(unique id, component type, "VEC3"...) / GetAttributeByteLength /
// CopyAttribute → decoderRelease. Only decoding is provided (Blender's Draco *export* needs the
// encoder half, which glovebake does not use).

#include <draco/compression/decode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/mesh/mesh.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr std::size_t kByte = 5120, kUnsignedByte = 5121, kShort = 5122, kUnsignedShort = 5123,
                      kUnsignedInt = 5125, kFloat = 5126;

struct Decoder {
  std::unique_ptr<draco::Mesh> mesh;
  std::vector<std::uint8_t> indices;
  std::map<std::uint32_t, std::vector<std::uint8_t>> attributes;  // by Draco unique id
};

int components_of(const char* type) {
  const std::string t = type ? type : "";
  if (t == "SCALAR") return 1;
  if (t == "VEC2") return 2;
  if (t == "VEC3") return 3;
  if (t == "VEC4" || t == "MAT2") return 4;
  if (t == "MAT3") return 9;
  if (t == "MAT4") return 16;
  return 0;
}

template <typename T>
bool read_values(const draco::Mesh& mesh, const draco::PointAttribute& attribute, int components,
                 std::vector<std::uint8_t>& out) {
  out.assign(sizeof(T) * static_cast<std::size_t>(components) * mesh.num_points(), 0);
  std::vector<T> value(static_cast<std::size_t>(components));
  for (draco::PointIndex p(0); p < mesh.num_points(); ++p) {
    // ConvertValue fills up to `components` values, zero-padding past the attribute's own.
    if (!attribute.ConvertValue<T>(attribute.mapped_index(p), static_cast<std::int8_t>(components),
                                   value.data())) {
      return false;
    }
    std::memcpy(out.data() + sizeof(T) * components * p.value(), value.data(),
                sizeof(T) * components);
  }
  return true;
}

template <typename T>
void write_indices(const draco::Mesh& mesh, std::vector<std::uint8_t>& out) {
  out.resize(sizeof(T) * 3 * mesh.num_faces());
  auto* dst = reinterpret_cast<T*>(out.data());
  for (draco::FaceIndex f(0); f < mesh.num_faces(); ++f) {
    const draco::Mesh::Face& face = mesh.face(f);
    for (int c = 0; c < 3; ++c) *dst++ = static_cast<T>(face[c].value());
  }
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) void* decoderCreate() { return new Decoder; }

__attribute__((visibility("default"))) void decoderRelease(void* decoder) {
  delete static_cast<Decoder*>(decoder);
}

__attribute__((visibility("default"))) bool decoderDecode(void* decoder, const void* data,
                                                          std::size_t size) {
  auto* d = static_cast<Decoder*>(decoder);
  draco::DecoderBuffer buffer;
  buffer.Init(static_cast<const char*>(data), size);
  draco::Decoder draco_decoder;
  auto result = draco_decoder.DecodeMeshFromBuffer(&buffer);
  if (!result.ok()) return false;
  d->mesh = std::move(result).value();
  return d->mesh != nullptr;
}

__attribute__((visibility("default"))) std::uint32_t decoderGetVertexCount(void* decoder) {
  auto* d = static_cast<Decoder*>(decoder);
  return d->mesh ? d->mesh->num_points() : 0;
}

__attribute__((visibility("default"))) std::uint32_t decoderGetIndexCount(void* decoder) {
  auto* d = static_cast<Decoder*>(decoder);
  return d->mesh ? d->mesh->num_faces() * 3 : 0;
}

__attribute__((visibility("default"))) bool decoderAttributeIsNormalized(void* decoder,
                                                                         std::uint32_t id) {
  auto* d = static_cast<Decoder*>(decoder);
  const draco::PointAttribute* a = d->mesh ? d->mesh->GetAttributeByUniqueId(id) : nullptr;
  return a != nullptr && a->normalized();
}

__attribute__((visibility("default"))) bool decoderReadAttribute(void* decoder, std::uint32_t id,
                                                                 std::size_t component_type,
                                                                 const char* type) {
  auto* d = static_cast<Decoder*>(decoder);
  const draco::PointAttribute* a = d->mesh ? d->mesh->GetAttributeByUniqueId(id) : nullptr;
  const int components = components_of(type);
  if (a == nullptr || components == 0) return false;
  std::vector<std::uint8_t>& out = d->attributes[id];
  switch (component_type) {
    case kByte:
      return read_values<std::int8_t>(*d->mesh, *a, components, out);
    case kUnsignedByte:
      return read_values<std::uint8_t>(*d->mesh, *a, components, out);
    case kShort:
      return read_values<std::int16_t>(*d->mesh, *a, components, out);
    case kUnsignedShort:
      return read_values<std::uint16_t>(*d->mesh, *a, components, out);
    case kUnsignedInt:
      return read_values<std::uint32_t>(*d->mesh, *a, components, out);
    case kFloat:
      return read_values<float>(*d->mesh, *a, components, out);
    default:
      return false;
  }
}

__attribute__((visibility("default"))) std::size_t decoderGetAttributeByteLength(void* decoder,
                                                                                 std::uint32_t id) {
  auto* d = static_cast<Decoder*>(decoder);
  auto it = d->attributes.find(id);
  return it == d->attributes.end() ? 0 : it->second.size();
}

__attribute__((visibility("default"))) void decoderCopyAttribute(void* decoder, std::uint32_t id,
                                                                 void* out) {
  auto* d = static_cast<Decoder*>(decoder);
  auto it = d->attributes.find(id);
  if (it != d->attributes.end()) std::memcpy(out, it->second.data(), it->second.size());
}

__attribute__((visibility("default"))) bool decoderReadIndices(void* decoder,
                                                               std::size_t component_type) {
  auto* d = static_cast<Decoder*>(decoder);
  if (!d->mesh) return false;
  switch (component_type) {
    case kUnsignedByte:
      if (d->mesh->num_points() > 256) return false;
      write_indices<std::uint8_t>(*d->mesh, d->indices);
      return true;
    case kUnsignedShort:
      if (d->mesh->num_points() > 65536) return false;
      write_indices<std::uint16_t>(*d->mesh, d->indices);
      return true;
    case kUnsignedInt:
      write_indices<std::uint32_t>(*d->mesh, d->indices);
      return true;
    default:
      return false;
  }
}

__attribute__((visibility("default"))) std::size_t decoderGetIndicesByteLength(void* decoder) {
  return static_cast<Decoder*>(decoder)->indices.size();
}

__attribute__((visibility("default"))) void decoderCopyIndices(void* decoder, void* out) {
  auto* d = static_cast<Decoder*>(decoder);
  std::memcpy(out, d->indices.data(), d->indices.size());
}

}  // extern "C"
