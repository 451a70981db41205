// read_gltf_motion on damaged files: fuzz findings (tests/fuzz/fuzz_read_gltf_motion.cpp) and
// what tinygltf would otherwise read past or allocate for. Every one is an InputError naming the
// file and the JSON pointer (or byte) of what is wrong.

#include "importers/read_gltf_motion.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/errors.h"
#include "exporter/write_gltf.h"
#include "tests/exporter/synthetic_hand.h"

namespace glovebake {
namespace {

using testing::make_synthetic_hand;
using testing::TempDir;

// Expects InputError from reading `path`, with `place` as its place and `detail` in its detail.
void expect_input_error(const std::filesystem::path& path, const std::string& place,
                        const std::string& detail) {
  try {
    read_gltf_motion(path);
    ADD_FAILURE() << "no InputError for " << path;
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), path.string());
    EXPECT_EQ(e.place(), place) << e.what();
    EXPECT_NE(e.detail().find(detail), std::string::npos) << e.what();
  }
}

std::string base64(const std::string& bytes) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    std::uint32_t v = static_cast<std::uint8_t>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<std::uint8_t>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= static_cast<std::uint8_t>(bytes[i + 2]);
    for (int k = 0; k < 4; ++k) {
      out += i * 4 / 3 + k < (bytes.size() * 4 + 2) / 3 ? digits[(v >> (18 - 6 * k)) & 63] : '=';
    }
  }
  return out;
}

std::string floats(std::initializer_list<float> values) {
  std::string bytes(values.size() * sizeof(float), '\0');
  std::memcpy(bytes.data(), values.begin(), bytes.size());
  return bytes;
}

// One node translated by a LINEAR sampler: key times, then as many VEC3 values, in one buffer.
nlohmann::json one_channel(const std::string& times, const std::string& values) {
  const std::size_t keys = times.size() / 4;
  return {
      {"asset", {{"version", "2.0"}}},
      {"nodes", {{{"name", "n"}}}},
      {"buffers",
       {{{"byteLength", times.size() + values.size()},
         {"uri", "data:application/octet-stream;base64," + base64(times + values)}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteLength", times.size()}},
        {{"buffer", 0}, {"byteOffset", times.size()}, {"byteLength", values.size()}}}},
      {"accessors",
       {{{"bufferView", 0}, {"componentType", 5126}, {"count", keys}, {"type", "SCALAR"}},
        {{"bufferView", 1}, {"componentType", 5126}, {"count", keys}, {"type", "VEC3"}}}},
      {"animations",
       {{{"samplers", {{{"input", 0}, {"output", 1}}}},
         {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}}}}}}};
}

std::filesystem::path write_json(const TempDir& dir, const std::string& name,
                                 const nlohmann::json& gltf) {
  const auto path = dir / name;
  std::ofstream(path, std::ios::binary) << gltf.dump();
  return path;
}

TEST(ReadGltfMotion, OneChannelFileReads) {
  TempDir dir("read-gltf-one-channel");
  const GltfMotion motion = read_gltf_motion(
      write_json(dir, "ok.gltf", one_channel(floats({0, 1}), floats({0, 0, 0, 1, 2, 3}))));
  ASSERT_EQ(motion.animations.size(), 1u);
  EXPECT_EQ(motion.animations[0].times_s, (std::vector<double>{0, 1}));
}

// Fuzz finding: a channel naming a sampler of an animation that has none was kept, with no data
// (the index was checked only while sampling, and there are no key times to sample at).
TEST(ReadGltfMotion, FuzzChannelWithoutItsSamplerIsAnInputError) {
  TempDir dir("read-gltf-no-sampler");
  nlohmann::json gltf = one_channel(floats({0, 1}), floats({0, 0, 0, 1, 2, 3}));
  gltf["animations"][0]["samplers"] = nlohmann::json::array();
  expect_input_error(write_json(dir, "finding-no-sampler.gltf", gltf), "/animations/0/channels/0",
                     "bad node or sampler index");
  gltf = one_channel(floats({0, 1}), floats({0, 0, 0, 1, 2, 3}));
  gltf["animations"][0]["channels"][0]["target"]["node"] = 5;
  expect_input_error(write_json(dir, "no-node.gltf", gltf), "/animations/0/channels/0",
                     "bad node or sampler index");
}

// An infinite last key time sampled at a rate never ended (and NaN passes is_sorted).
TEST(ReadGltfMotion, NonFiniteKeyTimesAreAnInputError) {
  TempDir dir("read-gltf-inf");
  const float inf = std::numeric_limits<float>::infinity();
  const auto path =
      write_json(dir, "inf.gltf", one_channel(floats({0, inf}), floats({0, 0, 0, 1, 2, 3})));
  expect_input_error(path, "/animations/0/samplers/0", "key times are not finite");
  try {
    read_gltf_motion(path, 30.0);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError&) {
  }
}

// Fuzz finding: tinygltf decodes KHR_draco_mesh_compression while parsing and dereferenced the
// attribute the extension names without checking that the compressed mesh has it (UBSan: member
// call on a null draco::GeometryAttribute). The found input (a Draco GLB of the sample rig with
// one id changed) is tests/fuzz/corpus/read_gltf_motion/finding-draco-attribute-id.glb; here
// the same change on a Draco file of the synthetic hand, and the other indices tinygltf trusts.
TEST(ReadGltfMotion, FuzzDracoExtensionNamingWhatIsNotThereIsAnInputError) {
  TempDir dir("read-gltf-draco");
  const testing::SyntheticHand hand = make_synthetic_hand(dir.path());
  GltfOptions options;
  options.draco = true;
  write_gltf(dir / "hand.gltf", hand.rig, hand.meshes, hand.takes, hand.pivots_mm(), options);
  std::ifstream in(dir / "hand.gltf");
  const nlohmann::json good = nlohmann::json::parse(in);
  ASSERT_NO_THROW(read_gltf_motion(dir / "hand.gltf"));
  const std::string draco = "/meshes/0/primitives/0/extensions/KHR_draco_mesh_compression";
  auto damaged = [&](const std::string& pointer, const nlohmann::json& value) {
    nlohmann::json gltf = good;
    gltf[nlohmann::json::json_pointer(pointer)] = value;
    return write_json(dir, "damaged.gltf", gltf);
  };
  expect_input_error(damaged(draco + "/attributes/POSITION", 99), draco + "/attributes/POSITION",
                     "no such attribute in the compressed mesh");
  expect_input_error(damaged(draco + "/bufferView", 999), draco + "/bufferView",
                     "buffer view 999 does not exist");
  const int indices = good["meshes"][0]["primitives"][0]["indices"];
  expect_input_error(damaged("/accessors/" + std::to_string(indices) + "/componentType", 5128),
                     "/accessors/" + std::to_string(indices) + "/componentType",
                     "unknown component type 5128");
  expect_input_error(damaged("/meshes/0/primitives/0/indices", 10000),
                     "/meshes/0/primitives/0/indices", "accessor 10000 does not exist");
  const int view = good[nlohmann::json::json_pointer(draco + "/bufferView")];
  expect_input_error(damaged("/bufferViews/" + std::to_string(view) + "/byteLength", 1 << 30),
                     "/bufferViews/" + std::to_string(view), "reaches past its buffer");
}

// tinygltf checks a GLB's BIN chunk against the file without the chunk's 8-byte header, so a
// chunk up to 8 bytes too long was read past the end of the file.
TEST(ReadGltfMotion, GlbBinChunkPastTheFileIsAnInputError) {
  TempDir dir("read-gltf-glb");
  std::string json = R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":8}]})";
  json.resize((json.size() + 3) / 4 * 4, ' ');
  auto u32 = [](std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const std::string bin(4, '\0');
  const std::uint32_t length = static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + bin.size());
  const std::string glb = "glTF" + u32(2) + u32(length) + u32(json.size()) + "JSON" + json +
                          u32(bin.size() + 8) + std::string("BIN\0", 4) + bin;
  std::ofstream(dir / "bin.glb", std::ios::binary) << glb;
  expect_input_error(dir / "bin.glb", "byte " + std::to_string(20 + json.size()),
                     "the BIN chunk of 12 bytes runs past the end of the file");
}

// A directory as the file or as a buffer's uri: tinygltf allocated the 2^63 - 1 bytes seeking
// to its end reports (std::bad_alloc), and the pre-check's own reading threw.
TEST(ReadGltfMotion, DirectoryAsFileOrBufferIsAnInputError) {
  TempDir dir("read-gltf-directory");
  std::filesystem::create_directories(dir / "folder.glb");
  expect_input_error(dir / "folder.glb", "", "is not a regular file");
  nlohmann::json gltf = one_channel(floats({0, 1}), floats({0, 0, 0, 1, 2, 3}));
  gltf["buffers"][0]["uri"] = ".";
  expect_input_error(write_json(dir, "dot.gltf", gltf), "/buffers/0/uri", "is not a regular file");
  gltf["buffers"][0].erase("uri");
  gltf["images"] = {{{"uri", "folder.glb"}}};
  expect_input_error(write_json(dir, "image.gltf", gltf), "/images/0/uri", "is not a regular file");
}

}  // namespace
}  // namespace glovebake
