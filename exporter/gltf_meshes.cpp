#include "exporter/gltf_meshes.h"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>

#include "core/errors.h"
#include "exporter/encode_draco_primitive.h"
#include "importers/reencode_as_png.h"

namespace glovebake::detail {
namespace {

constexpr int kArrayBuffer = TINYGLTF_TARGET_ARRAY_BUFFER;
constexpr int kElementArrayBuffer = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;

std::string mesh_source(const HandRig& rig, std::size_t segment) {
  const Segment& s = rig.segments[segment];
  return s.mesh_path.empty() ? "mesh of segment '" + s.name + "'" : s.mesh_path;
}

std::vector<Eigen::Vector3f> area_weighted_normals(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3d> sum(mesh.vertex_count(), Eigen::Vector3d::Zero());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.positions_mm[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.positions_mm[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.positions_mm[t[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);  // length = 2 × area
    for (std::uint32_t i : t) sum[i] += n;
  }
  std::vector<Eigen::Vector3f> normals(sum.size());
  for (std::size_t i = 0; i < sum.size(); ++i) {
    const double len = sum[i].norm();
    // A vertex on no non-degenerate triangle still needs a unit normal; any will do.
    normals[i] =
        len > 0.0 ? Eigen::Vector3f((sum[i] / len).cast<float>()) : Eigen::Vector3f::UnitZ();
  }
  return normals;
}

// Validates one segment mesh and converts it to glTF units/axes, relative to `origin_m`.
PrimitiveStreams convert_mesh(const HandRig& rig, std::size_t segment, const TriangleMesh& mesh,
                              const Eigen::Matrix3d& axes, const Eigen::Vector3d& origin_m,
                              std::vector<std::string>& warnings) {
  const std::string source = mesh_source(rig, segment);
  const std::size_t n = mesh.vertex_count();
  auto check_count = [&](std::size_t count, const char* what) {
    if (count != 0 && count != n) {
      throw InputError(source, "vertex 0",
                       std::string(what) + " count " + std::to_string(count) +
                           " differs from the " + std::to_string(n) + " vertices");
    }
  };
  check_count(mesh.normals.size(), "normal");
  check_count(mesh.uvs.size(), "UV");
  check_count(mesh.colors.size(), "colour");
  if (n > std::numeric_limits<std::uint32_t>::max() - 1) {
    throw InputError(source, "vertex 0", "too many vertices for 32-bit indices");
  }

  PrimitiveStreams out;
  out.positions.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = mesh.positions_mm[i];
    if (!p.allFinite()) {
      throw InputError(source, "vertex " + std::to_string(i), "non-finite position");
    }
    out.positions[i] = (kMmToM * (axes * p.cast<double>()) - origin_m).cast<float>();
  }
  out.triangles.reserve(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (std::uint32_t i : mesh.triangles[t]) {
      if (i >= n) {
        throw InputError(source, "triangle " + std::to_string(t),
                         "vertex index " + std::to_string(i) + " out of range (" +
                             std::to_string(n) + " vertices)");
      }
    }
    out.triangles.push_back(mesh.triangles[t]);
  }

  bool usable_normals = !mesh.normals.empty();
  for (const Eigen::Vector3f& v : mesh.normals) {
    if (!v.allFinite() || v.norm() < 1e-6f) {
      usable_normals = false;
      break;
    }
  }
  if (!mesh.normals.empty() && !usable_normals) {
    warnings.push_back(source + ": some vertex normals are zero or non-finite; recomputed all");
  }
  const std::vector<Eigen::Vector3f> normals =
      usable_normals ? mesh.normals : area_weighted_normals(mesh);
  out.normals.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.normals[i] = (axes * normals[i].cast<double>()).normalized().cast<float>();
  }

  out.uvs.reserve(mesh.uvs.size());
  for (std::size_t i = 0; i < mesh.uvs.size(); ++i) {
    const Eigen::Vector2f& uv = mesh.uvs[i];
    if (!uv.allFinite()) throw InputError(source, "vertex " + std::to_string(i), "non-finite UV");
    out.uvs.emplace_back(uv.x(), 1.0f - uv.y());  // glTF's UV origin is top-left
  }
  bool clamped = false;
  out.colors.reserve(mesh.colors.size());
  for (std::size_t i = 0; i < mesh.colors.size(); ++i) {
    const Eigen::Vector4f& c = mesh.colors[i];
    if (!c.allFinite()) {
      throw InputError(source, "vertex " + std::to_string(i), "non-finite colour");
    }
    const Eigen::Vector4f k = c.cwiseMax(0.0f).cwiseMin(1.0f);
    clamped = clamped || k != c;
    out.colors.push_back(k);
  }
  if (clamped) warnings.push_back(source + ": vertex colours outside 0..1 were clamped");
  return out;
}

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "byte 0", "cannot open texture image");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Embeds a texture image; returns the glTF texture index.
int add_texture(tinygltf::Model& model, BufferWriter& writer, const std::string& path) {
  std::vector<std::uint8_t> bytes = read_bytes(path);
  std::string mime;
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), "\x89PNG\r\n\x1a\n", 8) == 0) {
    mime = "image/png";
  } else if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) {
    mime = "image/jpeg";
  } else {
    std::vector<std::uint8_t> png;
    if (!reencode_as_png(bytes, png)) {
      throw InputError(path, "byte 0", "not an image format glovebake can read");
    }
    bytes = std::move(png);
    mime = "image/png";
  }
  tinygltf::Image image;
  image.name = std::filesystem::path(path).stem().string();
  image.mimeType = mime;
  image.bufferView = writer.add_view(bytes.data(), bytes.size(), 0);
  model.images.push_back(image);

  if (model.samplers.empty()) {
    tinygltf::Sampler sampler;
    sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
    sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_REPEAT;
    model.samplers.push_back(sampler);
  }
  tinygltf::Texture texture;
  texture.source = static_cast<int>(model.images.size() - 1);
  texture.sampler = 0;
  model.textures.push_back(texture);
  return static_cast<int>(model.textures.size() - 1);
}

// Materials are created on first use: the plain skin tone, a white one that shows vertex
// colours, and one per texture.
class Materials {
 public:
  Materials(tinygltf::Model& model, BufferWriter& writer, const GltfOptions& options)
      : model_(model), writer_(writer), options_(options) {}

  int for_mesh(const TriangleMesh& mesh, bool has_uvs, const std::string& source,
               std::vector<std::string>& warnings) {
    if (!mesh.texture_path.empty()) {
      if (has_uvs) return textured(mesh.texture_path);
      warnings.push_back(source + ": has a texture but no UVs; texture not used");
    }
    if (!mesh.colors.empty()) {
      if (vertex_colour_ < 0) vertex_colour_ = add("vertex colour", Eigen::Vector4f::Ones(), -1);
      return vertex_colour_;
    }
    if (skin_ < 0) skin_ = add("skin", options_.skin_color, -1);
    return skin_;
  }

 private:
  int textured(const std::string& path) {
    auto it = textured_.find(path);
    if (it != textured_.end()) return it->second;
    const int texture = add_texture(model_, writer_, path);
    const int material =
        add(std::filesystem::path(path).stem().string(), Eigen::Vector4f::Ones(), texture);
    textured_.emplace(path, material);
    return material;
  }

  int add(const std::string& name, const Eigen::Vector4f& color, int texture) {
    tinygltf::Material material;
    material.name = name;
    material.pbrMetallicRoughness.baseColorFactor = {color[0], color[1], color[2], color[3]};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 0.6;
    material.pbrMetallicRoughness.baseColorTexture.index = texture;
    model_.materials.push_back(material);
    return static_cast<int>(model_.materials.size() - 1);
  }

  tinygltf::Model& model_;
  BufferWriter& writer_;
  const GltfOptions& options_;
  int skin_ = -1;
  int vertex_colour_ = -1;
  std::map<std::string, int> textured_;
};

tinygltf::Primitive plain_primitive(BufferWriter& writer, const PrimitiveStreams& s,
                                    bool joints_16bit) {
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] =
      writer.add_floats(s.positions, TINYGLTF_TYPE_VEC3, kArrayBuffer, true);
  primitive.attributes["NORMAL"] =
      writer.add_floats(s.normals, TINYGLTF_TYPE_VEC3, kArrayBuffer, false);
  if (!s.uvs.empty()) {
    primitive.attributes["TEXCOORD_0"] =
        writer.add_floats(s.uvs, TINYGLTF_TYPE_VEC2, kArrayBuffer, false);
  }
  if (!s.colors.empty()) {
    primitive.attributes["COLOR_0"] =
        writer.add_floats(s.colors, TINYGLTF_TYPE_VEC4, kArrayBuffer, false);
  }
  if (!s.joints.empty()) {
    int view;
    if (joints_16bit) {
      view = writer.add_view(s.joints.data(), s.joints.size() * 8, kArrayBuffer);
    } else {
      std::vector<std::uint8_t> narrow;
      for (const auto& j : s.joints) {
        for (std::uint16_t v : j) narrow.push_back(static_cast<std::uint8_t>(v));
      }
      view = writer.add_view(narrow.data(), narrow.size(), kArrayBuffer);
    }
    primitive.attributes["JOINTS_0"] =
        writer.add_accessor(view,
                            joints_16bit ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                                         : TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                            TINYGLTF_TYPE_VEC4, s.joints.size());
    primitive.attributes["WEIGHTS_0"] =
        writer.add_floats(s.weights, TINYGLTF_TYPE_VEC4, kArrayBuffer, false);
  }
  const std::size_t count = s.triangles.size() * 3;
  int view;
  int component;
  if (s.positions.size() <= 65535) {
    std::vector<std::uint16_t> indices;
    for (const auto& t : s.triangles) {
      for (std::uint32_t i : t) indices.push_back(static_cast<std::uint16_t>(i));
    }
    view = writer.add_view(indices.data(), indices.size() * 2, kElementArrayBuffer);
    component = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  } else {
    view = writer.add_view(s.triangles.data(), count * 4, kElementArrayBuffer);
    component = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  }
  primitive.indices = writer.add_accessor(view, component, TINYGLTF_TYPE_SCALAR, count);
  return primitive;
}

tinygltf::Primitive draco_primitive(BufferWriter& writer, const PrimitiveStreams& s,
                                    const GltfOptions& options, bool joints_16bit) {
  DracoSettings settings;
  settings.position_bits = options.position_bits;
  settings.normal_bits = options.normal_bits;
  settings.uv_bits = options.uv_bits;
  settings.color_bits = options.color_bits;
  settings.compression_level = options.draco_compression_level;
  settings.joints_16bit = joints_16bit;
  const DracoPrimitive d = encode_draco_primitive(s, settings);

  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Value::Object ids;
  auto attribute = [&](const char* name, int id, int component, int type,
                       std::vector<double> min = {}, std::vector<double> max = {}) {
    if (id < 0) return;
    primitive.attributes[name] =
        writer.add_accessor(-1, component, type, d.point_count, std::move(min), std::move(max));
    ids[name] = tinygltf::Value(id);
  };
  const auto& lo = d.position_min;
  const auto& hi = d.position_max;
  attribute("POSITION", d.position_id, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3,
            {lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]});
  attribute("NORMAL", d.normal_id, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3);
  attribute("TEXCOORD_0", d.uv_id, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2);
  attribute("COLOR_0", d.color_id, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4);
  attribute(
      "JOINTS_0", d.joints_id,
      joints_16bit ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
      TINYGLTF_TYPE_VEC4);
  attribute("WEIGHTS_0", d.weights_id, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4);
  // 16-bit indices whenever they fit: some readers (assimp 5.2) reject 32-bit Draco indices.
  primitive.indices =
      writer.add_accessor(-1,
                          d.point_count <= 65535 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                                                 : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                          TINYGLTF_TYPE_SCALAR, d.index_count);

  tinygltf::Value::Object extension;
  extension["bufferView"] = tinygltf::Value(writer.add_view(d.bytes.data(), d.bytes.size(), 0));
  extension["attributes"] = tinygltf::Value(ids);
  primitive.extensions[kDracoExtension] = tinygltf::Value(extension);
  return primitive;
}

}  // namespace

int write_meshes(tinygltf::Model& model, BufferWriter& writer, const RigPlacement& placement,
                 std::span<const TriangleMesh> meshes, const GltfOptions& options,
                 std::vector<std::string>& warnings) {
  const HandRig& rig = placement.rig;
  const std::size_t segments = rig.segments.size();
  const bool skin = options.rig == GltfOptions::Rig::skin;
  const bool joints_16bit = segments > 256;
  Materials materials(model, writer, options);

  // Per segment (nodes) or one mesh with one primitive per segment (skin).
  tinygltf::Mesh skin_mesh;
  for (std::size_t s = 0; s < segments; ++s) {
    const TriangleMesh& mesh = meshes[s];
    const std::string source = mesh_source(rig, s);
    if (mesh.triangles.empty()) {
      warnings.push_back(source + ": no triangles; segment '" + rig.segments[s].name +
                         "' is exported without a mesh");
      continue;
    }
    const Eigen::Vector3d origin = skin ? Eigen::Vector3d::Zero() : placement.pivot_m(s);
    PrimitiveStreams streams = convert_mesh(rig, s, mesh, placement.axes, origin, warnings);
    if (skin) {
      streams.joints.assign(streams.positions.size(), {static_cast<std::uint16_t>(s), 0, 0, 0});
      streams.weights.assign(streams.positions.size(), Eigen::Vector4f(1, 0, 0, 0));
    }
    tinygltf::Primitive primitive = options.draco
                                        ? draco_primitive(writer, streams, options, joints_16bit)
                                        : plain_primitive(writer, streams, joints_16bit);
    primitive.material = materials.for_mesh(mesh, !streams.uvs.empty(), source, warnings);
    if (skin) {
      skin_mesh.primitives.push_back(std::move(primitive));
    } else {
      tinygltf::Mesh m;
      m.name = rig.segments[s].name;
      m.primitives.push_back(std::move(primitive));
      model.meshes.push_back(std::move(m));
      model.nodes[s].mesh = static_cast<int>(model.meshes.size() - 1);
    }
  }
  if (options.draco) {
    model.extensionsUsed.push_back(kDracoExtension);
    model.extensionsRequired.push_back(kDracoExtension);
  }
  if (skin_mesh.primitives.empty()) return -1;
  // Named after the rig, and not as any segment (the mesh's node is a node beside theirs).
  std::string name = (rig.name.empty() ? std::string("hand") : rig.name) + "_mesh";
  while (rig.find_segment(name) >= 0) name += "_";
  skin_mesh.name = name;
  model.meshes.push_back(std::move(skin_mesh));
  return static_cast<int>(model.meshes.size() - 1);
}

}  // namespace glovebake::detail
