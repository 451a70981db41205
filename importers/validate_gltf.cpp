#include "importers/validate_gltf.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <set>

#include "core/errors.h"
#include "importers/tinygltf.h"
#include "importers/validate_gltf_model.h"

namespace glovebake {
namespace {

// A rotation key is a unit quaternion when its length is within this of 1 (computed in float,
// as a reader decodes it). Normalised shorts meet it; the Khronos validator allows 0.00674.
constexpr float kUnitLengthTolerance = 1e-4f;

std::string type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
    default:
      return "type " + std::to_string(type);
  }
}

// The component types glTF 2.0 allows (5124 INT and 5130 DOUBLE are not among them).
std::string component_name(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return "FLOAT";
    default:
      return {};
  }
}

// A number as short as it reads back; a float (what glTF files hold) as a float.
std::string number(double v) {
  char text[64];
  const auto f = static_cast<float>(v);
  const std::to_chars_result end = static_cast<double>(f) == v
                                       ? std::to_chars(text, text + sizeof text, f)
                                       : std::to_chars(text, text + sizeof text, v);
  return std::string(text, end.ptr);
}

// One accessor's elements, read in place (checked to lie inside its buffer view).
class AccessorData {
 public:
  /// `first`: element 0's bytes (nullptr when there are none), `stride` bytes apart.
  AccessorData(const tinygltf::Accessor& a, const unsigned char* first, std::size_t stride)
      : data_(first),
        count_(a.count),
        width_(static_cast<std::size_t>(
            tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type)))),
        size_(static_cast<std::size_t>(
            tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType)))),
        stride_(stride),
        type_(a.type),
        component_type_(a.componentType),
        normalized_(a.normalized) {}

  /// Bytes of one element: matrix columns of 1- and 2-byte components start 4-byte aligned.
  static std::size_t element_size(int type, std::size_t component_size) {
    const auto width = static_cast<std::size_t>(
        tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(type)));
    const std::size_t rows = rows_of(type);
    if (rows == 0) return width * component_size;
    return width / rows * column_stride(rows, component_size);
  }

  std::size_t count() const { return count_; }
  std::size_t width() const { return width_; }
  int type() const { return type_; }
  int component_type() const { return component_type_; }
  bool normalized() const { return normalized_; }

  /// Component c of element k as stored (an integer as its value).
  double raw(std::size_t k, std::size_t c) const {
    const unsigned char* p = at(k, c);
    switch (component_type_) {
      case TINYGLTF_COMPONENT_TYPE_BYTE:
        return get<std::int8_t>(p);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return get<std::uint8_t>(p);
      case TINYGLTF_COMPONENT_TYPE_SHORT:
        return get<std::int16_t>(p);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        return get<std::uint16_t>(p);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        return get<std::uint32_t>(p);
      default:
        return get<float>(p);
    }
  }

  /// Component c of element k as a reader decodes it, in float: normalised integers mapped
  /// to -1..1 or 0..1 (glTF 2.0, "Animations": max(c / 32767, -1) for a SHORT).
  float value(std::size_t k, std::size_t c) const {
    const unsigned char* p = at(k, c);
    switch (component_type_) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT:
        return get<float>(p);
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        const auto v = static_cast<float>(get<std::int16_t>(p));
        return normalized_ ? std::max(v / 32767.0f, -1.0f) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const auto v = static_cast<float>(get<std::int8_t>(p));
        return normalized_ ? std::max(v / 127.0f, -1.0f) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        const auto v = static_cast<float>(get<std::uint16_t>(p));
        return normalized_ ? v / 65535.0f : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
        const auto v = static_cast<float>(get<std::uint8_t>(p));
        return normalized_ ? v / 255.0f : v;
      }
      default:
        return static_cast<float>(get<std::uint32_t>(p));
    }
  }

 private:
  static std::size_t rows_of(int type) {
    switch (type) {
      case TINYGLTF_TYPE_MAT2:
        return 2;
      case TINYGLTF_TYPE_MAT3:
        return 3;
      case TINYGLTF_TYPE_MAT4:
        return 4;
      default:
        return 0;
    }
  }
  static std::size_t column_stride(std::size_t rows, std::size_t component_size) {
    return (rows * component_size + 3) / 4 * 4;
  }
  template <typename T>
  static T get(const unsigned char* p) {
    T v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  const unsigned char* at(std::size_t k, std::size_t c) const {
    const std::size_t rows = rows_of(type_);
    const std::size_t offset =
        rows == 0 ? c * size_ : c / rows * column_stride(rows, size_) + c % rows * size_;
    return data_ + k * stride_ + offset;
  }

  const unsigned char* data_;
  std::size_t count_, width_, size_, stride_;
  int type_, component_type_;
  bool normalized_;
};

class Validator {
 public:
  Validator(const tinygltf::Model& model, const detail::BufferViewBytes& view_bytes)
      : model_(model), view_bytes_(view_bytes) {}

  std::vector<GltfProblem> run() {
    check_buffer_views();
    check_accessors();
    for (std::size_t a = 0; a < model_.animations.size(); ++a) check_animation(a);
    return std::move(problems_);
  }

 private:
  void report(std::string pointer, std::string what) {
    problems_.push_back({std::move(pointer), std::move(what)});
  }

  void check_buffer_views() {
    views_.resize(model_.bufferViews.size());
    for (std::size_t v = 0; v < model_.bufferViews.size(); ++v) {
      const tinygltf::BufferView& view = model_.bufferViews[v];
      const std::string pointer = "/bufferViews/" + std::to_string(v);
      if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model_.buffers.size()) {
        report(pointer + "/buffer", "buffer " + std::to_string(view.buffer) + " does not exist");
        continue;
      }
      const std::span<const unsigned char> bytes = view_bytes_(static_cast<int>(v));
      if (bytes.size() < view.byteLength) {
        report(pointer, "byteLength " + std::to_string(view.byteLength) +
                            " reaches past the end of buffer " + std::to_string(view.buffer) +
                            " (" + std::to_string(bytes.size()) + " bytes of it are there)");
        continue;
      }
      views_[v] = bytes;
    }
  }

  void check_accessors() {
    data_.resize(model_.accessors.size());
    for (std::size_t i = 0; i < model_.accessors.size(); ++i) {
      const tinygltf::Accessor& a = model_.accessors[i];
      const std::string pointer = "/accessors/" + std::to_string(i);
      const int width = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
      if (width <= 0 || component_name(a.componentType).empty()) {
        report(pointer, "unknown type or component type (" + type_name(a.type) + ", " +
                            std::to_string(a.componentType) + ")");
        continue;
      }
      if (a.bufferView < 0) continue;  // zeros, sparse or (in the writer) Draco: no data here
      if (static_cast<std::size_t>(a.bufferView) >= model_.bufferViews.size()) {
        report(pointer + "/bufferView",
               "buffer view " + std::to_string(a.bufferView) + " does not exist");
        continue;
      }
      const auto v = static_cast<std::size_t>(a.bufferView);
      if (!views_[v]) continue;  // reported with the view
      const tinygltf::BufferView& view = model_.bufferViews[v];
      const std::size_t element = AccessorData::element_size(
          a.type, static_cast<std::size_t>(tinygltf::GetComponentSizeInBytes(
                      static_cast<std::uint32_t>(a.componentType))));
      const std::size_t stride = view.byteStride != 0 ? view.byteStride : element;
      const std::size_t needed = a.count == 0 ? 0 : a.byteOffset + stride * (a.count - 1) + element;
      if (needed > view.byteLength) {
        report(pointer, std::to_string(a.count) + " elements reach past buffer view " +
                            std::to_string(v) + ": " + std::to_string(needed) + " bytes, it has " +
                            std::to_string(view.byteLength));
        continue;
      }
      data_[i].emplace(a, a.count == 0 ? nullptr : views_[v]->data() + a.byteOffset, stride);
      check_bounds(pointer, a, *data_[i]);
    }
  }

  // min and max, when given, are the data's per-component extremes, as stored.
  void check_bounds(const std::string& pointer, const tinygltf::Accessor& a,
                    const AccessorData& data) {
    if (a.minValues.empty() && a.maxValues.empty()) return;
    const std::size_t width = data.width();
    std::vector<double> lo(width, std::numeric_limits<double>::infinity());
    std::vector<double> hi(width, -std::numeric_limits<double>::infinity());
    for (std::size_t k = 0; k < data.count(); ++k) {
      for (std::size_t c = 0; c < width; ++c) {
        const double x = data.raw(k, c);
        if (x < lo[c]) lo[c] = x;
        if (x > hi[c]) hi[c] = x;
      }
    }
    const auto check = [&](const std::vector<double>& given, const std::vector<double>& actual,
                           const char* name, const char* extreme) {
      if (given.empty()) return;
      const std::string at = pointer + "/" + name;
      if (given.size() != width) {
        report(at, "has " + std::to_string(given.size()) + " values, " + type_name(a.type) +
                       " needs " + std::to_string(width));
        return;
      }
      if (data.count() == 0) return;
      for (std::size_t c = 0; c < width; ++c) {
        if (given[c] != actual[c]) {
          report(at, "component " + std::to_string(c) + " is " + number(given[c]) +
                         ", the data's " + extreme + " is " + number(actual[c]));
        }
      }
    };
    check(a.minValues, lo, "min", "minimum");
    check(a.maxValues, hi, "max", "maximum");
  }

  // The accessor `index` as `pointer` (a sampler's input or output) uses it; nullptr when it
  // does not exist (reported) or has no data to check.
  const AccessorData* accessor_at(int index, const std::string& pointer) {
    if (index < 0 || static_cast<std::size_t>(index) >= model_.accessors.size()) {
      report(pointer, "accessor " + std::to_string(index) + " does not exist");
      return nullptr;
    }
    const std::optional<AccessorData>& data = data_[static_cast<std::size_t>(index)];
    return data ? &*data : nullptr;
  }

  void check_animation(std::size_t a) {
    const tinygltf::Animation& animation = model_.animations[a];
    const std::string pointer = "/animations/" + std::to_string(a);
    if (animation.channels.empty()) {
      report(pointer + "/channels", "an animation needs at least one channel");
    }
    std::set<std::size_t> rotation_samplers;
    for (std::size_t c = 0; c < animation.channels.size(); ++c) {
      const tinygltf::AnimationChannel& channel = animation.channels[c];
      const std::string at = pointer + "/channels/" + std::to_string(c);
      if (channel.target_node < 0 ||
          static_cast<std::size_t>(channel.target_node) >= model_.nodes.size()) {
        report(at + "/target/node",
               "node " + std::to_string(channel.target_node) + " does not exist");
      }
      const std::string& path = channel.target_path;
      if (path != "translation" && path != "rotation" && path != "scale" && path != "weights") {
        report(at + "/target/path", "unknown path '" + path + "'");
        continue;
      }
      if (channel.sampler < 0 ||
          static_cast<std::size_t>(channel.sampler) >= animation.samplers.size()) {
        report(at + "/sampler", "sampler " + std::to_string(channel.sampler) + " does not exist");
        continue;
      }
      const auto s = static_cast<std::size_t>(channel.sampler);
      if (path == "rotation") rotation_samplers.insert(s);
      const int output = animation.samplers[s].output;
      if (output < 0 || static_cast<std::size_t>(output) >= model_.accessors.size()) continue;
      const tinygltf::Accessor& o = model_.accessors[static_cast<std::size_t>(output)];
      const bool is_float = o.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
      const bool signed_normalized =
          o.normalized && (o.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
                           o.componentType == TINYGLTF_COMPONENT_TYPE_SHORT);
      const bool normalized =
          signed_normalized ||
          (o.normalized && (o.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                            o.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT));
      std::string expected;
      if (path == "rotation") {
        if (o.type != TINYGLTF_TYPE_VEC4 || !(is_float || signed_normalized))
          expected = "VEC4 FLOAT or normalized BYTE / SHORT";
      } else if (path == "weights") {
        if (o.type != TINYGLTF_TYPE_SCALAR || !(is_float || normalized))
          expected = "SCALAR FLOAT or normalized";
      } else if (o.type != TINYGLTF_TYPE_VEC3 || !is_float) {
        expected = "VEC3 FLOAT";
      }
      if (!expected.empty()) {
        report(at, "a " + path + " channel's output must be " + expected + "; accessor " +
                       std::to_string(output) + " is " + type_name(o.type) + " " +
                       (o.normalized ? "normalized " : "") + component_name(o.componentType));
      }
    }
    for (std::size_t s = 0; s < animation.samplers.size(); ++s) {
      check_sampler(pointer + "/samplers/" + std::to_string(s), animation.samplers[s],
                    rotation_samplers.count(s) != 0);
    }
  }

  void check_sampler(const std::string& pointer, const tinygltf::AnimationSampler& sampler,
                     bool rotation) {
    const std::string& interpolation = sampler.interpolation;
    const bool cubic = interpolation == "CUBICSPLINE";
    if (!cubic && interpolation != "LINEAR" && interpolation != "STEP") {
      report(pointer + "/interpolation", "unknown interpolation '" + interpolation + "'");
    }
    const AccessorData* times = accessor_at(sampler.input, pointer + "/input");
    const AccessorData* values = accessor_at(sampler.output, pointer + "/output");
    if (times != nullptr) {
      if (times->type() != TINYGLTF_TYPE_SCALAR ||
          times->component_type() != TINYGLTF_COMPONENT_TYPE_FLOAT) {
        report(pointer + "/input", "key times must be SCALAR FLOAT; accessor " +
                                       std::to_string(sampler.input) + " is " +
                                       type_name(times->type()) + " " +
                                       component_name(times->component_type()));
        times = nullptr;
      } else if (times->count() == 0) {
        report(pointer + "/input", "no keys");
        times = nullptr;
      } else if (checked_inputs_.insert(sampler.input).second) {
        check_times(pointer + "/input", *times);
      }
    }
    if (times != nullptr && values != nullptr) {
      const std::size_t expected = times->count() * (cubic ? 3 : 1);
      if (values->count() != expected) {
        report(pointer, "input has " + std::to_string(times->count()) + " keys, output " +
                            std::to_string(values->count()) +
                            (cubic ? " (3 per key for CUBICSPLINE)" : ""));
      }
    }
    if (values != nullptr) check_values(pointer + "/output", *values, cubic, rotation);
  }

  // Key times finite and strictly increasing (the first violation).
  void check_times(const std::string& pointer, const AccessorData& times) {
    for (std::size_t k = 0; k < times.count(); ++k) {
      const float t = times.value(k, 0);
      if (!std::isfinite(t)) {
        report(pointer, "key " + std::to_string(k) + " time is not finite (" + number(t) + ")");
        return;
      }
      if (k > 0 && !(t > times.value(k - 1, 0))) {
        report(pointer, "key " + std::to_string(k) + " time " + number(t) + " is not after key " +
                            std::to_string(k - 1) + "'s " + number(times.value(k - 1, 0)));
        return;
      }
    }
  }

  // Output values finite; rotation keys unit quaternions (the first violation of each).
  void check_values(const std::string& pointer, const AccessorData& values, bool cubic,
                    bool rotation) {
    const auto element_name = [&](std::size_t e) {
      static constexpr const char* kCubicParts[3] = {" in-tangent", "", " out-tangent"};
      return "key " + std::to_string(cubic ? e / 3 : e) + (cubic ? kCubicParts[e % 3] : "");
    };
    bool finite_reported = false, unit_reported = false;
    const bool unit = rotation && values.width() == 4;
    for (std::size_t e = 0; e < values.count() && !(finite_reported && unit_reported); ++e) {
      float norm2 = 0.0f;
      bool finite = true;
      for (std::size_t c = 0; c < values.width(); ++c) {
        const float x = values.value(e, c);
        if (!std::isfinite(x)) {
          finite = false;
          if (!finite_reported) {
            report(pointer, element_name(e) + " component " + std::to_string(c) +
                                " is not finite (" + number(x) + ")");
            finite_reported = true;
          }
          break;
        }
        norm2 += x * x;
      }
      // A CUBICSPLINE key's tangents need not be unit, its value does.
      if (!unit || !finite || unit_reported || (cubic && e % 3 != 1)) continue;
      const float length = std::sqrt(norm2);
      if (std::abs(length - 1.0f) > kUnitLengthTolerance) {
        report(pointer, element_name(e) + " is not a unit quaternion: length " + number(length));
        unit_reported = true;
      }
    }
  }

  const tinygltf::Model& model_;
  const detail::BufferViewBytes& view_bytes_;
  std::vector<std::optional<std::span<const unsigned char>>> views_;
  std::vector<std::optional<AccessorData>> data_;
  std::set<int> checked_inputs_;  // key times are checked once per accessor
  std::vector<GltfProblem> problems_;
};

// Images are not needed; skip decoding them.
bool ignore_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                  const unsigned char*, int, void*) {
  return true;
}

}  // namespace

namespace detail {

std::vector<GltfProblem> validate_gltf_model(const tinygltf::Model& model,
                                             const BufferViewBytes& view_bytes) {
  return Validator(model, view_bytes).run();
}

}  // namespace detail

std::vector<GltfProblem> validate_gltf(const std::filesystem::path& path) {
  const std::string source = path.string();
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(ignore_image, nullptr);
  std::string error, warning;
  const std::string extension = path.extension().string();
  const bool ok = (extension == ".glb" || extension == ".GLB")
                      ? loader.LoadBinaryFromFile(&model, &error, &warning, source)
                      : loader.LoadASCIIFromFile(&model, &error, &warning, source);
  if (!ok) throw InputError(source, "byte 0", "not a readable glTF file: " + error);
  return detail::validate_gltf_model(model, [&](int v) -> std::span<const unsigned char> {
    const tinygltf::BufferView& view = model.bufferViews[static_cast<std::size_t>(v)];
    const std::vector<unsigned char>& data =
        model.buffers[static_cast<std::size_t>(view.buffer)].data;
    if (view.byteOffset > data.size()) return {};
    return {data.data() + view.byteOffset,
            std::min(view.byteLength, data.size() - view.byteOffset)};
  });
}

}  // namespace glovebake
