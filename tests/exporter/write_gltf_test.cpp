// write_gltf → read_gltf_motion round trips on the synthetic hand, channel layout, skin
// structure, geometry, and the errors for bad input.

#include "exporter/write_gltf.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/errors.h"
#include "importers/read_gltf_motion.h"
#include "tests/exporter/synthetic_hand.h"

namespace glovebake {
namespace {

using testing::make_synthetic_hand;
using testing::SyntheticHand;
using testing::TempDir;

Eigen::Vector3d transform(const Eigen::Matrix4d& m, const Eigen::Vector3d& p) {
  return m.topLeftCorner<3, 3>() * p + m.topRightCorner<3, 1>();
}

std::size_t files_in(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

// For every take, key and segment: (animated world × rest world⁻¹) moves each reference marker
// (in glTF units) to C · motion(marker). Returns the largest error in metres.
double max_marker_error_m(const SyntheticHand& hand, const GltfMotion& motion,
                          GltfOptions::UpAxis up) {
  const Eigen::Matrix4d c = rig_to_gltf(up);
  double worst = 0.0;
  EXPECT_EQ(motion.animations.size(), hand.takes.size());
  for (std::size_t a = 0; a < hand.takes.size() && a < motion.animations.size(); ++a) {
    const PoseTrack& take = hand.takes[a];
    const GltfAnimationSamples& anim = motion.animations[a];
    EXPECT_EQ(anim.name, take.name);
    EXPECT_EQ(anim.times_s.size(), take.frame_count());
    if (anim.times_s.size() != take.frame_count()) continue;
    const std::size_t nodes = motion.nodes.size();
    for (std::size_t k = 0; k < take.frame_count(); ++k) {
      EXPECT_EQ(anim.times_s[k], static_cast<double>(static_cast<float>(double(k) / take.fps)));
      for (std::size_t s = 0; s < hand.rig.segments.size(); ++s) {
        const int n = motion.find_node(hand.rig.segments[s].name);
        EXPECT_GE(n, 0);
        if (n < 0) return 1e9;
        const Eigen::Matrix4d moved =
            anim.world[k * nodes + static_cast<std::size_t>(n)] *
            motion.nodes[static_cast<std::size_t>(n)].rest_world.inverse();
        for (int m : hand.rig.segments[s].markers) {
          const Eigen::Vector3d p = hand.rig.reference_mm[static_cast<std::size_t>(m)];
          const Eigen::Vector3d expected = transform(c, take.at(k, s).apply(p));
          const Eigen::Vector3d actual = transform(moved, transform(c, p));
          worst = std::max(worst, (expected - actual).norm());
        }
      }
    }
  }
  return worst;
}

struct Case {
  const char* name;
  GltfOptions::Rig rig;
  bool draco;
  const char* extension;
  GltfOptions::UpAxis up;
};

void PrintTo(const Case& c, std::ostream* out) { *out << c.name; }

class RoundTrip : public ::testing::TestWithParam<Case> {};

TEST_P(RoundTrip, SegmentMotionsSurviveToOneMicrometre) {
  const Case& c = GetParam();
  TempDir dir("exporter-roundtrip");
  const SyntheticHand hand = make_synthetic_hand(dir.path());
  GltfOptions options;
  options.rig = c.rig;
  options.draco = c.draco;
  options.rig_up = c.up;
  const auto file = dir / (std::string("hand") + c.extension);
  const GltfSummary summary =
      write_gltf(file, hand.rig, hand.meshes, hand.takes, hand.pivots_mm(), options);
  const auto bin = std::filesystem::path(file).replace_extension(".bin");  // .gltf: beside it
  EXPECT_EQ(summary.bytes_written,
            std::filesystem::file_size(file) + (std::string(c.extension) == ".gltf"
                                                    ? std::filesystem::file_size(bin)
                                                    : std::uintmax_t{0}));
  EXPECT_EQ(summary.animations, 2u);
  EXPECT_TRUE(summary.warnings.empty()) << summary.warnings.front();

  const GltfMotion motion = read_gltf_motion(file);
  EXPECT_LE(max_marker_error_m(hand, motion, c.up), 1e-6);  // 1e-3 mm

  // Hierarchy = rig tree; rest world of each segment node is a pure translation.
  for (std::size_t s = 0; s < hand.rig.segments.size(); ++s) {
    const int n = motion.find_node(hand.rig.segments[s].name);
    ASSERT_GE(n, 0);
    const int parent = hand.rig.segments[s].parent;
    EXPECT_EQ(motion.nodes[n].parent,
              parent < 0 ? -1 : motion.find_node(hand.rig.segments[parent].name));
    EXPECT_TRUE((motion.nodes[n].rest_world.topLeftCorner<3, 3>().isIdentity(1e-12)));
  }
  EXPECT_EQ(motion.extensions_required.size(), c.draco ? 1u : 0u);
  if (c.draco) {
    EXPECT_EQ(motion.extensions_required[0], "KHR_draco_mesh_compression");
  }

  if (c.rig == GltfOptions::Rig::skin) {
    ASSERT_EQ(motion.skins.size(), 1u);
    const GltfSkinInfo& skin = motion.skins[0];
    ASSERT_EQ(skin.joints.size(), hand.rig.segments.size());
    EXPECT_EQ(skin.skeleton, motion.find_node("palm"));
    int mesh_node = -1;
    for (std::size_t n = 0; n < motion.nodes.size(); ++n) {
      if (motion.nodes[n].skin == 0) mesh_node = static_cast<int>(n);
    }
    ASSERT_GE(mesh_node, 0);
    EXPECT_EQ(motion.nodes[mesh_node].parent, -1);
    EXPECT_TRUE(motion.nodes[mesh_node].rest_world.isIdentity(0.0));
    for (std::size_t j = 0; j < skin.joints.size(); ++j) {
      EXPECT_NE(skin.joints[j], mesh_node) << "the mesh node must not be a joint";
      EXPECT_EQ(motion.nodes[skin.joints[j]].name, hand.rig.segments[j].name);
      // Bind pose = rest pose: world × inverse bind = identity.
      EXPECT_TRUE(
          (motion.nodes[skin.joints[j]].rest_world * skin.inverse_bind[j]).isIdentity(1e-7));
    }
    EXPECT_EQ(motion.nodes[mesh_node].vertex_count, 5u * 42u);
    EXPECT_EQ(motion.nodes[mesh_node].triangle_count, 5u * 80u);
  } else {
    EXPECT_TRUE(motion.skins.empty());
    for (const auto& segment : hand.rig.segments) {
      const GltfNodeInfo& node = motion.nodes[motion.find_node(segment.name)];
      EXPECT_EQ(node.vertex_count, 42u);
      EXPECT_EQ(node.triangle_count, 80u);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Exporter, RoundTrip,
    ::testing::Values(
        Case{"nodes_glb", GltfOptions::Rig::nodes, false, ".glb", GltfOptions::UpAxis::z_up},
        Case{"nodes_gltf", GltfOptions::Rig::nodes, false, ".gltf", GltfOptions::UpAxis::z_up},
        Case{"nodes_yup", GltfOptions::Rig::nodes, false, ".glb", GltfOptions::UpAxis::y_up},
        Case{"skin_glb", GltfOptions::Rig::skin, false, ".glb", GltfOptions::UpAxis::z_up},
        Case{"nodes_draco", GltfOptions::Rig::nodes, true, ".glb", GltfOptions::UpAxis::z_up},
        Case{"skin_draco", GltfOptions::Rig::skin, true, ".gltf", GltfOptions::UpAxis::z_up}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(RigToGltf, ZUpMillimetresBecomeYUpMetres) {
  const Eigen::Matrix4d c = rig_to_gltf(GltfOptions::UpAxis::z_up);
  EXPECT_TRUE(transform(c, {0, 0, 1000}).isApprox(Eigen::Vector3d(0, 1, 0)));   // up → +Y
  EXPECT_TRUE(transform(c, {0, 1000, 0}).isApprox(Eigen::Vector3d(0, 0, -1)));  // forward → −Z
  EXPECT_TRUE(transform(c, {1000, 0, 0}).isApprox(Eigen::Vector3d(1, 0, 0)));
  const Eigen::Matrix3d y_up = rig_to_gltf(GltfOptions::UpAxis::y_up).topLeftCorner(3, 3);
  EXPECT_TRUE(y_up.isApprox(0.001 * Eigen::Matrix3d::Identity()));
  const double determinant = c.topLeftCorner(3, 3).determinant();
  EXPECT_NEAR(determinant, 1e-9, 1e-20);  // a proper rotation × 0.001³
}

// With the pivots at the true joints every child's local translation is constant and equal to
// its rest value, so exactly the moving rotations (and the root's translation) are written.
TEST(WriteGltf, WritesOnlyChannelsThatMove) {
  TempDir dir("exporter-channels");
  const SyntheticHand hand = make_synthetic_hand(dir.path());
  GltfOptions options;
  const auto file = dir / "hand.glb";
  const GltfSummary summary =
      write_gltf(file, hand.rig, hand.meshes, hand.takes, hand.joints_mm, options);
  // grip: root T+R, four child rotations; point: index_1 rotation (11 keys), index_2 (1 key).
  EXPECT_EQ(summary.channels_written, 6u + 2u);
  EXPECT_EQ(summary.channels_omitted, 4u + 8u);
  EXPECT_EQ(summary.keys_written, 6u * 31u + 11u + 1u);

  const GltfMotion motion = read_gltf_motion(file);
  ASSERT_EQ(motion.animations.size(), 2u);
  const auto& point = motion.animations[1];
  ASSERT_EQ(point.channels.size(), 2u);
  for (const GltfChannel& c : point.channels) {
    EXPECT_EQ(c.path, "rotation");
    EXPECT_EQ(c.interpolation, "LINEAR");
    const std::string& name = motion.nodes[c.node].name;
    if (name == "index_2") {
      ASSERT_EQ(c.times_s.size(), 1u);  // constant, not the rest value → one key
      EXPECT_NEAR(2 * std::acos(std::abs(c.values[3])), 0.5, 1e-6);
    } else {
      EXPECT_EQ(name, "index_1");
      EXPECT_EQ(c.times_s.size(), 11u);
    }
  }
  // Rest pose nodes have no translation channel for children.
  for (const GltfChannel& c : motion.animations[0].channels) {
    if (c.path == "translation") {
      EXPECT_EQ(motion.nodes[c.node].name, "palm");
    }
  }
  EXPECT_LE(max_marker_error_m(hand, motion, GltfOptions::UpAxis::z_up), 1e-6);
}

TEST(WriteGltf, QuaternionKeysStayInOneHemisphere) {
  TempDir dir("exporter-hemisphere");
  const SyntheticHand hand = make_synthetic_hand(dir.path());
  const auto file = dir / "hand.glb";
  write_gltf(file, hand.rig, hand.meshes, hand.takes, hand.pivots_mm(), {});
  const GltfMotion motion = read_gltf_motion(file);
  bool saw_long_turn = false;
  for (const GltfChannel& c : motion.animations[0].channels) {
    if (c.path != "rotation") continue;
    ASSERT_EQ(c.width, 4);
    for (std::size_t k = 0; k + 1 < c.times_s.size(); ++k) {
      const Eigen::Map<const Eigen::Vector4d> a(c.values.data() + 4 * k);
      const Eigen::Map<const Eigen::Vector4d> b(c.values.data() + 4 * k + 4);
      EXPECT_GT(a.dot(b), 0.0) << motion.nodes[c.node].name << " key " << k;
      EXPECT_NEAR(a.norm(), 1.0, 1e-6);
    }
    // index_3 turns 6.5 rad: its w must pass through -1 (not flip back to the +w hemisphere).
    if (motion.nodes[c.node].name == "index_3") {
      saw_long_turn = c.values[4 * (c.times_s.size() - 1) + 3] < -0.9;
    }
  }
  EXPECT_TRUE(saw_long_turn);
}

TEST(WriteGltf, MeshVerticesAreRelativeToTheNodePivot) {
  TempDir dir("exporter-pivot");
  const SyntheticHand hand = make_synthetic_hand(dir.path());
  GltfOptions options;
  const auto file = dir / "hand.gltf";
  write_gltf(file, hand.rig, hand.meshes, hand.takes, hand.joints_mm, options);
  const GltfMotion motion = read_gltf_motion(file);
  const Eigen::Matrix4d c = rig_to_gltf(options.rig_up);
  for (std::size_t s = 0; s < hand.rig.segments.size(); ++s) {
    const GltfNodeInfo& node = motion.nodes[motion.find_node(hand.rig.segments[s].name)];
    const Eigen::Vector3d origin = node.rest_world.topRightCorner(3, 1);
    EXPECT_TRUE(origin.isApprox(transform(c, hand.joints_mm[s]), 1e-12));
    ASSERT_EQ(node.positions.size(), hand.meshes[s].vertex_count());
    for (std::size_t v = 0; v < node.positions.size(); ++v) {
      const Eigen::Vector3d world = transform(node.rest_world, node.positions[v].cast<double>());
      const Eigen::Vector3d expected = transform(c, hand.meshes[s].positions_mm[v].cast<double>());
      EXPECT_LE((world - expected).norm(), 1e-7);
    }
  }
}

TEST(WriteGltf, DracoKeepsGeometryWithinQuantisation) {
  TempDir dir("exporter-draco-geometry");
  const SyntheticHand hand = make_synthetic_hand(dir.path());
  GltfOptions options;
  options.draco = true;
  const auto file = dir / "hand.glb";
  const auto plain = dir / "plain.glb";
  write_gltf(file, hand.rig, hand.meshes, hand.takes, hand.pivots_mm(), options);
  write_gltf(plain, hand.rig, hand.meshes, hand.takes, hand.pivots_mm(), {});
  EXPECT_LT(std::filesystem::file_size(file), std::filesystem::file_size(plain));
  const GltfMotion motion = read_gltf_motion(file);
  const Eigen::Matrix4d c = rig_to_gltf(options.rig_up);
  for (std::size_t s = 0; s < hand.rig.segments.size(); ++s) {
    const GltfNodeInfo& node = motion.nodes[motion.find_node(hand.rig.segments[s].name)];
    ASSERT_EQ(node.positions.size(), hand.meshes[s].vertex_count());
    // Draco may reorder vertices: each decoded one must be near some original one. 14 bits
    // over a ≤ 90 mm box: steps of ≤ 6 µm.
    for (const Eigen::Vector3f& p : node.positions) {
      const Eigen::Vector3d world = transform(node.rest_world, p.cast<double>());
      double nearest = 1e9;
      for (const auto& q : hand.meshes[s].positions_mm) {
        nearest = std::min(nearest, (world - transform(c, q.cast<double>())).norm());
      }
      EXPECT_LE(nearest, 6e-6);
    }
  }
}

// The JSON side of KHR_draco_mesh_compression: declared used and required, 16-bit indices
// (assimp 5.2 rejects 32-bit Draco indices), POSITION bounds, one compressed view per primitive.
TEST(WriteGltf, DracoPrimitivesAreDeclaredWithShortIndicesAndBounds) {
  TempDir dir("exporter-draco-json");
  const SyntheticHand hand = make_synthetic_hand(dir.path());
  GltfOptions options;
  options.draco = true;
  options.rig = GltfOptions::Rig::skin;
  const auto file = dir / "hand.gltf";
  write_gltf(file, hand.rig, hand.meshes, hand.takes, hand.pivots_mm(), options);
  std::ifstream in(file);
  const nlohmann::json gltf = nlohmann::json::parse(in);
  const std::string draco = "KHR_draco_mesh_compression";
  EXPECT_EQ(gltf["extensionsUsed"], nlohmann::json::array({draco}));
  EXPECT_EQ(gltf["extensionsRequired"], nlohmann::json::array({draco}));
  ASSERT_EQ(gltf["meshes"].size(), 1u);
  ASSERT_EQ(gltf["meshes"][0]["primitives"].size(), 5u);
  for (const auto& primitive : gltf["meshes"][0]["primitives"]) {
    const auto& extension = primitive["extensions"][draco];
    ASSERT_TRUE(extension.contains("bufferView"));
    for (const char* name : {"POSITION", "NORMAL", "JOINTS_0", "WEIGHTS_0"}) {
      EXPECT_TRUE(extension["attributes"].contains(name)) << name;
      EXPECT_FALSE(
          gltf["accessors"][primitive["attributes"][name].get<int>()].contains("bufferView"))
          << name;
    }
    const auto& indices = gltf["accessors"][primitive["indices"].get<int>()];
    EXPECT_EQ(indices["componentType"], 5123);  // UNSIGNED_SHORT
    EXPECT_EQ(indices["count"], 240);
    const auto& position = gltf["accessors"][primitive["attributes"]["POSITION"].get<int>()];
    EXPECT_EQ(position["count"], 42);
    ASSERT_EQ(position["min"].size(), 3u);
    ASSERT_EQ(position["max"].size(), 3u);
  }
  // Animation inputs carry their bounds too; times are k / fps.
  for (const auto& animation : gltf["animations"]) {
    for (const auto& sampler : animation["samplers"]) {
      const auto& input = gltf["accessors"][sampler["input"].get<int>()];
      EXPECT_EQ(input["min"][0], 0.0);
      EXPECT_TRUE(input["max"][0] == 0.0 || input["max"][0] == static_cast<double>(1.0f) ||
                  input["max"][0] == static_cast<double>(0.4f))
          << input["max"][0];
    }
  }
}

TEST(WriteGltf, OneFrameTakeAndNoTakes) {
  TempDir dir("exporter-short");
  SyntheticHand hand = make_synthetic_hand(dir.path());
  hand.takes[0].motions.resize(hand.rig.segments.size());  // first frame only
  const auto file = dir / "hand.glb";
  const GltfSummary one =
      write_gltf(file, hand.rig, hand.meshes, std::span(hand.takes).first(1), hand.pivots_mm(), {});
  EXPECT_EQ(one.animations, 1u);
  EXPECT_EQ(one.keys_written, one.channels_written);  // every channel a single key
  const GltfSummary none = write_gltf(file, hand.rig, hand.meshes, {}, hand.pivots_mm(), {});
  EXPECT_EQ(none.animations, 0u);
  EXPECT_TRUE(read_gltf_motion(file).animations.empty());
}

TEST(WriteGltf, RejectsNonFiniteMotionNamingTheFrame) {
  TempDir dir("exporter-bad-motion");
  SyntheticHand hand = make_synthetic_hand(dir.path());
  const std::size_t n = hand.rig.segments.size();
  hand.takes[0].motions[3 * n + 2].translation_mm.x() = std::nan("");
  const auto file = dir / "hand.glb";
  try {
    write_gltf(file, hand.rig, hand.meshes, hand.takes, hand.pivots_mm(), {});
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "take 'grip'");
    EXPECT_EQ(e.place(), "frame 3");
  }
  EXPECT_FALSE(std::filesystem::exists(file));
  EXPECT_EQ(files_in(dir.path()), 1u);  // thumb.bmp only: no output, no temporary
}

TEST(WriteGltf, RejectsNonUnitRotationAndBadFps) {
  TempDir dir("exporter-bad-take");
  SyntheticHand hand = make_synthetic_hand(dir.path());
  const auto file = dir / "hand.glb";
  SyntheticHand scaled = hand;
  scaled.takes[1].motions[7].rotation.coeffs() *= 1.1;
  try {
    write_gltf(file, scaled.rig, scaled.meshes, scaled.takes, scaled.pivots_mm(), {});
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "take 'point'");
    EXPECT_EQ(e.place(), "frame 1");
  }
  hand.takes[1].fps = 0.0;
  EXPECT_THROW(write_gltf(file, hand.rig, hand.meshes, hand.takes, hand.pivots_mm(), {}),
               InputError);
  EXPECT_FALSE(std::filesystem::exists(file));
}

TEST(WriteGltf, RejectsBadMeshNamingFileAndPlace) {
  TempDir dir("exporter-bad-mesh");
  SyntheticHand hand = make_synthetic_hand(dir.path());
  const auto file = dir / "hand.glb";
  SyntheticHand bad_index = hand;
  bad_index.meshes[2].triangles[5][1] = 42;
  try {
    write_gltf(file, bad_index.rig, bad_index.meshes, bad_index.takes, bad_index.pivots_mm(), {});
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), hand.rig.segments[2].mesh_path);
    EXPECT_EQ(e.place(), "triangle 5");
  }
  SyntheticHand bad_vertex = hand;
  bad_vertex.meshes[1].positions_mm[9].y() = std::numeric_limits<float>::infinity();
  try {
    write_gltf(file, bad_vertex.rig, bad_vertex.meshes, bad_vertex.takes, bad_vertex.pivots_mm(),
               {});
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.place(), "vertex 9");
  }
  SyntheticHand bad_texture = hand;
  std::ofstream(dir / "junk.png") << "not an image";
  bad_texture.meshes[4].texture_path = (dir / "junk.png").string();
  try {
    write_gltf(file, bad_texture.rig, bad_texture.meshes, bad_texture.takes,
               bad_texture.pivots_mm(), {});
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), (dir / "junk.png").string());
  }
  EXPECT_FALSE(std::filesystem::exists(file));
}

TEST(WriteGltf, OutputErrorsLeaveNothingBehind) {
  TempDir dir("exporter-bad-output");
  const SyntheticHand hand = make_synthetic_hand(dir.path());
  EXPECT_THROW(
      write_gltf(dir / "hand.obj", hand.rig, hand.meshes, hand.takes, hand.pivots_mm(), {}),
      OutputError);
  EXPECT_THROW(write_gltf(dir / "missing" / "hand.glb", hand.rig, hand.meshes, hand.takes,
                          hand.pivots_mm(), {}),
               OutputError);
  EXPECT_EQ(files_in(dir.path()), 1u);  // thumb.bmp only
}

TEST(WriteGltf, MeshlessSegmentIsANodeWithAWarning) {
  TempDir dir("exporter-meshless");
  SyntheticHand hand = make_synthetic_hand(dir.path());
  hand.meshes[3] = TriangleMesh{};
  const auto file = dir / "hand.glb";
  const GltfSummary summary =
      write_gltf(file, hand.rig, hand.meshes, hand.takes, hand.pivots_mm(), {});
  ASSERT_EQ(summary.warnings.size(), 1u);
  EXPECT_NE(summary.warnings[0].find("index_3"), std::string::npos);
  EXPECT_EQ(summary.meshes, 4u);
  const GltfMotion motion = read_gltf_motion(file);
  EXPECT_EQ(motion.nodes[motion.find_node("index_3")].vertex_count, 0u);
  EXPECT_LE(max_marker_error_m(hand, motion, GltfOptions::UpAxis::z_up), 1e-6);
}

TEST(ReadGltfMotion, RejectsAFileThatIsNotGltf) {
  TempDir dir("exporter-read-bad");
  std::ofstream(dir / "junk.glb") << "glTF but not really";
  EXPECT_THROW(read_gltf_motion(dir / "junk.glb"), InputError);
  EXPECT_THROW(read_gltf_motion(dir / "absent.gltf"), InputError);
}

}  // namespace
}  // namespace glovebake

namespace glovebake {
namespace {

// .gltf keeps its buffer in <name>.bin beside it (read back the same as the .glb), or inside
// the JSON as base64 on request.
TEST(WriteGltfContainer, GltfBufferIsABinFileBesideItOrEmbeddedOnRequest) {
  TempDir dir("gltf-bin");
  const testing::SyntheticHand hand = make_synthetic_hand(dir.path());
  GltfOptions options;
  write_gltf(dir / "hand.glb", hand.rig, hand.meshes, hand.takes, hand.pivots_mm(), options);
  const GltfSummary split =
      write_gltf(dir / "hand.gltf", hand.rig, hand.meshes, hand.takes, hand.pivots_mm(), options);
  ASSERT_TRUE(std::filesystem::exists(dir / "hand.bin"));
  const nlohmann::json gltf = nlohmann::json::parse(std::ifstream(dir / "hand.gltf"));
  EXPECT_EQ(gltf["buffers"][0]["uri"], "hand.bin");
  EXPECT_EQ(gltf["buffers"][0]["byteLength"].get<std::uintmax_t>(),
            std::filesystem::file_size(dir / "hand.bin"));
  EXPECT_EQ(split.bytes_written, std::filesystem::file_size(dir / "hand.gltf") +
                                     std::filesystem::file_size(dir / "hand.bin"));
  const GltfMotion glb = read_gltf_motion(dir / "hand.glb"),
                   text = read_gltf_motion(dir / "hand.gltf");
  ASSERT_EQ(glb.animations.size(), text.animations.size());
  for (std::size_t a = 0; a < glb.animations.size(); ++a)
    EXPECT_EQ(glb.animations[a].world, text.animations[a].world) << a;

  options.embed_buffers = true;
  write_gltf(dir / "one.gltf", hand.rig, hand.meshes, hand.takes, hand.pivots_mm(), options);
  EXPECT_FALSE(std::filesystem::exists(dir / "one.bin"));
  const nlohmann::json one = nlohmann::json::parse(std::ifstream(dir / "one.gltf"));
  EXPECT_EQ(
      one["buffers"][0]["uri"].get<std::string>().rfind("data:application/octet-stream;base64,", 0),
      0u);
  EXPECT_EQ(read_gltf_motion(dir / "one.gltf").animations[0].world, glb.animations[0].world);
}

}  // namespace
}  // namespace glovebake
