#include "exporter/write_gltf.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <stdexcept>
#include <sstream>
#include <string>
#include <system_error>
#include <type_traits>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>
#pragma GCC diagnostic pop

#include "core/atomic_file.h"
#include "core/errors.h"
#include "exporter/encode_draco_primitive.h"
#include "exporter/estimate_pivots.h"
#include "exporter/reencode_as_png.h"

namespace glovebake {
namespace {

using detail::PrimitiveStreams;

constexpr double kMmToM = 0.001;
constexpr int kArrayBuffer = TINYGLTF_TARGET_ARRAY_BUFFER;
constexpr int kElementArrayBuffer = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;
// A motion's quaternion may be this far from unit length before it is an error (then normalised).
constexpr double kUnitQuaternionTolerance = 1e-6;
// A channel is "constant" when every key is this close to the first (metres / quaternion units).
constexpr double kConstantTolerance = 1e-9;
constexpr const char* kDracoExtension = "KHR_draco_mesh_compression";

Eigen::Matrix3d axis_rotation(GltfOptions::UpAxis rig_up) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  if (rig_up == GltfOptions::UpAxis::z_up) {
    r << 1, 0, 0,   // glTF x =  X
        0, 0, 1,    // glTF y =  Z
        0, -1, 0;   // glTF z = -Y
  }
  return r;
}

std::string take_source(const PoseTrack& take) { return "take '" + take.name + "'"; }

std::string mesh_source(const HandRig& rig, std::size_t segment) {
  const Segment& s = rig.segments[segment];
  return s.mesh_path.empty() ? "mesh of segment '" + s.name + "'" : s.mesh_path;
}

// Appends bytes to the one binary buffer; returns the bufferView index.
class BufferWriter {
 public:
  explicit BufferWriter(tinygltf::Model& model) : model_(model) {
    model_.buffers.emplace_back();
  }

  /// Room for `bytes` more (an optimisation only: views are appended either way).
  void reserve(std::size_t bytes) {
    std::vector<unsigned char>& bin = model_.buffers[0].data;
    bin.reserve(bin.size() + bytes);
  }

  int add_view(const void* data, std::size_t size, int target) {
    std::vector<unsigned char>& bin = model_.buffers[0].data;
    while (bin.size() % 4 != 0) bin.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = bin.size();
    view.byteLength = size;
    view.target = target;
    const auto* bytes = static_cast<const unsigned char*>(data);
    bin.insert(bin.end(), bytes, bytes + size);
    model_.bufferViews.push_back(view);
    return static_cast<int>(model_.bufferViews.size() - 1);
  }

  int add_accessor(int view, int component_type, int type, std::size_t count,
                   std::vector<double> min = {}, std::vector<double> max = {}) {
    tinygltf::Accessor accessor;
    accessor.bufferView = view;
    accessor.componentType = component_type;
    accessor.type = type;
    accessor.count = count;
    accessor.minValues = std::move(min);
    accessor.maxValues = std::move(max);
    model_.accessors.push_back(accessor);
    return static_cast<int>(model_.accessors.size() - 1);
  }

  // Float vectors (Eigen fixed-size, float) as VEC2/3/4; min/max when asked.
  template <typename Vec>
  int add_floats(const std::vector<Vec>& values, int type, int target, bool bounds) {
    constexpr int n = Vec::RowsAtCompileTime;
    std::vector<float> flat;
    flat.reserve(values.size() * n);
    Vec lo = Vec::Constant(std::numeric_limits<float>::infinity());
    Vec hi = Vec::Constant(-std::numeric_limits<float>::infinity());
    for (const Vec& v : values) {
      for (int c = 0; c < n; ++c) flat.push_back(v[c]);
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    const int view = add_view(flat.data(), flat.size() * sizeof(float), target);
    std::vector<double> min, max;
    if (bounds) {
      for (int c = 0; c < n; ++c) {
        min.push_back(lo[c]);
        max.push_back(hi[c]);
      }
    }
    return add_accessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, type, values.size(), min, max);
  }

 private:
  tinygltf::Model& model_;
};

// A take whose motions are finite with unit rotations (up to kUnitQuaternionTolerance; they
// are normalised where used) and whose key times are distinct in float.
struct CheckedTake {
  const PoseTrack* take = nullptr;
};

CheckedTake check_take(const PoseTrack& take, std::size_t segment_count) {
  assert(take.segment_count == segment_count);
  assert(take.motions.size() == take.frame_count() * take.segment_count);
  if (!std::isfinite(take.fps) || take.fps <= 0.0) {
    throw InputError(take_source(take), "fps", "frame rate must be positive, is " +
                                                   std::to_string(take.fps));
  }
  CheckedTake out{&take};
  for (std::size_t f = 0; f < take.frame_count(); ++f) {
    for (std::size_t s = 0; s < segment_count; ++s) {
      const RigidMotion& m = take.motions[f * segment_count + s];
      if (!m.rotation.coeffs().allFinite() || !m.translation_mm.allFinite()) {
        throw InputError(take_source(take), "frame " + std::to_string(f),
                         "segment " + std::to_string(s) + " has a non-finite motion");
      }
      const double norm = m.rotation.norm();
      if (std::abs(norm - 1.0) > kUnitQuaternionTolerance) {
        throw InputError(take_source(take), "frame " + std::to_string(f),
                         "segment " + std::to_string(s) + " rotation is not a unit quaternion "
                         "(norm " + std::to_string(norm) + ")");
      }
    }
  }
  // Key times must stay strictly increasing once rounded to float.
  float previous = -std::numeric_limits<float>::infinity();
  for (std::size_t f = 0; f < take.frame_count(); ++f) {
    const auto t = static_cast<float>(static_cast<double>(f) / take.fps);
    if (!(t > previous) || !std::isfinite(t)) {
      throw InputError(take_source(take), "frame " + std::to_string(f),
                       "key time is not distinct from the previous one in float seconds "
                       "(fps " + std::to_string(take.fps) + " too high for the take length)");
    }
    previous = t;
  }
  return out;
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
    normals[i] = len > 0.0 ? Eigen::Vector3f((sum[i] / len).cast<float>())
                           : Eigen::Vector3f::UnitZ();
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
      throw InputError(source, "vertex 0", std::string(what) + " count " +
                                               std::to_string(count) + " differs from the " +
                                               std::to_string(n) + " vertices");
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
    if (!detail::reencode_as_png(bytes, png)) {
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
    const int material = add(std::filesystem::path(path).stem().string(),
                             Eigen::Vector4f::Ones(), texture);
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
    primitive.attributes["JOINTS_0"] = writer.add_accessor(
        view, joints_16bit ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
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
  detail::DracoSettings settings;
  settings.position_bits = options.position_bits;
  settings.normal_bits = options.normal_bits;
  settings.uv_bits = options.uv_bits;
  settings.color_bits = options.color_bits;
  settings.compression_level = options.draco_compression_level;
  settings.joints_16bit = joints_16bit;
  const detail::DracoPrimitive d = detail::encode_draco_primitive(s, settings);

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
  attribute("JOINTS_0", d.joints_id,
            joints_16bit ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                         : TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
            TINYGLTF_TYPE_VEC4);
  attribute("WEIGHTS_0", d.weights_id, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4);
  // 16-bit indices whenever they fit: some readers (assimp 5.2) reject 32-bit Draco indices.
  primitive.indices = writer.add_accessor(
      -1,
      d.point_count <= 65535 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                             : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
      TINYGLTF_TYPE_SCALAR, d.index_count);

  tinygltf::Value::Object extension;
  extension["bufferView"] = tinygltf::Value(writer.add_view(d.bytes.data(), d.bytes.size(), 0));
  extension["attributes"] = tinygltf::Value(ids);
  primitive.extensions[kDracoExtension] = tinygltf::Value(extension);
  return primitive;
}

// One take's local keys of one node, already as the glTF's float values (translation x y z in
// metres, rotation x y z w), with the first key in double and whether the channel is constant
// (every key within kConstantTolerance of the first, compared in double).
struct NodeKeys {
  std::vector<float> translation;
  std::vector<float> rotation;
  Eigen::Vector3d first_translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond first_rotation = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond last_rotation = Eigen::Quaterniond::Identity();  // for the hemisphere rule
  bool translation_constant = true;
  bool rotation_constant = true;
};

bool is_identity(const Eigen::Quaterniond& q) {
  const Eigen::Vector4d c = q.coeffs();  // x y z w
  return (c - Eigen::Vector4d(0, 0, 0, 1)).lpNorm<Eigen::Infinity>() <= kConstantTolerance ||
         (c + Eigen::Vector4d(0, 0, 0, 1)).lpNorm<Eigen::Infinity>() <= kConstantTolerance;
}

// Node local keys per take: W_k = C M_k C⁻¹ W_rest with W_rest = translate(pivot), then
// local = parent W_k⁻¹ · W_k. One pass over the take, frame by frame (the motions are
// frame-major), keeping only the float values that go into the file.
std::vector<NodeKeys> node_keys(const HandRig& rig, const CheckedTake& take,
                                const Eigen::Quaterniond& axes,
                                const std::vector<Eigen::Vector3d>& pivots_m) {
  const std::size_t segments = rig.segments.size();
  const std::size_t frames = take.take->frame_count();
  std::vector<NodeKeys> keys(segments);
  for (NodeKeys& k : keys) {
    k.translation.reserve(3 * frames);
    k.rotation.reserve(4 * frames);
  }
  std::vector<Eigen::Quaterniond> world_rotation(segments);
  std::vector<Eigen::Vector3d> world_translation(segments);
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t s = 0; s < segments; ++s) {
      const RigidMotion& m = take.take->motions[f * segments + s];
      const Eigen::Quaterniond r = (axes * m.rotation.normalized() * axes.conjugate()).normalized();
      const Eigen::Vector3d t = kMmToM * (axes * m.translation_mm);
      world_rotation[s] = r;
      world_translation[s] = r * pivots_m[s] + t;
      Eigen::Quaterniond local_r = r;
      Eigen::Vector3d local_t = world_translation[s];
      const int parent = rig.segments[s].parent;
      if (parent >= 0) {
        const auto p = static_cast<std::size_t>(parent);
        local_r = (world_rotation[p].conjugate() * r).normalized();
        local_t = world_rotation[p].conjugate() * (world_translation[s] - world_translation[p]);
      }
      NodeKeys& k = keys[s];
      if (f > 0 && k.last_rotation.dot(local_r) < 0.0) {
        local_r.coeffs() = -local_r.coeffs();  // stay in the previous key's hemisphere
      }
      k.last_rotation = local_r;
      if (f == 0) {
        k.first_translation = local_t;
        k.first_rotation = local_r;
      } else {
        k.translation_constant = k.translation_constant &&
            (local_t - k.first_translation).lpNorm<Eigen::Infinity>() <= kConstantTolerance;
        k.rotation_constant = k.rotation_constant &&
            (local_r.coeffs() - k.first_rotation.coeffs()).lpNorm<Eigen::Infinity>() <= kConstantTolerance;
      }
      for (int c = 0; c < 3; ++c) k.translation.push_back(static_cast<float>(local_t[c]));
      const Eigen::Vector4f q = local_r.coeffs().cast<float>().normalized();  // x y z w
      k.rotation.insert(k.rotation.end(), q.data(), q.data() + 4);
    }
  }
  return keys;
}

// A key selection must fit its take: one entry per segment, each channel ascending frames,
// one key {0} or the first and the last frame. A violation is the caller's bug.
void check_selection(const std::vector<KeySelection>& selection, std::size_t segments, std::size_t frames) {
  if (selection.size() != segments) throw std::invalid_argument("key selection: one entry per segment expected");
  for (const KeySelection& s : selection) {
    for (const std::vector<std::uint32_t>* list : {&s.rotation_frames, &s.translation_frames}) {
      const bool ok = list->size() == 1 ? list->front() == 0
                      : list->size() > 1 && list->front() == 0 && list->back() == frames - 1 &&
                            std::is_sorted(list->begin(), list->end()) &&
                            std::adjacent_find(list->begin(), list->end()) == list->end();
      if (!ok) throw std::invalid_argument("key selection: a channel's frames are not {0} or 0 .. last ascending");
    }
    if ((!s.rotations.empty() && s.rotations.size() != s.rotation_frames.size()) ||
        (!s.translations_mm.empty() && s.translations_mm.size() != s.translation_frames.size())) {
      throw std::invalid_argument("key selection: values are not one per frame");
    }
  }
}

// Checks the finished model's animations the way a validator would; a failure is a bug here.
void check_animations(const tinygltf::Model& model) {
  // The accessor's values as a reader decodes them (floats; normalised shorts for rotations).
  auto floats = [&](int accessor_index) {
    const tinygltf::Accessor& a = model.accessors.at(static_cast<std::size_t>(accessor_index));
    const tinygltf::BufferView& v = model.bufferViews.at(static_cast<std::size_t>(a.bufferView));
    const int n = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
    const std::size_t count = a.count * static_cast<std::size_t>(n);
    const bool shorts = a.componentType == TINYGLTF_COMPONENT_TYPE_SHORT;
    if (!shorts && a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) throw std::logic_error("animation accessor type");
    if (shorts && !a.normalized) throw std::logic_error("animation shorts not normalized");
    const std::size_t size = shorts ? sizeof(std::int16_t) : sizeof(float);
    if (v.byteOffset + a.byteOffset + count * size > model.buffers[0].data.size()) {
      throw std::logic_error("animation accessor outside the buffer");
    }
    const unsigned char* data = model.buffers[0].data.data() + v.byteOffset + a.byteOffset;
    std::vector<float> out(count);
    for (std::size_t i = 0; i < count; ++i) {
      if (shorts) {
        std::int16_t c;
        std::memcpy(&c, data + i * size, size);
        out[i] = std::max(static_cast<float>(c) / 32767.0f, -1.0f);
      } else {
        std::memcpy(&out[i], data + i * size, size);
      }
    }
    return std::pair{std::move(out), n};
  };
  for (const tinygltf::Animation& animation : model.animations) {
    if (animation.channels.empty()) throw std::logic_error("animation without channels");
    for (const tinygltf::AnimationSampler& sampler : animation.samplers) {
      const auto [times, one] = floats(sampler.input);
      const auto [values, n] = floats(sampler.output);
      if (times.empty() || values.size() != times.size() * static_cast<std::size_t>(n)) {
        throw std::logic_error("animation sampler input/output counts differ");
      }
      for (std::size_t k = 0; k < times.size(); ++k) {
        if (!std::isfinite(times[k]) || (k > 0 && !(times[k] > times[k - 1]))) {
          throw std::logic_error("animation key times not finite and strictly increasing");
        }
      }
      for (std::size_t i = 0; i < values.size(); ++i) {
        if (!std::isfinite(values[i])) throw std::logic_error("non-finite animation value");
      }
      if (n == 4) {
        for (std::size_t k = 0; k < times.size(); ++k) {
          const Eigen::Vector4f q(values[4 * k], values[4 * k + 1], values[4 * k + 2], values[4 * k + 3]);
          // Normalised shorts are unit to their rounding (the validator allows 0.00674).
          if (std::abs(q.norm() - 1.0f) > 1e-4f) throw std::logic_error("non-unit quaternion");
        }
      }
    }
  }
}

}  // namespace

namespace {

// GLB (glTF 2.0 binary container): a 12-byte header, the JSON chunk (padded with spaces) and
// the BIN chunk (padded with zeros), each 4-byte aligned. Written here rather than by tinygltf,
// whose writer copies the whole buffer (hundreds of MiB for a long take) once more first: the
// JSON is tinygltf's for the model with the buffer moved out, its byteLength put back.
void write_glb(tinygltf::Model& model, const std::filesystem::path& out, std::ostream& stream) {
  std::vector<unsigned char> bin = std::move(model.buffers[0].data);
  model.buffers[0].data.clear();
  std::ostringstream text;
  tinygltf::TinyGLTF gltf;
  const bool serialised = gltf.WriteGltfSceneToStream(&model, text, false, false);
  model.buffers[0].data = std::move(bin);
  if (!serialised) throw OutputError(out.string(), "serialising the glTF JSON failed");
  nlohmann::json root = nlohmann::json::parse(text.str());
  const std::vector<unsigned char>& data = model.buffers[0].data;
  root["buffers"][0] = {{"byteLength", data.size()}};
  std::string json_chunk = root.dump();
  while (json_chunk.size() % 4 != 0) json_chunk.push_back(' ');
  const std::size_t bin_padded = (data.size() + 3) / 4 * 4;
  const std::uint64_t total = 12 + 8 + json_chunk.size() + 8 + bin_padded;
  if (total > 0xFFFFFFFFu) throw OutputError(out.string(), "larger than the 4 GiB a GLB file can hold; use .gltf");
  const auto u32 = [&](std::uint64_t v) {
    const std::uint32_t x = static_cast<std::uint32_t>(v);
    const unsigned char le[4] = {static_cast<unsigned char>(x), static_cast<unsigned char>(x >> 8),
                                 static_cast<unsigned char>(x >> 16), static_cast<unsigned char>(x >> 24)};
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
  stream.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
  const char zeros[3] = {0, 0, 0};
  stream.write(zeros, static_cast<std::streamsize>(bin_padded - data.size()));
}

}  // namespace

Eigen::Matrix4d rig_to_gltf(GltfOptions::UpAxis rig_up) {
  Eigen::Matrix4d c = Eigen::Matrix4d::Identity();
  c.topLeftCorner<3, 3>() = kMmToM * axis_rotation(rig_up);
  return c;
}

namespace {

// write_gltf (pose == nullptr: rest = pose 0) and write_gltf_pose (one frame, no takes: the
// nodes' own transforms are that frame).
GltfSummary write_file(const std::filesystem::path& out, const HandRig& rig,
                       std::span<const TriangleMesh> meshes, std::span<const PoseTrack> takes,
                       const PoseTrack* pose, const GltfOptions& options) {
  const std::size_t segments = rig.segments.size();
  assert(segments > 0);
  assert(meshes.size() == segments);
  assert(options.pivots_mm.empty() || options.pivots_mm.size() == segments);
  assert(!options.draco || (options.position_bits >= 1 && options.position_bits <= 30 &&
                            options.normal_bits >= 1 && options.normal_bits <= 30 &&
                            options.uv_bits >= 1 && options.uv_bits <= 30 &&
                            options.color_bits >= 1 && options.color_bits <= 30));

  const std::string extension = out.extension().string();
  const bool binary = extension == ".glb" || extension == ".GLB";
  if (!binary && extension != ".gltf" && extension != ".GLTF") {
    throw OutputError(out.string(), "the output must end in .glb or .gltf");
  }

  GltfSummary summary;
  std::vector<CheckedTake> checked;
  for (const PoseTrack& take : takes) checked.push_back(check_take(take, segments));

  const Eigen::Matrix3d axes = axis_rotation(options.rig_up);
  const Eigen::Quaterniond axes_q(axes);
  const std::vector<Eigen::Vector3d> pivots_mm =
      !options.pivots_mm.empty() ? options.pivots_mm
      : pose != nullptr          ? estimate_pivots_mm(rig, std::span(pose, 1))
                                 : estimate_pivots_mm(rig, takes);
  std::vector<Eigen::Vector3d> pivots_m(segments);
  for (std::size_t s = 0; s < segments; ++s) {
    assert(pivots_mm[s].allFinite());
    pivots_m[s] = kMmToM * (axes * pivots_mm[s]);
  }

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = options.generator;
  BufferWriter writer(model);
  Materials materials(model, writer, options);
  const bool skin = options.rig == GltfOptions::Rig::skin;
  const bool joints_16bit = segments > 256;

  // Nodes 0..segments-1 are the segments, in rig order; rest pose = pure translations.
  model.nodes.resize(segments);
  for (std::size_t s = 0; s < segments; ++s) {
    tinygltf::Node& node = model.nodes[s];
    node.name = rig.segments[s].name;
    const int parent = rig.segments[s].parent;
    Eigen::Vector3d local = pivots_m[s];
    if (parent >= 0) {
      local -= pivots_m[static_cast<std::size_t>(parent)];
      model.nodes[static_cast<std::size_t>(parent)].children.push_back(static_cast<int>(s));
    }
    node.translation = {local[0], local[1], local[2]};
  }
  if (pose != nullptr) {
    // The pose as the nodes' own TRS: the local keys of a one-frame take.
    const std::vector<NodeKeys> local = node_keys(rig, check_take(*pose, segments), axes_q, pivots_m);
    for (std::size_t s = 0; s < segments; ++s) {
      const Eigen::Vector3d& t = local[s].first_translation;
      model.nodes[s].translation = {t[0], t[1], t[2]};
      if (!is_identity(local[s].first_rotation)) {
        const Eigen::Vector4d q = local[s].first_rotation.coeffs().normalized();  // x y z w
        model.nodes[s].rotation = {q[0], q[1], q[2], q[3]};
      }
    }
  }

  // Meshes: per segment (nodes) or one mesh with one primitive per segment (skin).
  tinygltf::Mesh skin_mesh;
  for (std::size_t s = 0; s < segments; ++s) {
    const TriangleMesh& mesh = meshes[s];
    const std::string source = mesh_source(rig, s);
    if (mesh.triangles.empty()) {
      summary.warnings.push_back(source + ": no triangles; segment '" + rig.segments[s].name +
                                 "' is exported without a mesh");
      continue;
    }
    const Eigen::Vector3d origin = skin ? Eigen::Vector3d::Zero() : pivots_m[s];
    PrimitiveStreams streams = convert_mesh(rig, s, mesh, axes, origin, summary.warnings);
    if (skin) {
      streams.joints.assign(streams.positions.size(),
                            {static_cast<std::uint16_t>(s), 0, 0, 0});
      streams.weights.assign(streams.positions.size(), Eigen::Vector4f(1, 0, 0, 0));
    }
    tinygltf::Primitive primitive = options.draco
                                        ? draco_primitive(writer, streams, options, joints_16bit)
                                        : plain_primitive(writer, streams, joints_16bit);
    primitive.material = materials.for_mesh(mesh, !streams.uvs.empty(), source, summary.warnings);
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
  model.scenes.emplace_back();
  model.scenes[0].name = rig.name;
  model.scenes[0].nodes.push_back(0);
  model.defaultScene = 0;

  if (skin) {
    tinygltf::Skin gltf_skin;
    gltf_skin.name = rig.name.empty() ? "hand" : rig.name;
    std::vector<float> inverse_bind(16 * segments, 0.0f);
    for (std::size_t s = 0; s < segments; ++s) {
      gltf_skin.joints.push_back(static_cast<int>(s));
      Eigen::Matrix4f m = Eigen::Matrix4f::Identity();  // inverse of translate(pivot)
      m.topRightCorner<3, 1>() = (-pivots_m[s]).cast<float>();
      std::memcpy(inverse_bind.data() + 16 * s, m.data(), 16 * sizeof(float));  // column-major
    }
    gltf_skin.skeleton = 0;
    gltf_skin.inverseBindMatrices = writer.add_accessor(
        writer.add_view(inverse_bind.data(), inverse_bind.size() * sizeof(float), 0),
        TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, segments);
    model.skins.push_back(gltf_skin);

    std::string name = (rig.name.empty() ? std::string("hand") : rig.name) + "_mesh";
    while (rig.find_segment(name) >= 0) name += "_";
    if (!skin_mesh.primitives.empty()) {
      skin_mesh.name = name;
      model.meshes.push_back(std::move(skin_mesh));
      tinygltf::Node node;
      node.name = name;
      node.mesh = static_cast<int>(model.meshes.size() - 1);
      node.skin = 0;
      model.nodes.push_back(node);
      model.scenes[0].nodes.push_back(static_cast<int>(model.nodes.size() - 1));
    }
  }

  // Animations, one per take.
  for (std::size_t t = 0; t < checked.size(); ++t) {
    const CheckedTake& take = checked[t];
    const PoseTrack& track = *take.take;
    const std::size_t frames = track.frame_count();
    if (frames == 0) {
      summary.warnings.push_back(take_source(track) + ": no frames; no animation written");
      continue;
    }
    const std::vector<KeySelection>* selection =
        t < options.key_frames.size() && !options.key_frames[t].empty() ? &options.key_frames[t] : nullptr;
    if (selection != nullptr) check_selection(*selection, segments, frames);
    tinygltf::Animation animation;
    animation.name = track.name;
    std::vector<float> times(frames);
    for (std::size_t f = 0; f < frames; ++f) {
      times[f] = static_cast<float>(static_cast<double>(f) / track.fps);
    }
    // One time accessor per distinct frame list (every frame, frame 0, or a selection's).
    std::map<std::vector<std::uint32_t>, int> time_accessors;
    auto input = [&](const std::vector<std::uint32_t>& list) {
      auto [it, inserted] = time_accessors.try_emplace(list, -1);
      if (inserted) {
        std::vector<float> kept(list.size());
        for (std::size_t i = 0; i < list.size(); ++i) kept[i] = times[list[i]];
        it->second = writer.add_accessor(writer.add_view(kept.data(), kept.size() * sizeof(float), 0),
                                         TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, kept.size(),
                                         {kept.front()}, {kept.back()});
      }
      return it->second;
    };
    std::vector<std::uint32_t> every_frame(frames);
    for (std::size_t f = 0; f < frames; ++f) every_frame[f] = static_cast<std::uint32_t>(f);
    const std::vector<std::uint32_t> first_frame{0};
    // values: floats, or (rotations) normalised shorts.
    auto add_channel = [&](int node, const char* path, const auto& values, int type,
                           const std::vector<std::uint32_t>& key_frames) {
      using Component = typename std::decay_t<decltype(values)>::value_type;
      constexpr bool shorts = std::is_same_v<Component, std::int16_t>;
      const std::size_t keys = key_frames.size();
      tinygltf::AnimationSampler sampler;
      sampler.input = input(key_frames);
      sampler.output = writer.add_accessor(
          writer.add_view(values.data(), values.size() * sizeof(Component), 0),
          shorts ? TINYGLTF_COMPONENT_TYPE_SHORT : TINYGLTF_COMPONENT_TYPE_FLOAT, type, keys);
      model.accessors.back().normalized = shorts;
      summary.quantised_rotation_channels += shorts ? 1 : 0;
      sampler.interpolation = "LINEAR";
      animation.samplers.push_back(sampler);
      tinygltf::AnimationChannel channel;
      channel.sampler = static_cast<int>(animation.samplers.size() - 1);
      channel.target_node = node;
      channel.target_path = path;
      animation.channels.push_back(channel);
      ++summary.channels_written;
      summary.keys_written += keys;
    };
    // The frames of one channel to write: the selection's, else all (one when constant).
    auto chosen = [&](const std::vector<std::uint32_t>* selected, bool constant) -> const std::vector<std::uint32_t>& {
      if (selected != nullptr) return *selected;
      return constant ? first_frame : every_frame;
    };
    // values holds `width` floats per frame; keeps those of `list` (in place, in order).
    auto keep = [](std::vector<float>& values, std::size_t width, const std::vector<std::uint32_t>& list) {
      for (std::size_t i = 0; i < list.size(); ++i) {
        std::copy_n(values.begin() + static_cast<std::ptrdiff_t>(width * list[i]), width,
                    values.begin() + static_cast<std::ptrdiff_t>(width * i));
      }
      values.resize(width * list.size());
    };

    // The selection's own key values where it has them (a reduction's fitted keys), else the
    // take's local keys at the selected frames.
    bool selection_has_values = selection != nullptr;
    for (std::size_t s = 0; selection != nullptr && s < segments; ++s) {
      selection_has_values = selection_has_values && !(*selection)[s].rotations.empty() &&
                             !(*selection)[s].translations_mm.empty();
    }
    std::vector<NodeKeys> keys = selection_has_values ? std::vector<NodeKeys>(segments) : node_keys(rig, take, axes_q, pivots_m);
    // Every key of every channel at most, plus alignment: the buffer grows once.
    writer.reserve(frames * sizeof(float) * (1 + 7 * segments) + 64 * segments);
    for (std::size_t s = 0; s < segments; ++s) {
      const auto node = static_cast<int>(s);
      const std::vector<double>& rest = model.nodes[s].translation;
      const Eigen::Vector3d rest_t(rest[0], rest[1], rest[2]);
      NodeKeys& k = keys[s];
      const KeySelection* selected = selection ? &(*selection)[s] : nullptr;

      if (selected != nullptr && !selected->translations_mm.empty()) {
        const std::vector<std::uint32_t>& t_frames = selected->translation_frames;
        std::vector<float> values;
        values.reserve(3 * t_frames.size());
        for (const Eigen::Vector3d& t_mm : selected->translations_mm) {
          const Eigen::Vector3d t = kMmToM * (axes * t_mm);  // exact: the keys are float metres already
          for (int c = 0; c < 3; ++c) values.push_back(static_cast<float>(t[c]));
        }
        if (t_frames.size() == 1 && (kMmToM * (axes * selected->translations_mm[0]) - rest_t).lpNorm<Eigen::Infinity>() <= kConstantTolerance) {
          ++summary.channels_omitted;
        } else {
          add_channel(node, "translation", values, TINYGLTF_TYPE_VEC3, t_frames);
        }
      } else {
        const std::vector<std::uint32_t>& t_frames =
            chosen(selected ? &selected->translation_frames : nullptr, k.translation_constant);
        if (t_frames.size() == 1 && (k.first_translation - rest_t).lpNorm<Eigen::Infinity>() <= kConstantTolerance) {
          ++summary.channels_omitted;
        } else {
          keep(k.translation, 3, t_frames);
          add_channel(node, "translation", k.translation, TINYGLTF_TYPE_VEC3, t_frames);
        }
      }
      std::vector<float>().swap(k.translation);  // in the buffer now

      if (selected != nullptr && !selected->rotations.empty()) {
        const std::vector<std::uint32_t>& r_frames = selected->rotation_frames;
        // The rig→glTF axes are a signed permutation: x y z move exactly, w stays.
        auto gltf_rotation = [&](const Eigen::Quaterniond& q) {
          const Eigen::Vector3d v = axes * q.vec();
          return Eigen::Vector4d(v[0], v[1], v[2], q.w());
        };
        if (r_frames.size() == 1 && is_identity(selected->rotations[0])) {
          ++summary.channels_omitted;
        } else if (selected->rotation_shorts) {
          std::vector<std::int16_t> values;
          values.reserve(4 * r_frames.size());
          for (const Eigen::Quaterniond& q : selected->rotations) {
            const Eigen::Vector4d g = gltf_rotation(q);
            for (int c = 0; c < 4; ++c) values.push_back(static_cast<std::int16_t>(std::lround(g[c] * 32767.0)));
          }
          add_channel(node, "rotation", values, TINYGLTF_TYPE_VEC4, r_frames);
        } else {
          std::vector<float> values;
          values.reserve(4 * r_frames.size());
          for (const Eigen::Quaterniond& q : selected->rotations) {
            const Eigen::Vector4d g = gltf_rotation(q);
            for (int c = 0; c < 4; ++c) values.push_back(static_cast<float>(g[c]));
          }
          add_channel(node, "rotation", values, TINYGLTF_TYPE_VEC4, r_frames);
        }
      } else {
        const std::vector<std::uint32_t>& r_frames =
            chosen(selected ? &selected->rotation_frames : nullptr, k.rotation_constant);
        if (r_frames.size() == 1 && is_identity(k.first_rotation)) {
          ++summary.channels_omitted;
        } else {
          keep(k.rotation, 4, r_frames);
          add_channel(node, "rotation", k.rotation, TINYGLTF_TYPE_VEC4, r_frames);
        }
      }
      std::vector<float>().swap(k.rotation);
    }
    if (animation.channels.empty()) {
      // glTF needs at least one channel: keep the take, with the root at rest.
      summary.warnings.push_back(take_source(track) +
                                 ": no segment moves; written as one rest key of the root");
      const std::vector<double>& rest = model.nodes[0].translation;
      add_channel(0, "translation",
                  std::vector<float>{static_cast<float>(rest[0]), static_cast<float>(rest[1]),
                                     static_cast<float>(rest[2])},
                  TINYGLTF_TYPE_VEC3, first_frame);
      --summary.channels_omitted;
    }
    model.animations.push_back(std::move(animation));
  }
  check_animations(model);

  if (options.draco) {
    model.extensionsUsed.push_back(kDracoExtension);
    model.extensionsRequired.push_back(kDracoExtension);
  }
  summary.pivots_mm = pivots_mm;
  summary.nodes = model.nodes.size();
  summary.meshes = model.meshes.size();
  summary.animations = model.animations.size();

  AtomicFile file(out, binary);
  if (binary && !model.buffers[0].data.empty()) {
    write_glb(model, out, file.stream());
  } else {
    tinygltf::TinyGLTF gltf;
    if (!gltf.WriteGltfSceneToStream(&model, file.stream(), !binary, binary)) {
      throw OutputError(out.string(), "writing the glTF stream failed");
    }
  }
  if (!file.stream()) throw OutputError(out.string(), "writing the glTF stream failed");
  file.commit();
  std::error_code error;
  summary.bytes_written = std::filesystem::file_size(out, error);
  return summary;
}

}  // namespace

GltfSummary write_gltf(const std::filesystem::path& out, const HandRig& rig,
                       std::span<const TriangleMesh> meshes, std::span<const PoseTrack> takes,
                       const GltfOptions& options) {
  return write_file(out, rig, meshes, takes, nullptr, options);
}

GltfSummary write_gltf_pose(const std::filesystem::path& out, const HandRig& rig,
                            std::span<const TriangleMesh> meshes, std::span<const RigidMotion> world,
                            const GltfOptions& options) {
  assert(world.size() == rig.segments.size());
  PoseTrack pose;
  pose.name = "pose";
  pose.fps = 1.0;
  pose.segment_count = rig.segments.size();
  pose.motions.assign(world.begin(), world.end());
  return write_file(out, rig, meshes, {}, &pose, options);
}

}  // namespace glovebake
