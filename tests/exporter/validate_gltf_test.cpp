// validate_gltf on what the writer writes (no problems, for every layout) and on GLB files
// broken on purpose, one kind of problem each, edited in their JSON or BIN chunk: the problem
// names the element by JSON pointer and says what is wrong.

#include "importers/validate_gltf.h"

#include <gtest/gtest.h>

#include <charconv>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/take_stream.h"
#include "exporter/write_gltf.h"
#include "tests/exporter/synthetic_hand.h"

namespace glovebake {

void PrintTo(const GltfProblem& problem, std::ostream* out) {
  *out << problem.pointer << ": " << problem.what;
}

namespace {

using testing::make_synthetic_hand;
using testing::SyntheticHand;
using testing::TempDir;

// A GLB file as its two chunks.
struct Glb {
  nlohmann::json json;
  std::string bin;
};

std::uint32_t u32_at(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, bytes.data() + at, 4);  // little-endian, as the machines we build on
  return v;
}

Glb read_glb(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  const std::uint32_t json_length = u32_at(bytes, 12);
  Glb glb;
  glb.json = nlohmann::json::parse(bytes.substr(20, json_length));
  const std::size_t bin_at = 20 + json_length;
  glb.bin = bytes.substr(bin_at + 8, u32_at(bytes, bin_at));
  return glb;
}

void write_glb(const Glb& glb, const std::filesystem::path& file) {
  std::string json = glb.json.dump();
  while (json.size() % 4 != 0) json.push_back(' ');
  std::string bin = glb.bin;
  while (bin.size() % 4 != 0) bin.push_back('\0');
  std::ofstream out(file, std::ios::binary);
  const auto u32 = [&](std::size_t v) {
    const auto x = static_cast<std::uint32_t>(v);
    out.write(reinterpret_cast<const char*>(&x), 4);
  };
  out.write("glTF", 4);
  u32(2);
  u32(12 + 8 + json.size() + 8 + bin.size());
  u32(json.size());
  out.write("JSON", 4);
  out << json;
  u32(bin.size());
  out.write("BIN\0", 4);
  out << bin;
}

// Where component c of element k of float accessor `accessor` is in the BIN chunk.
std::size_t float_at(const Glb& glb, int accessor, std::size_t k, std::size_t c) {
  const nlohmann::json& a = glb.json["accessors"][accessor];
  const nlohmann::json& view = glb.json["bufferViews"][a["bufferView"].get<int>()];
  const std::size_t width = a["type"] == "SCALAR" ? 1 : a["type"] == "VEC3" ? 3 : 4;
  return view.value("byteOffset", std::size_t{0}) + a.value("byteOffset", std::size_t{0}) +
         4 * (k * width + c);
}

float get_float(const Glb& glb, int accessor, std::size_t k, std::size_t c) {
  float v;
  std::memcpy(&v, glb.bin.data() + float_at(glb, accessor, k, c), 4);
  return v;
}

void set_float(Glb& glb, int accessor, std::size_t k, std::size_t c, float v) {
  std::memcpy(glb.bin.data() + float_at(glb, accessor, k, c), &v, 4);
}

// A float as validate_gltf prints it: the shortest text that reads back.
std::string shortest(double v) {
  char text[32];
  return std::string(text, std::to_chars(text, text + sizeof text, static_cast<float>(v)).ptr);
}

class ValidateGltf : public ::testing::Test {
 protected:
  ValidateGltf() : dir_("validate-gltf"), hand_(make_synthetic_hand(dir_.path())) {
    // The pivots at the joints: grip writes the palm's translation and every rotation (six
    // channels of 31 keys at 30 fps), point the rotations of index_1 (11 keys) and index_2.
    write_gltf(dir_ / "good.glb", hand_.rig, hand_.meshes, hand_.takes, hand_.joints_mm);
    glb_ = read_glb(dir_ / "good.glb");
  }

  std::vector<GltfProblem> validate_edited() const {
    const auto file = dir_ / "broken.glb";
    write_glb(glb_, file);
    return validate_gltf(file);
  }

  // Animation a's first channel with this path: {channel index, sampler index}.
  std::pair<int, int> channel(int a, const std::string& path) const {
    const nlohmann::json& channels = glb_.json["animations"][a]["channels"];
    for (std::size_t c = 0; c < channels.size(); ++c) {
      if (channels[c]["target"]["path"] == path)
        return {static_cast<int>(c), channels[c]["sampler"].get<int>()};
    }
    ADD_FAILURE() << "no " << path << " channel";
    return {0, 0};
  }
  nlohmann::json& sampler(int a, int s) { return glb_.json["animations"][a]["samplers"][s]; }
  int input(int a, int s) { return sampler(a, s)["input"].get<int>(); }
  int output(int a, int s) { return sampler(a, s)["output"].get<int>(); }
  nlohmann::json& accessor(int i) { return glb_.json["accessors"][i]; }
  std::string at(int a, int s) {
    return "/animations/" + std::to_string(a) + "/samplers/" + std::to_string(s);
  }

  TempDir dir_;
  SyntheticHand hand_;
  Glb glb_;
};

TEST_F(ValidateGltf, WhatTheWriterWritesHasNoProblems) {
  EXPECT_EQ(validate_gltf(dir_ / "good.glb"), std::vector<GltfProblem>{});
  // Re-assembled without an edit: still good (the helpers change nothing by themselves).
  EXPECT_EQ(validate_edited(), std::vector<GltfProblem>{});

  struct Layout {
    const char* file;
    GltfOptions::Rig rig;
    bool draco;
    GltfOptions::UpAxis up;
  };
  for (const Layout& layout : {
           Layout{"nodes.gltf", GltfOptions::Rig::nodes, false, GltfOptions::UpAxis::z_up},
           Layout{"yup.glb", GltfOptions::Rig::nodes, false, GltfOptions::UpAxis::y_up},
           Layout{"skin.glb", GltfOptions::Rig::skin, false, GltfOptions::UpAxis::z_up},
           Layout{"draco.glb", GltfOptions::Rig::nodes, true, GltfOptions::UpAxis::z_up},
           Layout{"skin_draco.gltf", GltfOptions::Rig::skin, true, GltfOptions::UpAxis::z_up},
       }) {
    GltfOptions options;
    options.rig = layout.rig;
    options.draco = layout.draco;
    options.rig_up = layout.up;
    const auto file = dir_ / layout.file;
    write_gltf(file, hand_.rig, hand_.meshes, hand_.takes, hand_.pivots_mm(), options);
    EXPECT_EQ(validate_gltf(file), std::vector<GltfProblem>{}) << layout.file;
  }

  // A static pose (no animation) and a reduced take with rotations as normalised shorts.
  const PoseTrack& grip = hand_.takes[0];
  const auto pose_file = dir_ / "pose.glb";
  write_gltf_pose(pose_file, hand_.rig, hand_.meshes,
                  std::span<const RigidMotion>(grip.motions)
                      .subspan(20 * grip.segment_count, grip.segment_count),
                  hand_.joints_mm);
  EXPECT_EQ(validate_gltf(pose_file), std::vector<GltfProblem>{});

  TakeStream reduced = stream_of(grip);
  const auto last = static_cast<std::uint32_t>(grip.frame_count() - 1);
  for (std::size_t s = 0; s < hand_.rig.segments.size(); ++s) {
    KeySelection keys;
    keys.rotation_frames = {0, last};
    keys.rotations = {key_rotation(Eigen::Quaterniond::Identity(), true),
                      key_rotation(grip.at(last, s).rotation, true)};
    keys.rotation_shorts = true;
    keys.translation_frames = {0};
    const int parent = hand_.rig.segments[s].parent;
    keys.translations_mm = {
        parent < 0 ? hand_.joints_mm[s]
                   : Eigen::Vector3d(hand_.joints_mm[s] - hand_.joints_mm[std::size_t(parent)])};
    reduced.keys.push_back(keys);
  }
  const auto reduced_file = dir_ / "reduced.glb";
  const GltfSummary summary = write_gltf_streamed(reduced_file, hand_.rig, hand_.meshes,
                                                  std::span(&reduced, 1), hand_.joints_mm);
  EXPECT_EQ(summary.quantised_rotation_channels, hand_.rig.segments.size());
  EXPECT_EQ(validate_gltf(reduced_file), std::vector<GltfProblem>{});
}

TEST_F(ValidateGltf, SamplerInputAndOutputCountsDiffer) {
  const int s = channel(0, "rotation").second;
  accessor(output(0, s))["count"] = 30;
  EXPECT_EQ(validate_edited(),
            (std::vector<GltfProblem>{{at(0, s), "input has 31 keys, output 30"}}));
}

TEST_F(ValidateGltf, KeyTimesNotIncreasing) {
  // grip's times are float(k / 30); every channel shares them, reported at the first sampler.
  const int times = input(0, 0);
  set_float(glb_, times, 2, 0, get_float(glb_, times, 1, 0));
  EXPECT_EQ(validate_edited(),
            (std::vector<GltfProblem>{
                {at(0, 0) + "/input", "key 2 time 0.033333335 is not after key 1's 0.033333335"}}));
}

TEST_F(ValidateGltf, KeyTimeNotFinite) {
  set_float(glb_, input(0, 0), 3, 0, std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(validate_edited(),
            (std::vector<GltfProblem>{{at(0, 0) + "/input", "key 3 time is not finite (nan)"}}));
}

TEST_F(ValidateGltf, NonFiniteValue) {
  const int s = channel(0, "translation").second;
  set_float(glb_, output(0, s), 4, 1, std::numeric_limits<float>::infinity());
  EXPECT_EQ(
      validate_edited(),
      (std::vector<GltfProblem>{{at(0, s) + "/output", "key 4 component 1 is not finite (inf)"}}));
}

TEST_F(ValidateGltf, NonUnitQuaternion) {
  const int s = channel(1, "rotation").second;
  const int values = output(1, s);
  for (std::size_t c = 0; c < 4; ++c) set_float(glb_, values, 5, c, c == 3 ? 2.0f : 0.0f);
  // Slightly off: within the tolerance a reader's renormalisation covers (normalised shorts).
  set_float(glb_, values, 6, 3, get_float(glb_, values, 6, 3) * (1.0f + 5e-5f));
  EXPECT_EQ(validate_edited(),
            (std::vector<GltfProblem>{
                {at(1, s) + "/output", "key 5 is not a unit quaternion: length 2"}}));
}

TEST_F(ValidateGltf, AccessorBoundsDifferFromTheData) {
  const int position = glb_.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
  const nlohmann::json good = accessor(position);
  accessor(position)["min"][1] = good["max"][1];
  accessor(position)["max"][0] = 0.5;
  const int times = input(0, 0);
  accessor(times)["max"] = {2.0};
  const int palm_t = output(0, channel(0, "translation").second);
  accessor(palm_t)["min"] = {0.0, 0.0};  // the writer gives none; these are wrong in length
  const std::string p = "/accessors/" + std::to_string(position);
  const std::string t = "/accessors/" + std::to_string(times);
  EXPECT_EQ(
      validate_edited(),
      (std::vector<GltfProblem>{
          {p + "/min", "component 1 is " + shortest(good["max"][1].get<double>()) +
                           ", the data's minimum is " + shortest(good["min"][1].get<double>())},
          {p + "/max",
           "component 0 is 0.5, the data's maximum is " + shortest(good["max"][0].get<double>())},
          {t + "/max", "component 0 is 2, the data's maximum is 1"},
          {"/accessors/" + std::to_string(palm_t) + "/min", "has 2 values, VEC3 needs 3"},
      }));
}

TEST_F(ValidateGltf, AccessorReachesPastItsView) {
  const int s = channel(0, "rotation").second;
  const int values = output(0, s);
  accessor(values)["count"] = 32;
  const int view = accessor(values)["bufferView"];
  EXPECT_EQ(validate_edited(),
            (std::vector<GltfProblem>{{"/accessors/" + std::to_string(values),
                                       "32 elements reach past buffer view " +
                                           std::to_string(view) + ": 512 bytes, it has 496"}}));
}

TEST_F(ValidateGltf, AnimationStructure) {
  glb_.json["animations"][1]["channels"] = nlohmann::json::array();
  const auto [c, s] = channel(0, "rotation");
  glb_.json["animations"][0]["channels"][c]["sampler"] = 99;
  const auto [c2, s2] = channel(0, "translation");
  glb_.json["animations"][0]["channels"][c2]["target"]["path"] = "rotation";
  sampler(0, s2)["interpolation"] = "SMOOTH";
  const std::string a0 = "/animations/0/channels/";
  EXPECT_EQ(validate_edited(),
            (std::vector<GltfProblem>{
                {a0 + std::to_string(c2),
                 "a rotation channel's output must be VEC4 FLOAT or normalized BYTE / SHORT; "
                 "accessor " +
                     std::to_string(output(0, s2)) + " is VEC3 FLOAT"},
                {a0 + std::to_string(c) + "/sampler", "sampler 99 does not exist"},
                {at(0, s2) + "/interpolation", "unknown interpolation 'SMOOTH'"},
                {"/animations/1/channels", "an animation needs at least one channel"},
            }));
  (void)s;
}

TEST(ValidateGltfFile, ThrowsWhenTheFileIsNotGltf) {
  TempDir dir("validate-gltf-bad");
  const auto file = dir / "not.glb";
  std::ofstream(file, std::ios::binary) << "not a glTF file";
  EXPECT_THROW(validate_gltf(file), InputError);
}

}  // namespace
}  // namespace glovebake
