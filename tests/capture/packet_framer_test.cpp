#include "capture/packet_framer.h"

#include <gtest/gtest.h>

#include <random>

#include "capture/decode_report.h"
#include "tests/capture/pty_glove.h"

namespace glovebake {
namespace {

using testing::Bytes;
using testing::cyberglove_record;
using testing::vmg30_frame;
using testing::vmg30_packet;

const std::string kSourceProfiles = std::string(GLOVEBAKE_SOURCE_DIR) + "/profiles/";

const SerialPacket& vmg30() {
  static const GloveProfile profile = read_glove_profile(kSourceProfiles + "vmg30.json");
  return profile.serial->packet;
}

const SerialPacket& cyberglove() {
  static const GloveProfile profile = read_glove_profile(kSourceProfiles + "cyberglove-18.json");
  return profile.serial->packet;
}

// Feeds `stream` in pieces of `piece` bytes (0: all at once) and collects the packets.
std::vector<Bytes> frame(PacketFramer& framer, const Bytes& stream, std::size_t piece = 0) {
  std::vector<Bytes> packets;
  const std::size_t step = piece ? piece : std::max<std::size_t>(stream.size(), 1);
  for (std::size_t at = 0; at < stream.size(); at += step) {
    const std::size_t n = std::min(step, stream.size() - at);
    framer.feed(std::span(stream).subspan(at, n));
    while (auto p = framer.next()) packets.emplace_back(p->begin(), p->end());
  }
  framer.finish();
  return packets;
}

void append(Bytes& to, const Bytes& bytes) { to.insert(to.end(), bytes.begin(), bytes.end()); }

TEST(PacketFramer, KnownVmg30Packet) {
  // Three payload bytes: length 5, sum 0x24 + 0x0a + 0x05 + 1 + 2 + 3 = 0x39.
  const Bytes packet = vmg30_frame(0x0a, {1, 2, 3});
  EXPECT_EQ(packet, (Bytes{0x24, 0x0a, 0x05, 1, 2, 3, 0x39, 0x23}));
  EXPECT_EQ(vmg30_packet(0).size(), 92u);
  EXPECT_EQ(vmg30().min_size(), 4);
  EXPECT_EQ(vmg30().max_size(), 255 + 3);
}

TEST(PacketFramer, SplitsAnywhereGiveTheSamePackets) {
  Bytes stream;
  std::vector<Bytes> sent;
  for (std::size_t i = 0; i < 30; ++i) {
    sent.push_back(vmg30_packet(i));
    append(stream, sent.back());
  }
  for (std::size_t piece : {0, 1, 2, 7, 91, 92, 93, 500}) {
    SCOPED_TRACE(piece);
    PacketFramer framer(vmg30());
    EXPECT_EQ(frame(framer, stream, piece), sent);
    EXPECT_EQ(framer.stats().packets, 30u);
    EXPECT_EQ(framer.stats().skipped_bytes, 0u);
    EXPECT_EQ(framer.stats().bad_checksum + framer.stats().bad_framing, 0u);
  }
}

TEST(PacketFramer, EachGlitchCostsOnlyItsOwnPacket) {
  Bytes stream;
  std::vector<Bytes> good;
  auto add_good = [&](std::size_t i) {
    good.push_back(vmg30_packet(i));
    append(stream, good.back());
  };
  const Bytes banner = {'V', 'M', 'G', '3', '0', '\r', '\n'};
  append(stream, banner);  // noise before the first packet
  for (std::size_t i = 0; i < 5; ++i) add_good(i);
  Bytes bad_sum = vmg30_packet(5);
  bad_sum[50] ^= 0x40;
  append(stream, bad_sum);
  add_good(6);
  const Bytes torn = vmg30_packet(7);
  append(stream, Bytes(torn.begin(), torn.begin() + 40));  // cut mid-packet, the next follows
  add_good(8);
  append(stream, vmg30_frame(0x13, {1, 2, 3}));  // a reply (firmware version): another kind
  add_good(9);
  Bytes long_length = vmg30_packet(10);
  long_length[2] = 1;  // length 1 + 3 = 4 bytes: no room for a payload... and no '#' there
  append(stream, long_length);
  add_good(11);
  const Bytes cut_at_end = vmg30_packet(12);
  append(stream, Bytes(cut_at_end.begin(), cut_at_end.begin() + 30));

  for (std::size_t piece : {0, 1, 13}) {
    SCOPED_TRACE(piece);
    PacketFramer framer(vmg30());
    EXPECT_EQ(frame(framer, stream, piece), good);
    const FramingStats& s = framer.stats();
    EXPECT_EQ(s.packets, good.size() + 1);  // the reply is a good packet of another kind
    EXPECT_EQ(s.other_packets, 1u);
    EXPECT_EQ(s.bad_checksum, 1u);
    EXPECT_EQ(s.bad_framing, 3u);  // the torn one, the wrong length, the one cut at the end
    EXPECT_EQ(s.skipped_bytes, banner.size() + bad_sum.size() + 40 + long_length.size() + 30);
  }
}

TEST(PacketFramer, FixedSizeRecordsResyncAfterATornOne) {
  Bytes stream;
  std::vector<Bytes> good;
  for (std::size_t i = 0; i < 40; ++i) {
    const Bytes record = cyberglove_record(i);
    if (i == 17) {
      append(stream, Bytes(record.begin(), record.begin() + 9));
      continue;
    }
    good.push_back(record);
    append(stream, record);
  }
  PacketFramer framer(cyberglove());
  EXPECT_EQ(frame(framer, stream, 3), good);
  EXPECT_EQ(framer.stats().bad_framing, 1u);
  EXPECT_EQ(framer.stats().skipped_bytes, 9u);
}

TEST(PacketFramer, RandomNoiseNeverCrashesAndKeepsFollowingPackets) {
  std::mt19937 random(7);
  Bytes stream;
  std::vector<Bytes> good;
  for (std::size_t i = 0; i < 200; ++i) {
    Bytes noise(random() % 40);
    for (auto& b : noise) b = static_cast<std::uint8_t>(random() % 3 == 0 ? 0x24 : random());
    append(stream, noise);
    good.push_back(vmg30_packet(i));
    append(stream, good.back());
  }
  PacketFramer framer(vmg30());
  const auto packets = frame(framer, stream, 64);
  // Noise can hide a packet only by posing as a longer one that happens to check out; every
  // packet found is one that was sent, in order.
  ASSERT_GE(packets.size(), 190u);
  std::size_t at = 0;
  for (const Bytes& p : packets) {
    while (at < good.size() && good[at] != p) ++at;
    ASSERT_LT(at, good.size()) << "a packet that was never sent";
  }
}

}  // namespace
}  // namespace glovebake
