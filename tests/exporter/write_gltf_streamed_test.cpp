// The exporter's key conversion on several threads and from streamed takes: the file must not
// depend on either (byte for byte), across the runs' joins (quaternion hemisphere, constant
// channels), and errors must name the first bad frame and leave nothing behind.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "core/errors.h"
#include "exporter/estimate_pivots.h"
#include "exporter/write_gltf.h"
#include "importers/read_gltf_motion.h"
#include "tests/exporter/synthetic_hand.h"

namespace glovebake {
namespace {

using testing::make_synthetic_hand;
using testing::SyntheticHand;
using testing::TempDir;

std::string bytes_of(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The synthetic "grip" take stretched to `frames` frames (each segment's motion interpolated
// between grip's keys), with every third frame's rotations given as −q: the same rotations,
// so the exporter has to choose each key's hemisphere itself, also where threads' runs meet.
PoseTrack long_take(const PoseTrack& grip, std::size_t frames) {
  PoseTrack take;
  take.name = "long_grip";
  take.fps = 120.0;
  take.segment_count = grip.segment_count;
  const std::size_t last = grip.frame_count() - 1;
  for (std::size_t f = 0; f < frames; ++f) {
    const double u =
        static_cast<double>(f) * static_cast<double>(last) / static_cast<double>(frames - 1);
    const std::size_t k = std::min(static_cast<std::size_t>(u), last - 1);
    const double w = u - static_cast<double>(k);
    for (std::size_t s = 0; s < take.segment_count; ++s) {
      const RigidMotion& a = grip.at(k, s);
      const RigidMotion& b = grip.at(k + 1, s);
      RigidMotion m;
      m.rotation = a.rotation.slerp(w, b.rotation).normalized();
      if (f % 3 == 1) m.rotation.coeffs() = -m.rotation.coeffs();
      m.translation_mm = (1 - w) * a.translation_mm + w * b.translation_mm;
      take.motions.push_back(m);
    }
  }
  return take;
}

// Reads a PoseTrack `block` frames at a time, optionally failing at one frame.
class BlockReader final : public MotionReader {
 public:
  BlockReader(const PoseTrack& track, std::size_t block, std::size_t bad_frame)
      : track_(track), block_(block), bad_frame_(bad_frame) {}
  std::span<const RigidMotion> read(std::size_t begin) override {
    if (begin < last_end_) throw std::logic_error("read out of order");
    const std::size_t n = std::min(block_, track_.frame_count() - begin);
    if (bad_frame_ >= begin && bad_frame_ < begin + n) {
      throw InputError("glove.csv", "frame " + std::to_string(bad_frame_),
                       "sensor 'index_mcp' is a dropout");
    }
    last_end_ = begin + n;
    return std::span(track_.motions)
        .subspan(begin * track_.segment_count, n * track_.segment_count);
  }

 private:
  const PoseTrack& track_;
  std::size_t block_;
  std::size_t bad_frame_;
  std::size_t last_end_ = 0;
};

TakeStream stream_of(const PoseTrack& track, std::size_t block, std::size_t bad_frame = SIZE_MAX) {
  return TakeStream{
      track.name,
      track.fps,
      track.frame_count(),
      [&track, block, bad_frame] { return std::make_unique<BlockReader>(track, block, bad_frame); },
      {},
      {},
      {}};
}

TEST(WriteGltfThreads, TheFileIsTheSameForAnyThreadCount) {
  TempDir dir("exporter-threads");
  SyntheticHand hand = make_synthetic_hand(dir.path());
  hand.takes.push_back(long_take(hand.takes[0], 5000));  // runs of 1024-frame blocks
  GltfOptions options;
  const std::vector<Eigen::Vector3d> pivots = hand.pivots_mm();
  const GltfSummary one =
      write_gltf(dir / "one.glb", hand.rig, hand.meshes, hand.takes, pivots, options);
  const std::string reference = bytes_of(dir / "one.glb");
  for (unsigned threads : {2u, 3u, 8u}) {
    options.threads = threads;
    const auto file = dir / ("t" + std::to_string(threads) + ".glb");
    const GltfSummary summary =
        write_gltf(file, hand.rig, hand.meshes, hand.takes, pivots, options);
    EXPECT_EQ(summary.channels_written, one.channels_written) << threads;
    EXPECT_TRUE(bytes_of(file) == reference) << threads << " threads write a different file";
  }

  // The long take's rotation keys are continuous although every third input is −q.
  const GltfMotion motion = read_gltf_motion(dir / "one.glb");
  ASSERT_EQ(motion.animations.size(), 3u);
  std::size_t rotation_channels = 0;
  for (const GltfChannel& c : motion.animations[2].channels) {
    if (c.path != "rotation") continue;
    ++rotation_channels;
    ASSERT_EQ(c.times_s.size(), 5000u);
    for (std::size_t k = 0; k + 1 < c.times_s.size(); ++k) {
      const Eigen::Map<const Eigen::Vector4d> a(c.values.data() + 4 * k);
      const Eigen::Map<const Eigen::Vector4d> b(c.values.data() + 4 * k + 4);
      ASSERT_GT(a.dot(b), 0.0) << motion.nodes[c.node].name << " key " << k;
    }
  }
  EXPECT_EQ(rotation_channels, 5u);
}

TEST(WriteGltfThreads, ConstantChannelsAreFoundAcrossRuns) {
  TempDir dir("exporter-threads-constant");
  SyntheticHand hand = make_synthetic_hand(dir.path());
  PoseTrack take = long_take(hand.takes[0], 4000);
  // thumb_1 (segment 4) follows the palm rigidly: its local channels are constant, given as ±q.
  // index_3 (segment 3) is rigid on index_2 except for one frame in the last run.
  for (std::size_t f = 0; f < take.frame_count(); ++f) {
    take.motions[f * 5 + 4] = take.motions[f * 5];
    take.motions[f * 5 + 3] = take.motions[f * 5 + 2];
  }
  take.motions[3999 * 5 + 3].translation_mm.x() += 0.01;
  hand.takes = {take};
  GltfOptions options;
  const GltfSummary one =
      write_gltf(dir / "one.glb", hand.rig, hand.meshes, hand.takes, hand.joints_mm, options);
  options.threads = 4;
  const GltfSummary four =
      write_gltf(dir / "four.glb", hand.rig, hand.meshes, hand.takes, hand.joints_mm, options);
  EXPECT_TRUE(bytes_of(dir / "one.glb") == bytes_of(dir / "four.glb"));
  EXPECT_EQ(four.channels_written, one.channels_written);
  const GltfMotion motion = read_gltf_motion(dir / "four.glb");
  ASSERT_EQ(motion.animations.size(), 1u);
  std::size_t index_3_keys = 0;
  for (const GltfChannel& c : motion.animations[0].channels) {
    const std::string& name = motion.nodes[c.node].name;
    EXPECT_NE(name, "thumb_1") << c.path << ": a constant rest channel is omitted";
    if (name == "index_3") index_3_keys += c.times_s.size();
  }
  // index_3: its translation moves in one frame (all keys); its rotation stays at rest.
  EXPECT_EQ(index_3_keys, 4000u);
}

TEST(WriteGltfStreamed, EqualsTheFileOfTheWholeTrack) {
  TempDir dir("exporter-streamed");
  SyntheticHand hand = make_synthetic_hand(dir.path());
  hand.takes.push_back(
      long_take(hand.takes[0], 2 * kPivotSampleFrames + 7));  // pivots from a sample
  GltfOptions options;
  const std::vector<Eigen::Vector3d> whole_pivots = hand.pivots_mm();
  // Same file names in two folders: the .gltf names its .bin.
  std::filesystem::create_directories(dir / "whole");
  std::filesystem::create_directories(dir / "streamed");
  write_gltf(dir / "whole/hand.gltf", hand.rig, hand.meshes, hand.takes, whole_pivots, options);
  std::vector<TakeStream> streams;
  for (const PoseTrack& take : hand.takes) streams.push_back(stream_of(take, 7));
  // The pivots estimated through the streams (their sample frames read block by block) are
  // those of the whole tracks.
  const std::vector<Eigen::Vector3d> pivots = estimate_pivots_mm(hand.rig, streams);
  ASSERT_EQ(pivots.size(), whole_pivots.size());
  for (std::size_t s = 0; s < pivots.size(); ++s) EXPECT_EQ(pivots[s], whole_pivots[s]);
  for (unsigned threads : {1u, 3u}) {
    options.threads = threads;
    write_gltf_streamed(dir / "streamed/hand.gltf", hand.rig, hand.meshes, streams, pivots,
                        options);
    EXPECT_TRUE(bytes_of(dir / "streamed/hand.gltf") == bytes_of(dir / "whole/hand.gltf"))
        << threads;
    EXPECT_TRUE(bytes_of(dir / "streamed/hand.bin") == bytes_of(dir / "whole/hand.bin")) << threads;
  }
}

TEST(WriteGltfStreamed, ProgressCountsEveryFrameOfEveryTakeInOrder) {
  TempDir dir("exporter-streamed-progress");
  SyntheticHand hand = make_synthetic_hand(dir.path());
  hand.takes.push_back(long_take(hand.takes[0], 50000));
  std::vector<TakeStream> streams;
  std::size_t total = 0;
  for (const PoseTrack& take : hand.takes) {
    streams.push_back(stream_of(take, 16));
    total += take.frame_count();
  }
  GltfOptions options;
  options.threads = 2;
  std::vector<std::pair<std::size_t, std::size_t>> calls;
  write_gltf_streamed(dir / "hand.glb", hand.rig, hand.meshes, streams, hand.pivots_mm(), options,
                      [&](std::size_t done, std::size_t of) { calls.emplace_back(done, of); });
  ASSERT_GE(calls.size(), 4u);  // the long take reports on the way, not only at its end
  for (std::size_t i = 0; i < calls.size(); ++i) {
    EXPECT_EQ(calls[i].second, total);
    EXPECT_LE(calls[i].first, total);
    if (i > 0) {
      EXPECT_GE(calls[i].first, calls[i - 1].first) << i;
    }
  }
  EXPECT_EQ(calls.back().first, total);
}

TEST(WriteGltfStreamed, AReaderErrorNamesTheFirstBadFrameAndWritesNothing) {
  TempDir dir("exporter-streamed-error");
  SyntheticHand hand = make_synthetic_hand(dir.path());
  const PoseTrack take = long_take(hand.takes[0], 6000);
  GltfOptions options;
  options.threads = 3;
  // Bad frames in the second and third runs: the error is the second run's.
  const std::vector<TakeStream> streams = {stream_of(take, 16, 2500)};
  TakeStream both = streams[0];
  both.open = [&take] {
    struct Two final : MotionReader {
      explicit Two(const PoseTrack& t) : a(t, 16, 2500), b(t, 16, 5000) {}
      std::span<const RigidMotion> read(std::size_t begin) override {
        return begin >= 4096 ? b.read(begin) : a.read(begin);
      }
      BlockReader a, b;
    };
    return std::make_unique<Two>(take);
  };
  for (const TakeStream& stream : {streams[0], both}) {
    try {
      write_gltf_streamed(dir / "hand.glb", hand.rig, hand.meshes, std::span(&stream, 1),
                          hand.joints_mm, options);
      FAIL() << "no InputError";
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), "glove.csv");
      EXPECT_EQ(e.place(), "frame 2500");
    }
  }
  // A non-finite motion in a later run: named by the exporter, as for a whole track.
  PoseTrack bad = take;
  bad.motions[4321 * 5 + 2].rotation.w() = std::nan("");
  const TakeStream bad_stream = stream_of(bad, 16);
  try {
    write_gltf_streamed(dir / "hand.glb", hand.rig, hand.meshes, std::span(&bad_stream, 1),
                        hand.joints_mm, options);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "take 'long_grip'");
    EXPECT_EQ(e.place(), "frame 4321");
    // The reducer's text for the same check (core/motion.h motion_problem).
    EXPECT_EQ(e.detail(), "segment '" + hand.rig.segments[2].name + "': motion is not finite");
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "hand.glb"));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()),
                          std::filesystem::directory_iterator()),
            1);
}

TEST(WriteGltfStreamed, FrameTablesAreAccessorsTheAnimationsExtrasName) {
  TempDir dir("exporter-frame-tables");
  SyntheticHand hand = make_synthetic_hand(dir.path());
  TakeStream stream = stream_of(hand.takes[0], 7);
  FrameTable table{"glovebake_test", "mm", {"a", "b"}, {}};
  for (std::size_t i = 0; i < 2 * stream.frames; ++i)
    table.values.push_back(0.25f * float(i) - 3.0f);
  stream.tables.push_back(table);
  const std::vector<TakeStream> streams = {stream};
  write_gltf_streamed(dir / "hand.gltf", hand.rig, hand.meshes, streams, hand.pivots_mm());
  std::ifstream in(dir / "hand.gltf");
  const nlohmann::json json = nlohmann::json::parse(in);
  const nlohmann::json& entry = json["animations"][0]["extras"]["glovebake_test"];
  EXPECT_EQ(entry["unit"], "mm");
  EXPECT_EQ(entry["columns"], nlohmann::json::array({"a", "b"}));
  const nlohmann::json& accessor = json["accessors"][entry["accessor"].get<std::size_t>()];
  EXPECT_EQ(accessor["componentType"], 5126);  // FLOAT
  EXPECT_EQ(accessor["type"], "SCALAR");
  ASSERT_EQ(accessor["count"], table.values.size());
  const nlohmann::json& view = json["bufferViews"][accessor["bufferView"].get<std::size_t>()];
  EXPECT_FALSE(view.contains("target"));  // data, not vertices or indices
  const std::string bin = bytes_of(dir / "hand.bin");
  const std::size_t offset =
      view.value("byteOffset", std::size_t(0)) + accessor.value("byteOffset", std::size_t(0));
  ASSERT_LE(offset + table.values.size() * sizeof(float), bin.size());
  std::vector<float> read(table.values.size());
  std::memcpy(read.data(), bin.data() + offset, read.size() * sizeof(float));
  EXPECT_EQ(read, table.values);  // exactly: floats in, floats out
  // The frame rate and count stay beside them.
  EXPECT_EQ(json["animations"][0]["extras"]["frames"], stream.frames);

  // A table that is not frames x columns is the caller's bug, and nothing is written.
  stream.tables[0].values.pop_back();
  const std::vector<TakeStream> short_table = {stream};
  EXPECT_THROW(
      write_gltf_streamed(dir / "short.glb", hand.rig, hand.meshes, short_table, hand.pivots_mm()),
      std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(dir / "short.glb"));
}

}  // namespace
}  // namespace glovebake
