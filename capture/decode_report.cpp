#include "capture/decode_report.h"

#include <cassert>

namespace glovebake {

std::int64_t extract_field(std::span<const std::uint8_t> report, const ReportField& field) {
  assert(report.size() >= field.end_byte());
  // Bit by bit: a report has tens of fields, and this keeps both bit orders one short loop.
  std::uint64_t raw = 0;
  const int first = field.first_bit();
  for (int i = 0; i < field.bits; ++i) {
    const int k = first + i;
    const std::uint8_t byte = report[static_cast<std::size_t>(k / 8)];
    if (field.big_endian) {
      raw = (raw << 1) | ((byte >> (7 - k % 8)) & 1u);
    } else {
      raw |= static_cast<std::uint64_t>((byte >> (k % 8)) & 1u) << i;
    }
  }
  if (field.is_signed && (raw >> (field.bits - 1)) & 1u) {
    return static_cast<std::int64_t>(raw) - (std::int64_t{1} << field.bits);
  }
  return static_cast<std::int64_t>(raw);
}

ReportDecoder::ReportDecoder(const GloveProfile& profile)
    : profile_(&profile), report_size_(profile.report_size()) {}

ReportKind ReportDecoder::decode(std::span<const std::uint8_t> report, std::span<double> values) {
  assert(values.size() == profile_->channels.size());
  if (profile_->report_id && (report.empty() || report[0] != *profile_->report_id)) {
    ++stats_.other_reports;
    return ReportKind::kOtherReport;
  }
  if (report.size() < report_size_) {
    ++stats_.malformed;
    return ReportKind::kMalformed;
  }
  if (profile_->sequence) {
    const ReportField& field = *profile_->sequence;
    const auto counter = static_cast<std::uint32_t>(extract_field(report, field));
    if (last_sequence_) {
      const std::uint64_t modulus = std::uint64_t{1} << field.bits;
      const std::uint64_t delta = (counter + 2 * modulus - *last_sequence_ - 1) % modulus;
      if (delta >= modulus / 2) {
        ++stats_.out_of_sequence;
      } else {
        stats_.dropped += delta;
        last_sequence_ = counter;
      }
    } else {
      last_sequence_ = counter;
    }
  }
  for (std::size_t c = 0; c < values.size(); ++c) {
    const ProfileChannel& channel = profile_->channels[c];
    values[c] =
        static_cast<double>(extract_field(report, channel.field)) * channel.scale + channel.offset;
  }
  ++stats_.decoded;
  return ReportKind::kDecoded;
}

}  // namespace glovebake
