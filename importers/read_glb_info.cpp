#include "importers/read_glb_info.h"

#include <array>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "core/input_file.h"

namespace glovebake {
namespace {

constexpr std::uint32_t kMagic = 0x46546C67;      // "glTF", little-endian (glTF 2.0 §4.4.2)
constexpr std::uint32_t kJsonChunk = 0x4E4F534A;  // "JSON"

std::uint32_t little_endian(const unsigned char* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
         std::uint32_t(p[3]) << 24;
}

/// The latest key of an animation: samplers' inputs must carry `max` (glTF 2.0 §3.11).
double duration_of(const nlohmann::json& animation, const nlohmann::json& accessors) {
  double latest = 0.0;
  for (const auto& sampler : animation.value("samplers", nlohmann::json::array())) {
    const auto input = sampler.find("input");
    if (input == sampler.end() || !input->is_number_unsigned()) continue;
    const std::size_t a = input->get<std::size_t>();
    if (a >= accessors.size()) continue;
    const auto max = accessors[a].find("max");
    if (max != accessors[a].end() && max->is_array() && !max->empty() && (*max)[0].is_number()) {
      latest = std::max(latest, (*max)[0].get<double>());
    }
  }
  return latest;
}

}  // namespace

GlbInfo read_glb_info(const std::filesystem::path& path) {
  check_input_file(path);
  const std::string source = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(source, "", "cannot open");
  GlbInfo info;
  info.bytes = std::filesystem::file_size(path);

  std::array<unsigned char, 20> head{};
  in.read(reinterpret_cast<char*>(head.data()), head.size());
  const auto got = static_cast<std::size_t>(in.gcount());
  if (got < 4 || little_endian(head.data()) != kMagic) {
    throw InputError(source, "byte 0",
                     "not a binary glTF file (no 'glTF' header); view reads .glb files as bake "
                     "writes them (bake -o TAKE.glb)");
  }
  if (got < head.size()) throw InputError(source, "byte " + std::to_string(got), "truncated");
  if (const std::uint32_t version = little_endian(head.data() + 4); version != 2) {
    throw InputError(source, "byte 4",
                     "glTF container version " + std::to_string(version) + ", expected 2");
  }
  if (const std::uint32_t length = little_endian(head.data() + 8); length != info.bytes) {
    throw InputError(source, "byte 8",
                     "the header says " + std::to_string(length) + " bytes, the file has " +
                         std::to_string(info.bytes) + (length > info.bytes ? " (truncated)" : ""));
  }
  const std::uint32_t json_length = little_endian(head.data() + 12);
  if (little_endian(head.data() + 16) != kJsonChunk) {
    throw InputError(source, "byte 16", "the first chunk is not the JSON chunk");
  }
  if (json_length > info.bytes - head.size()) {
    throw InputError(source, "byte 12",
                     "a JSON chunk of " + std::to_string(json_length) + " bytes does not fit");
  }
  std::string text(json_length, '\0');
  in.read(text.data(), json_length);
  if (static_cast<std::size_t>(in.gcount()) != json_length) {
    throw InputError(source, "byte " + std::to_string(head.size() + in.gcount()), "truncated");
  }
  nlohmann::json gltf = nlohmann::json::parse(text, nullptr, false);
  if (gltf.is_discarded() || !gltf.is_object()) {
    throw InputError(source, "byte 20", "the JSON chunk is not a JSON object");
  }
  const auto asset = gltf.find("asset");
  if (asset == gltf.end() || !asset->is_object() || !asset->contains("version") ||
      (*asset)["version"] != "2.0") {
    throw InputError(source, "/asset/version", "not glTF 2.0");
  }
  auto array = [&](const char* name) {
    const auto it = gltf.find(name);
    if (it == gltf.end()) return nlohmann::json::array();
    if (!it->is_array()) throw InputError(source, std::string("/") + name, "not an array");
    return *it;
  };
  info.nodes = array("nodes").size();
  info.meshes = array("meshes").size();
  info.cameras = array("cameras").size();
  const nlohmann::json accessors = array("accessors");
  const nlohmann::json animations = array("animations");
  for (std::size_t i = 0; i < animations.size(); ++i) {
    const nlohmann::json& animation = animations[i];
    if (!animation.is_object()) {
      throw InputError(source, "/animations/" + std::to_string(i), "not an object");
    }
    GlbTake take;
    if (const auto name = animation.find("name"); name != animation.end() && name->is_string()) {
      take.name = name->get<std::string>();
    }
    if (const auto extras = animation.find("extras");
        extras != animation.end() && extras->is_object()) {
      if (extras->contains("fps") && (*extras)["fps"].is_number()) {
        take.fps = (*extras)["fps"].get<double>();
      }
      if (extras->contains("frames") && (*extras)["frames"].is_number_unsigned()) {
        take.frames = (*extras)["frames"].get<std::size_t>();
      }
    }
    take.duration_s = duration_of(animation, accessors);
    info.takes.push_back(take);
  }
  for (const auto& e : array("extensionsRequired")) {
    if (e.is_string()) info.extensions_required.push_back(e.get<std::string>());
  }
  return info;
}

}  // namespace glovebake
