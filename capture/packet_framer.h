#pragma once
// Finds a serial glove's packets in its byte stream (framing from the profile): sync bytes, a
// fixed size or a length field, end bytes, a check byte. After a bad packet it searches again
// from the byte after that packet's sync, so a torn packet costs only itself.
// Counting: the bytes between two good packets are one fault at most, however many sync bytes
// (often just data) in them fail to start a packet; bytes without a sync are only skipped.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "capture/glove_profile.h"

namespace glovebake {

struct FramingStats {
  std::size_t packets = 0;        // well-framed, with a good check byte
  std::size_t other_packets = 0;  // of those, not what the profile's `match` selects
  std::size_t bad_checksum = 0;   // framed, but the check byte is wrong
  std::size_t bad_framing = 0;    // a length out of range, wrong end bytes, or cut off at the end
                                  // (a torn packet)
  std::size_t skipped_bytes = 0;  // bytes in no good packet
};

class PacketFramer {
 public:
  explicit PacketFramer(const SerialPacket& format);

  /// Appends bytes as they arrived. Invalidates the span `next` returned last.
  void feed(std::span<const std::uint8_t> bytes);
  /// The next good packet that matches, or nullopt when more bytes are needed. The span stays
  /// valid until the next call of feed.
  std::optional<std::span<const std::uint8_t>> next();
  /// At the end of the stream: what is left is a packet that never completed, or noise.
  void finish();

  const FramingStats& stats() const { return stats_; }

 private:
  enum class Fault { kChecksum, kFraming };
  std::size_t available() const { return pending_.size() - start_; }
  void skip(std::size_t bytes);
  void reject(Fault fault);
  bool check_byte_ok(std::span<const std::uint8_t> packet) const;
  bool matches(std::span<const std::uint8_t> packet) const;

  const SerialPacket* format_;
  std::vector<std::uint8_t> pending_;
  std::size_t start_ = 0;       // first byte of pending_ not yet used
  bool fault_counted_ = false;  // since the last good packet
  FramingStats stats_;
};

}  // namespace glovebake
