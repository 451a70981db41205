// libFuzzer target for PacketFramer (a serial glove's byte stream -> packets). The input is a
// profile selector byte (profiles/vmg30.json: sync, length field, end byte, byte sum, match;
// profiles/cyberglove-18.json: sync, fixed size, end byte), a piece size byte, then the stream.
// Every packet returned must be well framed for its profile, and the packets and counts must
// not depend on how the stream was split into reads.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "capture/glove_profile.h"
#include "capture/packet_framer.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

using glovebake::GloveProfile;
using glovebake::PacketFramer;
using glovebake::SerialPacket;
using Packets = std::vector<std::vector<std::uint8_t>>;

const std::array<GloveProfile, 2>& profiles() {
  static const std::array<GloveProfile, 2> all = {
      glovebake::read_glove_profile(GLOVEBAKE_PROFILES_DIR "/vmg30.json"),
      glovebake::read_glove_profile(GLOVEBAKE_PROFILES_DIR "/cyberglove-18.json")};
  return all;
}

void check_packet(const SerialPacket& format, std::span<const std::uint8_t> p) {
  const auto size = static_cast<int>(p.size());
  GLOVEBAKE_FUZZ_CHECK(size >= format.min_size() && size <= format.max_size());
  GLOVEBAKE_FUZZ_CHECK(std::equal(format.sync.begin(), format.sync.end(), p.begin()));
  GLOVEBAKE_FUZZ_CHECK(std::equal(format.end.rbegin(), format.end.rend(), p.rbegin()));
  if (format.checksum) {
    const std::size_t at = p.size() - static_cast<std::size_t>(-format.checksum->at);
    std::uint8_t sum = 0;
    for (std::size_t i = static_cast<std::size_t>(format.checksum->from); i < at; ++i)
      sum = static_cast<std::uint8_t>(sum + p[i]);
    GLOVEBAKE_FUZZ_CHECK(p[at] == sum);
  }
  for (const auto& m : format.match) GLOVEBAKE_FUZZ_CHECK(p[m.byte] == m.value);
}

Packets frame(const SerialPacket& format, std::span<const std::uint8_t> stream, std::size_t piece,
              glovebake::FramingStats& stats) {
  PacketFramer framer(format);
  Packets packets;
  for (std::size_t at = 0; at < stream.size(); at += piece) {
    framer.feed(stream.subspan(at, std::min(piece, stream.size() - at)));
    while (auto p = framer.next()) {
      check_packet(format, *p);
      packets.emplace_back(p->begin(), p->end());
    }
  }
  framer.finish();
  stats = framer.stats();
  return packets;
}

bool same(const glovebake::FramingStats& a, const glovebake::FramingStats& b) {
  return a.packets == b.packets && a.other_packets == b.other_packets &&
         a.bad_checksum == b.bad_checksum && a.bad_framing == b.bad_framing &&
         a.skipped_bytes == b.skipped_bytes;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const SerialPacket& format = profiles()[data[0] % profiles().size()].serial->packet;
  const std::size_t piece = 1 + data[1] % 128;
  const std::span<const std::uint8_t> stream(data + 2, size - 2);
  glovebake::FramingStats whole_stats, piece_stats;
  const Packets whole = frame(format, stream, std::max<std::size_t>(stream.size(), 1), whole_stats);
  const Packets pieces = frame(format, stream, piece, piece_stats);
  GLOVEBAKE_FUZZ_CHECK(whole == pieces);
  GLOVEBAKE_FUZZ_CHECK(same(whole_stats, piece_stats));
  std::size_t bytes = whole_stats.skipped_bytes;
  for (const auto& p : whole) bytes += p.size();
  GLOVEBAKE_FUZZ_CHECK(bytes <= stream.size());
  GLOVEBAKE_FUZZ_CHECK(whole.size() + whole_stats.other_packets == whole_stats.packets);
  return 0;
}
