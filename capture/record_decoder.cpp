#include "capture/record_decoder.h"

namespace glovebake {

RecordDecoder::RecordDecoder(const GloveProfile& profile)
    : decoder_(profile), values_(profile.channels.size()) {
  if (profile.serial) framer_.emplace(profile.serial->packet);
  stats_.ranges.resize(profile.channels.size());
}

void RecordDecoder::finish() {
  if (!framer_) return;
  framer_->finish();
  stats_.framing = framer_->stats();
}

bool RecordDecoder::decode_report(std::span<const std::uint8_t> report) {
  const ReportKind kind = decoder_.decode(report, values_);
  stats_.decode = decoder_.stats();
  if (kind != ReportKind::kDecoded) return false;
  for (std::size_t c = 0; c < values_.size(); ++c) {
    const double v = values_[c];
    ChannelRange& range = stats_.ranges[c];
    if (!(range.min <= v)) range.min = v;  // also replaces the initial NaN
    if (!(range.max >= v)) range.max = v;
  }
  return true;
}

}  // namespace glovebake
