#pragma once
// Records as capture reads them (a HID report each, or a serial glove's bytes as one read
// returned them) -> channel values, with the counts of what came through. The take CSV
// (TakeEncoder) and the live preview decode through this, each with its own state.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "capture/decode_report.h"
#include "capture/glove_profile.h"
#include "capture/packet_framer.h"

namespace glovebake {

struct ChannelRange {
  double min = std::numeric_limits<double>::quiet_NaN();  // NaN until a report is decoded
  double max = std::numeric_limits<double>::quiet_NaN();
};

struct TakeStats {
  std::size_t reports = 0;  // every HID report received, or every serial packet framed
  DecodeStats decode;
  FramingStats framing;              // serial gloves only
  std::vector<ChannelRange> ranges;  // per profile channel, over decoded reports
};

class RecordDecoder {
 public:
  explicit RecordDecoder(const GloveProfile& profile);

  /// Calls `on_values(values)` (one per profile channel, valid during the call) for each
  /// glove-data report or packet in `record`, in order. Returns how many there were.
  template <typename F>
  std::size_t decode(std::span<const std::uint8_t> record, F&& on_values);
  /// At the end of the take: counts a serial packet that never completed.
  void finish();

  const TakeStats& stats() const { return stats_; }

 private:
  bool decode_report(std::span<const std::uint8_t> report);

  ReportDecoder decoder_;
  std::optional<PacketFramer> framer_;
  std::vector<double> values_;
  TakeStats stats_;
};

// --- implementation

template <typename F>
std::size_t RecordDecoder::decode(std::span<const std::uint8_t> record, F&& on_values) {
  const std::span<const double> values(values_);
  if (!framer_) {
    ++stats_.reports;
    if (!decode_report(record)) return 0;
    on_values(values);
    return 1;
  }
  framer_->feed(record);
  std::size_t decoded = 0;
  while (auto packet = framer_->next()) {
    if (!decode_report(*packet)) continue;
    on_values(values);
    ++decoded;
  }
  stats_.framing = framer_->stats();
  stats_.reports = stats_.framing.packets;
  return decoded;
}

}  // namespace glovebake
