#include "capture/packet_framer.h"

#include <algorithm>

#include "capture/decode_report.h"

namespace glovebake {

PacketFramer::PacketFramer(const SerialPacket& format) : format_(&format) {}

void PacketFramer::feed(std::span<const std::uint8_t> bytes) {
  if (start_ > 0) {
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  pending_.insert(pending_.end(), bytes.begin(), bytes.end());
}

void PacketFramer::skip(std::size_t bytes) {
  start_ += bytes;
  stats_.skipped_bytes += bytes;
}

// A sync byte inside a rejected packet is usually data, not a packet: its own failure is not
// counted again, so one torn packet is one fault however its bytes happen to look.
void PacketFramer::reject(Fault fault) {
  if (!fault_counted_) ++(fault == Fault::kChecksum ? stats_.bad_checksum : stats_.bad_framing);
  fault_counted_ = true;
  skip(1);
}

bool PacketFramer::check_byte_ok(std::span<const std::uint8_t> packet) const {
  const PacketChecksum& c = *format_->checksum;
  const std::size_t at = packet.size() - static_cast<std::size_t>(-c.at);
  std::uint8_t value = 0;
  for (std::size_t i = static_cast<std::size_t>(c.from); i < at; ++i)
    value = c.kind == ChecksumKind::kSum8 ? static_cast<std::uint8_t>(value + packet[i])
                                          : static_cast<std::uint8_t>(value ^ packet[i]);
  return packet[at] == value;
}

bool PacketFramer::matches(std::span<const std::uint8_t> packet) const {
  return std::all_of(format_->match.begin(), format_->match.end(), [&](const PacketMatch& m) {
    return static_cast<std::size_t>(m.byte) < packet.size() && packet[m.byte] == m.value;
  });
}

std::optional<std::span<const std::uint8_t>> PacketFramer::next() {
  const std::vector<std::uint8_t>& sync = format_->sync;
  for (;;) {
    const auto begin = pending_.begin() + static_cast<std::ptrdiff_t>(start_);
    const auto found = std::search(begin, pending_.end(), sync.begin(), sync.end());
    if (found == pending_.end()) {
      // Keep what could be the start of a sync split across reads.
      const std::size_t keep = std::min(available(), sync.size() - 1);
      skip(available() - keep);
      return std::nullopt;
    }
    skip(static_cast<std::size_t>(found - begin));
    const std::span<const std::uint8_t> rest(pending_.data() + start_, available());

    std::size_t size = 0;
    if (format_->size) {
      size = static_cast<std::size_t>(*format_->size);
    } else {
      const PacketLength& length = *format_->length;
      if (rest.size() < length.field.end_byte()) return std::nullopt;
      const long long value = extract_field(rest, length.field) + length.add;
      if (value < format_->min_size() || value > format_->max_size()) {
        reject(Fault::kFraming);
        continue;
      }
      size = static_cast<std::size_t>(value);
    }
    if (rest.size() < size) return std::nullopt;
    const auto packet = rest.first(size);
    const auto& end = format_->end;
    if (!std::equal(end.begin(), end.end(),
                    packet.end() - static_cast<std::ptrdiff_t>(end.size()))) {
      reject(Fault::kFraming);
      continue;
    }
    if (format_->checksum && !check_byte_ok(packet)) {
      reject(Fault::kChecksum);
      continue;
    }
    start_ += size;
    fault_counted_ = false;
    ++stats_.packets;
    if (!matches(packet)) {
      ++stats_.other_packets;
      continue;
    }
    return packet;
  }
}

void PacketFramer::finish() {
  if (available() == 0) return;
  const auto& sync = format_->sync;
  const bool starts_packet =
      available() >= sync.size() &&
      std::equal(sync.begin(), sync.end(), pending_.begin() + static_cast<std::ptrdiff_t>(start_));
  if (starts_packet && !fault_counted_) ++stats_.bad_framing;
  skip(available());
}

}  // namespace glovebake
