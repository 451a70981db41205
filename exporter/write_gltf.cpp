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
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <type_traits>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <tiny_gltf.h>

#include <nlohmann/json.hpp>
#pragma GCC diagnostic pop

#include "core/atomic_file.h"
#include "core/errors.h"
#include "exporter/encode_draco_primitive.h"
#include "exporter/node_keys.h"
#include "importers/reencode_as_png.h"

namespace glovebake {
namespace {

using detail::kConstantTolerance;
using detail::node_keys;
using detail::NodeKeys;
using detail::PrimitiveStreams;
using detail::take_source;
using detail::TakeKeys;

constexpr double kMmToM = 0.001;
constexpr int kArrayBuffer = TINYGLTF_TARGET_ARRAY_BUFFER;
constexpr int kElementArrayBuffer = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;
// A motion's quaternion may be this far from unit length before it is an error (then normalised).
constexpr double kUnitQuaternionTolerance = 1e-6;
constexpr const char* kDracoExtension = "KHR_draco_mesh_compression";

Eigen::Matrix3d axis_rotation(GltfOptions::UpAxis rig_up) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  if (rig_up == GltfOptions::UpAxis::z_up) {
    r << 1, 0, 0,  // glTF x =  X
        0, 0, 1,   // glTF y =  Z
        0, -1, 0;  // glTF z = -Y
  }
  return r;
}

std::string mesh_source(const HandRig& rig, std::size_t segment) {
  const Segment& s = rig.segments[segment];
  return s.mesh_path.empty() ? "mesh of segment '" + s.name + "'" : s.mesh_path;
}

// The one binary buffer, as a list of views laid out 4-byte aligned: small arrays (meshes,
// key times) copied in, and key arrays referenced where node_keys computed them (hundreds of
// MiB for a long take: copying them once more would cost as much as computing them). Written
// out view by view.
class BufferWriter {
 public:
  explicit BufferWriter(tinygltf::Model& model) : model_(model) { model_.buffers.emplace_back(); }

  /// Copies `size` bytes; returns the bufferView index.
  int add_view(const void* data, std::size_t size, int target) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    const std::size_t at = owned_.size();
    owned_.insert(owned_.end(), bytes, bytes + size);
    return add(Slice{nullptr, at, size}, target);
  }

  /// References `size` bytes at `data`, which must stay unchanged until the buffer is written.
  int add_external_view(const void* data, std::size_t size, int target) {
    return add(Slice{static_cast<const unsigned char*>(data), 0, size}, target);
  }

  const unsigned char* view_data(int view) const {
    const Slice& slice = slices_.at(static_cast<std::size_t>(view));
    return slice.external != nullptr ? slice.external : owned_.data() + slice.owned_at;
  }

  std::size_t size() const { return size_; }

  /// Writes the buffer's bytes (views and the zeros between them) to `out`.
  void write(std::ostream& out) const {
    static constexpr char kZeros[4] = {0, 0, 0, 0};
    std::size_t at = 0;
    for (std::size_t v = 0; v < slices_.size(); ++v) {
      const std::size_t offset = model_.bufferViews[v].byteOffset;
      out.write(kZeros, static_cast<std::streamsize>(offset - at));
      out.write(reinterpret_cast<const char*>(view_data(static_cast<int>(v))),
                static_cast<std::streamsize>(slices_[v].size));
      at = offset + slices_[v].size;
    }
  }

  /// The buffer as one array (for a .gltf, whose buffer is a data URI).
  std::vector<unsigned char> bytes() const {
    std::vector<unsigned char> out(size_, 0);
    for (std::size_t v = 0; v < slices_.size(); ++v) {
      std::copy_n(view_data(static_cast<int>(v)), slices_[v].size,
                  out.begin() + model_.bufferViews[v].byteOffset);
    }
    return out;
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
  struct Slice {
    const unsigned char* external;  // else owned_ from owned_at
    std::size_t owned_at;
    std::size_t size;
  };

  int add(const Slice& slice, int target) {
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = (size_ + 3) / 4 * 4;
    view.byteLength = slice.size;
    view.target = target;
    size_ = view.byteOffset + slice.size;
    model_.bufferViews.push_back(view);
    slices_.push_back(slice);
    assert(slices_.size() == model_.bufferViews.size());
    return static_cast<int>(model_.bufferViews.size() - 1);
  }

  tinygltf::Model& model_;
  std::vector<unsigned char> owned_;
  std::vector<Slice> slices_;
  std::size_t size_ = 0;
};

// A take's rate must be positive and its key times distinct once rounded to float. (Its
// motions are checked as node_keys reads them.)
void check_take_times(const TakeStream& take) {
  if (!std::isfinite(take.fps) || take.fps <= 0.0) {
    throw InputError(take_source(take), "fps",
                     "frame rate must be positive, is " + std::to_string(take.fps));
  }
  float previous = -std::numeric_limits<float>::infinity();
  for (std::size_t f = 0; f < take.frames; ++f) {
    const auto t = static_cast<float>(static_cast<double>(f) / take.fps);
    if (!(t > previous) || !std::isfinite(t)) {
      throw InputError(take_source(take), "frame " + std::to_string(f),
                       "key time is not distinct from the previous one in float seconds "
                       "(fps " +
                           std::to_string(take.fps) + " too high for the take length)");
    }
    previous = t;
  }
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

bool is_identity(const Eigen::Quaterniond& q) {
  const Eigen::Vector4d c = q.coeffs();  // x y z w
  return (c - Eigen::Vector4d(0, 0, 0, 1)).lpNorm<Eigen::Infinity>() <= kConstantTolerance ||
         (c + Eigen::Vector4d(0, 0, 0, 1)).lpNorm<Eigen::Infinity>() <= kConstantTolerance;
}

// A key selection must fit its take: one entry per segment, each channel ascending frames,
// one key {0} or the first and the last frame. A violation is the caller's bug.
void check_selection(const std::vector<KeySelection>& selection, std::size_t segments,
                     std::size_t frames) {
  if (selection.size() != segments)
    throw std::invalid_argument("key selection: one entry per segment expected");
  for (const KeySelection& s : selection) {
    for (const std::vector<std::uint32_t>* list : {&s.rotation_frames, &s.translation_frames}) {
      const bool ok = list->size() == 1
                          ? list->front() == 0
                          : list->size() > 1 && list->front() == 0 && list->back() == frames - 1 &&
                                std::is_sorted(list->begin(), list->end()) &&
                                std::adjacent_find(list->begin(), list->end()) == list->end();
      if (!ok)
        throw std::invalid_argument(
            "key selection: a channel's frames are not {0} or 0 .. last ascending");
    }
    if ((!s.rotations.empty() && s.rotations.size() != s.rotation_frames.size()) ||
        (!s.translations_mm.empty() && s.translations_mm.size() != s.translation_frames.size())) {
      throw std::invalid_argument("key selection: values are not one per frame");
    }
  }
}

// An animation accessor's values as a reader decodes them (floats; normalised shorts for
// rotations), read in place.
class AnimationValues {
 public:
  AnimationValues(const tinygltf::Model& model, const BufferWriter& writer, int accessor_index) {
    const tinygltf::Accessor& a = model.accessors.at(static_cast<std::size_t>(accessor_index));
    const tinygltf::BufferView& v = model.bufferViews.at(static_cast<std::size_t>(a.bufferView));
    width_ = static_cast<std::size_t>(
        tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type)));
    count_ = a.count;
    shorts_ = a.componentType == TINYGLTF_COMPONENT_TYPE_SHORT;
    if (!shorts_ && a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
      throw std::logic_error("animation accessor type");
    if (shorts_ && !a.normalized) throw std::logic_error("animation shorts not normalized");
    if (a.byteOffset + count_ * width_ * (shorts_ ? 2 : 4) > v.byteLength) {
      throw std::logic_error("animation accessor outside its view");
    }
    data_ = writer.view_data(a.bufferView) + a.byteOffset;
  }
  std::size_t count() const { return count_; }
  std::size_t width() const { return width_; }
  float operator()(std::size_t key, std::size_t component) const {
    const std::size_t i = key * width_ + component;
    if (shorts_) {
      std::int16_t c;
      std::memcpy(&c, data_ + 2 * i, 2);
      return std::max(static_cast<float>(c) / 32767.0f, -1.0f);
    }
    float f;
    std::memcpy(&f, data_ + 4 * i, 4);
    return f;
  }

 private:
  const unsigned char* data_ = nullptr;
  std::size_t width_ = 0, count_ = 0;
  bool shorts_ = false;
};

// Checks the finished model's animations the way a validator would; a failure is a bug here.
void check_animations(const tinygltf::Model& model, const BufferWriter& writer) {
  for (const tinygltf::Animation& animation : model.animations) {
    if (animation.channels.empty()) throw std::logic_error("animation without channels");
    std::set<int> checked_inputs;
    for (const tinygltf::AnimationSampler& sampler : animation.samplers) {
      const AnimationValues times(model, writer, sampler.input);
      const AnimationValues values(model, writer, sampler.output);
      if (times.count() == 0 || times.width() != 1 || values.count() != times.count()) {
        throw std::logic_error("animation sampler input/output counts differ");
      }
      if (checked_inputs.insert(sampler.input).second) {
        for (std::size_t k = 0; k < times.count(); ++k) {
          if (!std::isfinite(times(k, 0)) || (k > 0 && !(times(k, 0) > times(k - 1, 0)))) {
            throw std::logic_error("animation key times not finite and strictly increasing");
          }
        }
      }
      for (std::size_t k = 0; k < values.count(); ++k) {
        float norm2 = 0.0f;
        for (std::size_t c = 0; c < values.width(); ++c) {
          const float x = values(k, c);
          if (!std::isfinite(x)) throw std::logic_error("non-finite animation value");
          norm2 += x * x;
        }
        // Normalised shorts are unit to their rounding (the validator allows 0.00674).
        if (values.width() == 4 && std::abs(std::sqrt(norm2) - 1.0f) > 1e-4f) {
          throw std::logic_error("non-unit quaternion");
        }
      }
    }
  }
}

}  // namespace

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

}  // namespace

Eigen::Matrix4d rig_to_gltf(GltfOptions::UpAxis rig_up) {
  Eigen::Matrix4d c = Eigen::Matrix4d::Identity();
  c.topLeftCorner<3, 3>() = kMmToM * axis_rotation(rig_up);
  return c;
}

namespace {

// write_gltf and write_gltf_streamed (pose == nullptr: rest = pose 0), and write_gltf_pose (one
// frame, no takes: the nodes' own transforms are that frame). pivots_mm: one per segment.
GltfSummary write_file(const std::filesystem::path& out, const HandRig& rig,
                       std::span<const TriangleMesh> meshes, std::span<const TakeStream> takes,
                       std::span<const Eigen::Vector3d> pivots_mm, const TakeStream* pose,
                       const GltfOptions& options, const KeyProgressFn& key_progress) {
  const std::size_t segments = rig.segments.size();
  assert(segments > 0);
  assert(meshes.size() == segments);
  assert(pivots_mm.size() == segments);
  assert(!options.draco ||
         (options.position_bits >= 1 && options.position_bits <= 30 && options.normal_bits >= 1 &&
          options.normal_bits <= 30 && options.uv_bits >= 1 && options.uv_bits <= 30 &&
          options.color_bits >= 1 && options.color_bits <= 30));

  const std::string extension = out.extension().string();
  const bool binary = extension == ".glb" || extension == ".GLB";
  if (!binary && extension != ".gltf" && extension != ".GLTF") {
    throw OutputError(out.string(), "the output must end in .glb or .gltf");
  }

  GltfSummary summary;
  const Eigen::Matrix3d axes = axis_rotation(options.rig_up);
  std::vector<Eigen::Vector3d> pivots_m(segments);
  for (std::size_t s = 0; s < segments; ++s) {
    assert(pivots_mm[s].allFinite());
    pivots_m[s] = kMmToM * (axes * pivots_mm[s]);
  }
  const unsigned threads = std::max(1u, options.threads);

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
    const TakeKeys local = node_keys(rig, *pose, axes, pivots_m, kUnitQuaternionTolerance, 1);
    for (std::size_t s = 0; s < segments; ++s) {
      const Eigen::Vector3d& t = local.nodes[s].first_translation;
      model.nodes[s].translation = {t[0], t[1], t[2]};
      if (!is_identity(local.nodes[s].first_rotation)) {
        const Eigen::Vector4d q = local.nodes[s].first_rotation.coeffs().normalized();  // x y z w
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
      streams.joints.assign(streams.positions.size(), {static_cast<std::uint16_t>(s), 0, 0, 0});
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

  // Animations, one per take. The key arrays stay where node_keys put them until the file
  // is written (the buffer references them).
  std::vector<TakeKeys> take_keys;
  take_keys.reserve(takes.size());
  std::size_t total_frames = 0, frames_before = 0;
  for (const TakeStream& take : takes) total_frames += take.frames;
  for (std::size_t t = 0; t < takes.size(); ++t) {
    const TakeStream& take = takes[t];
    const std::size_t frames = take.frames;
    if (frames == 0) {
      summary.warnings.push_back(take_source(take) + ": no frames; no animation written");
      continue;
    }
    const std::vector<KeySelection>* selection = take.keys.empty() ? nullptr : &take.keys;
    if (selection != nullptr) check_selection(*selection, segments, frames);
    tinygltf::Animation animation;
    animation.name = take.name;
    std::vector<float> times(frames);
    for (std::size_t f = 0; f < frames; ++f) {
      times[f] = static_cast<float>(static_cast<double>(f) / take.fps);
    }
    // One time accessor per distinct frame list (every frame, frame 0, or a selection's).
    std::map<std::vector<std::uint32_t>, int> time_accessors;
    auto input = [&](const std::vector<std::uint32_t>& list) {
      auto [it, inserted] = time_accessors.try_emplace(list, -1);
      if (inserted) {
        std::vector<float> kept(list.size());
        for (std::size_t i = 0; i < list.size(); ++i) kept[i] = times[list[i]];
        it->second =
            writer.add_accessor(writer.add_view(kept.data(), kept.size() * sizeof(float), 0),
                                TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, kept.size(),
                                {kept.front()}, {kept.back()});
      }
      return it->second;
    };
    std::vector<std::uint32_t> every_frame(frames);
    for (std::size_t f = 0; f < frames; ++f) every_frame[f] = static_cast<std::uint32_t>(f);
    const std::vector<std::uint32_t> first_frame{0};
    // `view` holds the keys of `key_frames`: floats, or (rotations) normalised shorts.
    auto add_channel = [&](int node, const char* path, int view, bool shorts, int type,
                           const std::vector<std::uint32_t>& key_frames) {
      const std::size_t keys = key_frames.size();
      tinygltf::AnimationSampler sampler;
      sampler.input = input(key_frames);
      sampler.output = writer.add_accessor(
          view, shorts ? TINYGLTF_COMPONENT_TYPE_SHORT : TINYGLTF_COMPONENT_TYPE_FLOAT, type, keys);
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
    // Keys of a node's channel from node_keys: `width` floats per frame at `values`. Every frame
    // (or the first, constant) are referenced in place; a selection's frames are copied out.
    auto add_computed = [&](int node, const char* path, const float* values, std::size_t width,
                            int type, const std::vector<std::uint32_t>& key_frames) {
      int view = -1;
      if (&key_frames == &every_frame || &key_frames == &first_frame) {
        view = writer.add_external_view(values, key_frames.size() * width * sizeof(float), 0);
      } else {
        std::vector<float> kept(width * key_frames.size());
        for (std::size_t i = 0; i < key_frames.size(); ++i) {
          std::copy_n(values + width * key_frames[i], width,
                      kept.begin() + static_cast<std::ptrdiff_t>(width * i));
        }
        view = writer.add_view(kept.data(), kept.size() * sizeof(float), 0);
      }
      add_channel(node, path, view, false, type, key_frames);
    };
    // The frames of one channel to write: the selection's, else all (one when constant).
    auto chosen = [&](const std::vector<std::uint32_t>* selected,
                      bool constant) -> const std::vector<std::uint32_t>& {
      if (selected != nullptr) return *selected;
      return constant ? first_frame : every_frame;
    };

    // The selection's own key values where it has them (a reduction's fitted keys), else the
    // take's local keys (at the selected frames).
    bool selection_has_values = selection != nullptr;
    for (std::size_t s = 0; selection != nullptr && s < segments; ++s) {
      selection_has_values = selection_has_values && !(*selection)[s].rotations.empty() &&
                             !(*selection)[s].translations_mm.empty();
    }
    std::function<void(std::size_t)> progress;
    if (key_progress) {
      progress = [&](std::size_t done) { key_progress(frames_before + done, total_frames); };
    }
    take_keys.push_back(
        selection_has_values
            ? TakeKeys{}
            : node_keys(rig, take, axes, pivots_m, kUnitQuaternionTolerance, threads, progress));
    frames_before += frames;
    const TakeKeys& keys = take_keys.back();
    for (std::size_t s = 0; s < segments; ++s) {
      const auto node = static_cast<int>(s);
      const std::vector<double>& rest = model.nodes[s].translation;
      const Eigen::Vector3d rest_t(rest[0], rest[1], rest[2]);
      const KeySelection* selected = selection ? &(*selection)[s] : nullptr;

      if (selected != nullptr && !selected->translations_mm.empty()) {
        const std::vector<std::uint32_t>& t_frames = selected->translation_frames;
        std::vector<float> values;
        values.reserve(3 * t_frames.size());
        for (const Eigen::Vector3d& t_mm : selected->translations_mm) {
          const Eigen::Vector3d t =
              kMmToM * (axes * t_mm);  // exact: the keys are float metres already
          for (int c = 0; c < 3; ++c) values.push_back(static_cast<float>(t[c]));
        }
        if (t_frames.size() == 1 &&
            (kMmToM * (axes * selected->translations_mm[0]) - rest_t).lpNorm<Eigen::Infinity>() <=
                kConstantTolerance) {
          ++summary.channels_omitted;
        } else {
          add_channel(node, "translation",
                      writer.add_view(values.data(), values.size() * sizeof(float), 0), false,
                      TINYGLTF_TYPE_VEC3, t_frames);
        }
      } else {
        const NodeKeys& k = keys.nodes[s];
        const std::vector<std::uint32_t>& t_frames =
            chosen(selected ? &selected->translation_frames : nullptr, k.translation_constant);
        if (t_frames.size() == 1 &&
            (k.first_translation - rest_t).lpNorm<Eigen::Infinity>() <= kConstantTolerance) {
          ++summary.channels_omitted;
        } else {
          add_computed(node, "translation", k.translation, 3, TINYGLTF_TYPE_VEC3, t_frames);
        }
      }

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
            for (int c = 0; c < 4; ++c)
              values.push_back(static_cast<std::int16_t>(std::lround(g[c] * 32767.0)));
          }
          add_channel(node, "rotation",
                      writer.add_view(values.data(), values.size() * sizeof(std::int16_t), 0), true,
                      TINYGLTF_TYPE_VEC4, r_frames);
        } else {
          std::vector<float> values;
          values.reserve(4 * r_frames.size());
          for (const Eigen::Quaterniond& q : selected->rotations) {
            const Eigen::Vector4d g = gltf_rotation(q);
            for (int c = 0; c < 4; ++c) values.push_back(static_cast<float>(g[c]));
          }
          add_channel(node, "rotation",
                      writer.add_view(values.data(), values.size() * sizeof(float), 0), false,
                      TINYGLTF_TYPE_VEC4, r_frames);
        }
      } else {
        const NodeKeys& k = keys.nodes[s];
        const std::vector<std::uint32_t>& r_frames =
            chosen(selected ? &selected->rotation_frames : nullptr, k.rotation_constant);
        if (r_frames.size() == 1 && is_identity(k.first_rotation)) {
          ++summary.channels_omitted;
        } else {
          add_computed(node, "rotation", k.rotation, 4, TINYGLTF_TYPE_VEC4, r_frames);
        }
      }
    }
    if (animation.channels.empty()) {
      // glTF needs at least one channel: keep the take, with the root at rest.
      summary.warnings.push_back(take_source(take) +
                                 ": no segment moves; written as one rest key of the root");
      const std::vector<double>& rest = model.nodes[0].translation;
      const std::vector<float> value{static_cast<float>(rest[0]), static_cast<float>(rest[1]),
                                     static_cast<float>(rest[2])};
      add_channel(0, "translation", writer.add_view(value.data(), value.size() * sizeof(float), 0),
                  false, TINYGLTF_TYPE_VEC3, first_frame);
      --summary.channels_omitted;
    }
    model.animations.push_back(std::move(animation));
  }
  check_animations(model, writer);

  if (options.draco) {
    model.extensionsUsed.push_back(kDracoExtension);
    model.extensionsRequired.push_back(kDracoExtension);
  }
  summary.nodes = model.nodes.size();
  summary.meshes = model.meshes.size();
  summary.animations = model.animations.size();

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
  summary.bytes_written = std::filesystem::file_size(out, error);
  return summary;
}

}  // namespace

GltfSummary write_gltf(const std::filesystem::path& out, const HandRig& rig,
                       std::span<const TriangleMesh> meshes, std::span<const PoseTrack> takes,
                       std::span<const Eigen::Vector3d> pivots_mm, const GltfOptions& options) {
  std::vector<TakeStream> streams;
  for (const PoseTrack& track : takes) {
    assert(track.segment_count == rig.segments.size());
    assert(track.motions.size() == track.frame_count() * track.segment_count);
    streams.push_back(stream_of(track));
  }
  return write_gltf_streamed(out, rig, meshes, streams, pivots_mm, options);
}

GltfSummary write_gltf_streamed(const std::filesystem::path& out, const HandRig& rig,
                                std::span<const TriangleMesh> meshes,
                                std::span<const TakeStream> takes,
                                std::span<const Eigen::Vector3d> pivots_mm,
                                const GltfOptions& options, const KeyProgressFn& progress) {
  for (const TakeStream& take : takes) check_take_times(take);
  return write_file(out, rig, meshes, takes, pivots_mm, nullptr, options, progress);
}

GltfSummary write_gltf_pose(const std::filesystem::path& out, const HandRig& rig,
                            std::span<const TriangleMesh> meshes,
                            std::span<const RigidMotion> world,
                            std::span<const Eigen::Vector3d> pivots_mm,
                            const GltfOptions& options) {
  assert(world.size() == rig.segments.size());
  PoseTrack pose;
  pose.name = "pose";
  pose.fps = 1.0;
  pose.segment_count = rig.segments.size();
  pose.motions.assign(world.begin(), world.end());
  const TakeStream stream = stream_of(pose);
  return write_file(out, rig, meshes, {}, pivots_mm, &stream, options, {});
}

}  // namespace glovebake
