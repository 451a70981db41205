#include "importers/read_gltf_motion.h"

#include <draco/compression/decode.h>
#include <draco/core/decoder_buffer.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

#include "core/errors.h"
#include "importers/tinygltf.h"

namespace glovebake {
namespace {

struct Trs {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  bool has_matrix = false;
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();

  Eigen::Matrix4d to_matrix() const {
    if (has_matrix) return matrix;
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = rotation.normalized().toRotationMatrix() * scale.asDiagonal();
    m.topRightCorner<3, 1>() = translation;
    return m;
  }
};

// --- What tinygltf (tiny_gltf.h 2.8) trusts in a file, checked before it reads it:
//   - a GLB's BIN chunk length: it checks the chunk against the file size without the chunk's
//     8-byte header, so a chunk reaching up to 8 bytes past the file is read past its end;
//   - KHR_draco_mesh_compression, which it decodes while parsing (ParseDracoExtension): the
//     buffer view, its buffer, the primitive's accessors and the Draco attribute ids are used
//     without a range check, a component type it has no size for (5127-5129) makes it allocate
//     (size_t)-1 bytes, and a Draco attribute of more than 4 components overruns its 4-value
//     buffer. So each such extension is checked on the file's JSON and its Draco data decoded
//     here first.
using nlohmann::json;

std::uint32_t le32(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + i])) << (8 * i);
  return v;
}

// An integer property as tinygltf reads it (int64 cast to int); nullopt for anything else.
std::optional<int> as_int(const json& object, const char* key) {
  if (!object.is_object()) return std::nullopt;
  auto it = object.find(key);
  if (it == object.end() || !it->is_number_integer()) return std::nullopt;
  return static_cast<int>(it->get<std::int64_t>());
}

std::string decode_base64(std::string_view text) {
  std::string out;
  std::uint32_t bits = 0;
  int count = 0;
  for (char c : text) {
    int v = c >= 'A' && c <= 'Z'   ? c - 'A'
            : c >= 'a' && c <= 'z' ? c - 'a' + 26
            : c >= '0' && c <= '9' ? c - '0' + 52
            : c == '+'             ? 62
            : c == '/'             ? 63
                                   : -1;
    if (v < 0) continue;
    bits = (bits << 6) | static_cast<std::uint32_t>(v);
    if ((count += 6) >= 8) out += static_cast<char>((bits >> (count -= 8)) & 0xFFu);
  }
  return out;
}

std::string percent_decoded(const std::string& uri) {
  std::string out;
  for (std::size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() &&
        std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
      out += static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

class GltfPrecheck {
 public:
  GltfPrecheck(const std::filesystem::path& path, std::string source)
      : path_(path), source_(std::move(source)) {}

  void run() {
    // A directory (the file, or a buffer's or image's uri) would make tinygltf allocate 2^63 - 1
    // bytes (the size seeking to its end gives) and our reading throw.
    regular_file(path_, "");
    std::ifstream in(path_, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    std::string_view text = bytes;
    if (bytes.size() >= 20 && bytes.compare(0, 4, "glTF") == 0) {
      const std::uint64_t length = std::min<std::uint64_t>(le32(bytes, 8), bytes.size());
      const std::uint64_t json_end = 20 + std::uint64_t{le32(bytes, 12)};
      if (json_end > length) return;  // tinygltf refuses it
      text = std::string_view(bytes).substr(20, json_end - 20);
      if (json_end + 8 <= length) {
        const std::uint64_t bin = le32(bytes, json_end);
        if (json_end + 8 + bin > length) {
          fail("byte " + std::to_string(json_end),
               "the BIN chunk of " + std::to_string(bin) + " bytes runs past the end of the file");
        }
        bin_ = bytes.substr(json_end + 8, bin);
        binary_ = true;
      }
    }
    const json document = json::parse(text.begin(), text.end(), nullptr, false);
    if (document.is_discarded() || !document.is_object()) return;  // tinygltf reports it
    for (const char* kind : {"buffers", "images"}) {
      const json& entries = array(document, kind);
      for (std::size_t i = 0; i < entries.size(); ++i) {
        auto uri = entries[i].is_object() ? entries[i].find("uri") : entries[i].end();
        if (uri == entries[i].end() || !uri->is_string()) continue;
        const std::string text = uri->get<std::string>();
        if (text.rfind("data:", 0) == 0) continue;
        regular_file(path_.parent_path() / percent_decoded(text),
                     "/" + std::string(kind) + "/" + std::to_string(i) + "/uri");
      }
    }
    check_draco(document);
  }

 private:
  [[noreturn]] void fail(const std::string& place, const std::string& what) const {
    throw InputError(source_, place, what);
  }

  // Throws unless `file` is missing (tinygltf reports that) or a regular file.
  void regular_file(const std::filesystem::path& file, const std::string& place) const {
    std::error_code error;
    if (std::filesystem::exists(file, error) && !std::filesystem::is_regular_file(file, error))
      fail(place, file.string() + " is not a regular file");
  }

  static const json& array(const json& object, const char* key) {
    static const json empty = json::array();
    if (!object.is_object()) return empty;
    auto it = object.find(key);
    return it != object.end() && it->is_array() ? *it : empty;
  }

  // The bytes of buffer b: the GLB's BIN chunk, a data: URI, or a file beside this one.
  const std::string& buffer(const json& document, int b) {
    auto cached = buffers_.find(b);
    if (cached != buffers_.end()) return cached->second;
    const json& entry = array(document, "buffers")[static_cast<std::size_t>(b)];
    std::string data;
    auto uri = entry.is_object() ? entry.find("uri") : entry.end();
    if (!entry.is_object() || uri == entry.end() || !uri->is_string()) {
      data = binary_ && b == 0 ? bin_ : std::string();
    } else {
      const std::string text = uri->get<std::string>();
      const std::size_t comma = text.find(',');
      if (text.rfind("data:", 0) == 0 && comma != std::string::npos) {
        data = decode_base64(std::string_view(text).substr(comma + 1));
      } else {
        std::ifstream in(path_.parent_path() / percent_decoded(text), std::ios::binary);
        data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      }
    }
    return buffers_[b] = std::move(data);
  }

  void check_draco(const json& document) {
    const json& views = array(document, "bufferViews");
    const json& accessors = array(document, "accessors");
    const std::size_t buffer_count = array(document, "buffers").size();
    std::set<int> decoded;  // tinygltf decodes a buffer view once, for its first primitive
    const json& meshes = array(document, "meshes");
    for (std::size_t m = 0; m < meshes.size(); ++m) {
      const json& primitives = array(meshes[m], "primitives");
      for (std::size_t p = 0; p < primitives.size(); ++p) {
        const json& primitive = primitives[p];
        if (!primitive.is_object()) continue;
        auto extensions = primitive.find("extensions");
        if (extensions == primitive.end() || !extensions->is_object()) continue;
        auto draco = extensions->find("KHR_draco_mesh_compression");
        if (draco == extensions->end() || !draco->is_object()) continue;
        const std::string where = "/meshes/" + std::to_string(m) + "/primitives/" +
                                  std::to_string(p) + "/extensions/KHR_draco_mesh_compression";
        const std::optional<int> view = as_int(*draco, "bufferView");
        auto attributes = draco->find("attributes");
        if (!view || attributes == draco->end() || !attributes->is_object()) continue;
        if (*view < 0 || static_cast<std::size_t>(*view) >= views.size())
          fail(where + "/bufferView", "buffer view " + std::to_string(*view) + " does not exist");
        if (!decoded.insert(*view).second) continue;
        const json& v = views[static_cast<std::size_t>(*view)];
        const std::optional<int> b = as_int(v, "buffer");
        if (!b || *b < 0 || static_cast<std::size_t>(*b) >= buffer_count)
          fail("/bufferViews/" + std::to_string(*view) + "/buffer", "buffer does not exist");
        const auto number = [&](const char* key) {
          auto it = v.find(key);
          return it != v.end() && it->is_number_unsigned() ? it->get<std::uint64_t>() : 0u;
        };
        const std::string& data = buffer(document, *b);
        const std::uint64_t offset = number("byteOffset"), length = number("byteLength");
        if (offset > data.size() || length > data.size() - offset) {
          fail("/bufferViews/" + std::to_string(*view),
               "the compressed mesh reaches past its buffer's " + std::to_string(data.size()) +
                   " bytes");
        }
        draco::DecoderBuffer compressed;
        compressed.Init(data.data() + offset, length);
        draco::Decoder decoder;
        auto mesh = decoder.DecodeMeshFromBuffer(&compressed);
        if (!mesh.ok()) continue;  // tinygltf stops there too
        const std::string primitive_at =
            "/meshes/" + std::to_string(m) + "/primitives/" + std::to_string(p);
        check_accessor(accessors, as_int(primitive, "indices"), primitive_at + "/indices");
        const json& named = primitive.contains("attributes") ? primitive["attributes"] : json();
        for (auto it = attributes->begin(); it != attributes->end(); ++it) {
          if (!it->is_number_integer() || !named.is_object() || !named.contains(it.key())) break;
          const std::string at = where + "/attributes/" + it.key();
          check_accessor(accessors, as_int(named, it.key().c_str()),
                         primitive_at + "/attributes/" + it.key());
          const auto* attribute = mesh.value()->GetAttributeByUniqueId(
              static_cast<std::uint32_t>(it->get<std::int64_t>()));
          if (attribute == nullptr) fail(at, "no such attribute in the compressed mesh");
          if (attribute->num_components() > 4)
            fail(at,
                 "an attribute of " + std::to_string(attribute->num_components()) + " components");
        }
      }
    }
  }

  void check_accessor(const json& accessors, std::optional<int> index,
                      const std::string& at) const {
    if (!index || *index < 0) return;
    if (static_cast<std::size_t>(*index) >= accessors.size())
      fail(at, "accessor " + std::to_string(*index) + " does not exist");
    const std::optional<int> type =
        as_int(accessors[static_cast<std::size_t>(*index)], "componentType");
    if (type && tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(*type)) <= 0)
      fail("/accessors/" + std::to_string(*index) + "/componentType",
           "unknown component type " + std::to_string(*type));
  }

  std::filesystem::path path_;
  std::string source_;
  bool binary_ = false;
  std::string bin_;
  std::map<int, std::string> buffers_;
};

// Images are not needed; skip decoding them.
bool ignore_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                  const unsigned char*, int, void*) {
  return true;
}

class Reader {
 public:
  Reader(const tinygltf::Model& model, std::string source)
      : model_(model), source_(std::move(source)) {}

  // Accessor values as doubles, `components` per element (normalised integers mapped to 0..1).
  std::vector<double> values(int index, int& components) const {
    if (index < 0 || static_cast<std::size_t>(index) >= model_.accessors.size()) {
      fail("/accessors/" + std::to_string(index), "accessor does not exist");
    }
    const tinygltf::Accessor& a = model_.accessors[static_cast<std::size_t>(index)];
    const std::string place = "/accessors/" + std::to_string(index);
    components = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
    const int size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
    if (components <= 0 || size <= 0) fail(place, "unknown type or component type");
    std::vector<double> out(a.count * static_cast<std::size_t>(components), 0.0);
    if (a.bufferView < 0) return out;  // all zeros (sparse accessors are not used by us)
    if (static_cast<std::size_t>(a.bufferView) >= model_.bufferViews.size()) {
      fail(place + "/bufferView", "buffer view does not exist");
    }
    const tinygltf::BufferView& v = model_.bufferViews[static_cast<std::size_t>(a.bufferView)];
    if (v.buffer < 0 || static_cast<std::size_t>(v.buffer) >= model_.buffers.size()) {
      fail("/bufferViews/" + std::to_string(a.bufferView), "buffer does not exist");
    }
    const std::vector<unsigned char>& data =
        model_.buffers[static_cast<std::size_t>(v.buffer)].data;
    const std::size_t element = static_cast<std::size_t>(size * components);
    const std::size_t stride = v.byteStride ? v.byteStride : element;
    const std::size_t start = v.byteOffset + a.byteOffset;
    if (a.count > 0 && (start + stride * (a.count - 1) + element > data.size() ||
                        stride * (a.count - 1) + element + a.byteOffset > v.byteLength)) {
      fail(place, "accessor reaches past its buffer view");
    }
    for (std::size_t i = 0; i < a.count; ++i) {
      const unsigned char* p = data.data() + start + i * stride;
      for (int c = 0; c < components; ++c) {
        out[i * components + c] = component(p + c * size, a.componentType, a.normalized);
      }
    }
    return out;
  }

  [[noreturn]] void fail(const std::string& place, const std::string& what) const {
    throw InputError(source_, place, what);
  }

 private:
  static double component(const unsigned char* p, int type, bool normalized) {
    auto get = [&](auto zero) {
      decltype(zero) v;
      std::memcpy(&v, p, sizeof v);
      return v;
    };
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT:
        return get(0.0f);
      case TINYGLTF_COMPONENT_TYPE_DOUBLE:
        return get(0.0);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
        const double v = get(std::uint8_t{});
        return normalized ? v / 255.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const double v = get(std::int8_t{});
        return normalized ? std::max(v / 127.0, -1.0) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        const double v = get(std::uint16_t{});
        return normalized ? v / 65535.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        const double v = get(std::int16_t{});
        return normalized ? std::max(v / 32767.0, -1.0) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        return get(std::uint32_t{});
      case TINYGLTF_COMPONENT_TYPE_INT:
        return get(std::int32_t{});
      default:
        return 0.0;
    }
  }

  const tinygltf::Model& model_;
  std::string source_;
};

struct Sampler {
  std::vector<double> times;
  std::vector<double> values;  // per key `width` values (×3 for CUBICSPLINE)
  int width = 0;
  std::string interpolation;
};

// Sampled value of one channel at time t (width 3 or 4).
Eigen::VectorXd sample(const Sampler& s, double t) {
  const int w = s.width;
  const bool cubic = s.interpolation == "CUBICSPLINE";
  auto value = [&](std::size_t k) {
    return Eigen::Map<const Eigen::VectorXd>(s.values.data() + (cubic ? (3 * k + 1) * w : k * w),
                                             w);
  };
  const std::size_t n = s.times.size();
  if (t <= s.times.front() || n == 1) return value(0);
  if (t >= s.times.back()) return value(n - 1);
  const std::size_t k1 = static_cast<std::size_t>(
      std::upper_bound(s.times.begin(), s.times.end(), t) - s.times.begin());
  const std::size_t k0 = k1 - 1;
  const double dt = s.times[k1] - s.times[k0];
  const double u = (t - s.times[k0]) / dt;
  if (s.interpolation == "STEP") return value(k0);
  if (cubic) {
    const Eigen::Map<const Eigen::VectorXd> out0(s.values.data() + (3 * k0 + 2) * w, w);
    const Eigen::Map<const Eigen::VectorXd> in1(s.values.data() + (3 * k1) * w, w);
    const double u2 = u * u, u3 = u2 * u;
    Eigen::VectorXd v = (2 * u3 - 3 * u2 + 1) * value(k0) + (u3 - 2 * u2 + u) * dt * out0 +
                        (-2 * u3 + 3 * u2) * value(k1) + (u3 - u2) * dt * in1;
    if (w == 4) v.normalize();
    return v;
  }
  if (w == 4) {
    const Eigen::Quaterniond a(value(k0)[3], value(k0)[0], value(k0)[1], value(k0)[2]);
    const Eigen::Quaterniond b(value(k1)[3], value(k1)[0], value(k1)[1], value(k1)[2]);
    const Eigen::Quaterniond q = a.normalized().slerp(u, b.normalized());
    return Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
  }
  return (1 - u) * value(k0) + u * value(k1);
}

std::vector<Eigen::Matrix4d> world_matrices(const std::vector<Trs>& local,
                                            const std::vector<int>& parents,
                                            const std::vector<int>& order) {
  std::vector<Eigen::Matrix4d> world(local.size(), Eigen::Matrix4d::Identity());
  for (int n : order) {
    const auto i = static_cast<std::size_t>(n);
    world[i] =
        parents[i] >= 0
            ? Eigen::Matrix4d(world[static_cast<std::size_t>(parents[i])] * local[i].to_matrix())
            : local[i].to_matrix();
  }
  return world;
}

}  // namespace

int GltfMotion::find_node(const std::string& name) const {
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

GltfMotion read_gltf_motion(const std::filesystem::path& path, double sample_rate_hz) {
  const std::string source = path.string();
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(ignore_image, nullptr);
  std::string error, warning;
  GltfPrecheck(path, source).run();
  const std::string extension = path.extension().string();
  const bool ok = (extension == ".glb" || extension == ".GLB")
                      ? loader.LoadBinaryFromFile(&model, &error, &warning, source)
                      : loader.LoadASCIIFromFile(&model, &error, &warning, source);
  if (!ok) throw InputError(source, "byte 0", "not a readable glTF file: " + error);
  const Reader reader(model, source);

  GltfMotion out;
  out.extensions_required = model.extensionsRequired;
  const std::size_t count = model.nodes.size();
  std::vector<int> parents(count, -1);
  std::vector<Trs> rest(count);
  for (std::size_t i = 0; i < count; ++i) {
    const tinygltf::Node& node = model.nodes[i];
    for (int child : node.children) {
      if (child < 0 || static_cast<std::size_t>(child) >= count || parents[child] >= 0) {
        reader.fail("/nodes/" + std::to_string(i) + "/children", "bad or shared child index");
      }
      parents[static_cast<std::size_t>(child)] = static_cast<int>(i);
    }
    Trs& trs = rest[i];
    if (node.matrix.size() == 16) {
      trs.has_matrix = true;
      trs.matrix = Eigen::Map<const Eigen::Matrix4d>(node.matrix.data());  // column-major
    }
    if (node.translation.size() == 3)
      trs.translation = Eigen::Map<const Eigen::Vector3d>(node.translation.data());
    if (node.rotation.size() == 4) {
      trs.rotation = Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1],
                                        node.rotation[2]);
    }
    if (node.scale.size() == 3) trs.scale = Eigen::Map<const Eigen::Vector3d>(node.scale.data());
  }
  // Parents before children (breadth-first from the roots); a cycle leaves nodes unvisited.
  std::vector<int> order;
  for (std::size_t i = 0; i < count; ++i) {
    if (parents[i] < 0) order.push_back(static_cast<int>(i));
  }
  for (std::size_t k = 0; k < order.size(); ++k) {
    for (int child : model.nodes[static_cast<std::size_t>(order[k])].children)
      order.push_back(child);
  }
  if (order.size() != count) reader.fail("/nodes", "the node hierarchy has a cycle");

  const std::vector<Eigen::Matrix4d> rest_world = world_matrices(rest, parents, order);
  for (std::size_t i = 0; i < count; ++i) {
    const tinygltf::Node& node = model.nodes[i];
    GltfNodeInfo info;
    info.name = node.name;
    info.parent = parents[i];
    info.rest_world = rest_world[i];
    info.skin = node.skin;
    if (node.mesh >= 0) {
      if (static_cast<std::size_t>(node.mesh) >= model.meshes.size()) {
        reader.fail("/nodes/" + std::to_string(i) + "/mesh", "mesh does not exist");
      }
      for (const tinygltf::Primitive& primitive : model.meshes[node.mesh].primitives) {
        auto it = primitive.attributes.find("POSITION");
        if (it == primitive.attributes.end()) continue;
        int components = 0;
        const std::vector<double> p = reader.values(it->second, components);
        for (std::size_t v = 0; v + 2 < p.size(); v += 3) {
          info.positions.emplace_back(static_cast<float>(p[v]), static_cast<float>(p[v + 1]),
                                      static_cast<float>(p[v + 2]));
        }
        info.vertex_count += p.size() / 3;
        const std::size_t indices =
            primitive.indices >= 0
                ? model.accessors.at(static_cast<std::size_t>(primitive.indices)).count
                : p.size() / 3;
        info.triangle_count += indices / 3;
      }
    }
    out.nodes.push_back(std::move(info));
  }

  for (std::size_t s = 0; s < model.skins.size(); ++s) {
    const tinygltf::Skin& skin = model.skins[s];
    GltfSkinInfo info;
    info.joints = skin.joints;
    info.skeleton = skin.skeleton;
    info.inverse_bind.assign(skin.joints.size(), Eigen::Matrix4d::Identity());
    if (skin.inverseBindMatrices >= 0) {
      int components = 0;
      const std::vector<double> m = reader.values(skin.inverseBindMatrices, components);
      if (components != 16 || m.size() != 16 * skin.joints.size()) {
        reader.fail("/skins/" + std::to_string(s) + "/inverseBindMatrices",
                    "needs one MAT4 per joint");
      }
      for (std::size_t j = 0; j < skin.joints.size(); ++j) {
        info.inverse_bind[j] = Eigen::Map<const Eigen::Matrix4d>(m.data() + 16 * j);
      }
    }
    out.skins.push_back(std::move(info));
  }

  for (std::size_t a = 0; a < model.animations.size(); ++a) {
    const tinygltf::Animation& animation = model.animations[a];
    const std::string where = "/animations/" + std::to_string(a);
    std::vector<Sampler> samplers;
    for (std::size_t s = 0; s < animation.samplers.size(); ++s) {
      const tinygltf::AnimationSampler& as = animation.samplers[s];
      Sampler sampler;
      int one = 0;
      sampler.times = reader.values(as.input, one);
      sampler.values = reader.values(as.output, sampler.width);
      sampler.interpolation = as.interpolation.empty() ? "LINEAR" : as.interpolation;
      const std::size_t per_key = sampler.interpolation == "CUBICSPLINE" ? 3 : 1;
      if (one != 1 || sampler.times.empty() ||
          sampler.values.size() != sampler.times.size() * per_key * sampler.width) {
        reader.fail(where + "/samplers/" + std::to_string(s), "input and output counts differ");
      }
      if (!std::all_of(sampler.times.begin(), sampler.times.end(),
                       [](double t) { return std::isfinite(t); })) {
        reader.fail(where + "/samplers/" + std::to_string(s), "key times are not finite");
      }
      if (!std::is_sorted(sampler.times.begin(), sampler.times.end())) {
        reader.fail(where + "/samplers/" + std::to_string(s), "key times are not increasing");
      }
      samplers.push_back(std::move(sampler));
    }
    GltfAnimationSamples samples;
    samples.name = animation.name;
    for (const Sampler& s : samplers) {
      samples.times_s.insert(samples.times_s.end(), s.times.begin(), s.times.end());
    }
    std::sort(samples.times_s.begin(), samples.times_s.end());
    samples.times_s.erase(std::unique(samples.times_s.begin(), samples.times_s.end()),
                          samples.times_s.end());
    if (sample_rate_hz > 0 && !samples.times_s.empty()) {
      // Every frame k / rate up to the last key (times as the exporter writes them: float).
      const double end = samples.times_s.back();
      samples.times_s.clear();
      for (std::size_t k = 0;; ++k) {
        const double t = static_cast<float>(static_cast<double>(k) / sample_rate_hz);
        if (t > end) break;
        samples.times_s.push_back(t);
      }
    }
    for (std::size_t i = 0; i < animation.channels.size(); ++i) {
      // Checked here, not only while sampling: an animation without samplers has no key times.
      const tinygltf::AnimationChannel& c = animation.channels[i];
      if (c.target_node < 0 || static_cast<std::size_t>(c.target_node) >= count || c.sampler < 0 ||
          static_cast<std::size_t>(c.sampler) >= samplers.size()) {
        reader.fail(where + "/channels/" + std::to_string(i), "bad node or sampler index");
      }
      GltfChannel channel;
      channel.node = c.target_node;
      channel.path = c.target_path;
      const Sampler& s = samplers[static_cast<std::size_t>(c.sampler)];
      channel.interpolation = s.interpolation;
      channel.times_s = s.times;
      channel.values = s.values;
      channel.width = s.width;
      samples.channels.push_back(std::move(channel));
    }
    for (double t : samples.times_s) {
      std::vector<Trs> local = rest;
      for (std::size_t c = 0; c < animation.channels.size(); ++c) {
        const tinygltf::AnimationChannel& channel = animation.channels[c];
        if (channel.target_node < 0 || static_cast<std::size_t>(channel.target_node) >= count ||
            channel.sampler < 0 || static_cast<std::size_t>(channel.sampler) >= samplers.size()) {
          reader.fail(where + "/channels/" + std::to_string(c), "bad node or sampler index");
        }
        Trs& trs = local[static_cast<std::size_t>(channel.target_node)];
        const Sampler& sampler = samplers[static_cast<std::size_t>(channel.sampler)];
        const std::string& p = channel.target_path;
        const int expected = p == "rotation" ? 4 : 3;
        if ((p == "translation" || p == "rotation" || p == "scale") && sampler.width != expected) {
          reader.fail(where + "/channels/" + std::to_string(c), "output type does not fit " + p);
        }
        if (p == "translation") {
          trs.translation = sample(sampler, t);
        } else if (p == "rotation") {
          const Eigen::VectorXd q = sample(sampler, t);
          trs.rotation = Eigen::Quaterniond(q[3], q[0], q[1], q[2]);
        } else if (p == "scale") {
          trs.scale = sample(sampler, t);
        } else {
          continue;  // morph weights
        }
        trs.has_matrix = false;  // an animated node has TRS (the spec forbids matrix + animation)
      }
      const std::vector<Eigen::Matrix4d> world = world_matrices(local, parents, order);
      samples.world.insert(samples.world.end(), world.begin(), world.end());
    }
    out.animations.push_back(std::move(samples));
  }
  return out;
}

}  // namespace glovebake
