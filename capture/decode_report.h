#pragma once
// Decoding one HID input report into glove channel values, as a profile describes it.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "capture/glove_profile.h"

namespace glovebake {

/// The field's integer value, sign-extended when `field.is_signed`.
/// Precondition: report.size() >= field.end_byte().
std::int64_t extract_field(std::span<const std::uint8_t> report, const ReportField& field);

enum class ReportKind {
  kDecoded,      // values were filled
  kOtherReport,  // another report id than the profile's: not glove data, skipped
  kMalformed,    // shorter than the profile needs: counted, skipped
};

struct DecodeStats {
  std::size_t decoded = 0;
  std::size_t other_reports = 0;
  std::size_t malformed = 0;
  std::size_t dropped = 0;          // reports missing by the sequence counter
  std::size_t out_of_sequence = 0;  // repeated or late counter values
};

/// Keeps the sequence-counter state between reports; one decoder per take.
/// Counter rule: delta = (counter - previous - 1) mod 2^bits; 0 is in order, below half the
/// range means `delta` reports were dropped, otherwise the report is out of sequence (a
/// repeat or a late one) and the previous counter is kept.
class ReportDecoder {
 public:
  explicit ReportDecoder(const GloveProfile& profile);

  /// One value per profile channel into `values` (size == channels.size()).
  ReportKind decode(std::span<const std::uint8_t> report, std::span<double> values);

  const DecodeStats& stats() const { return stats_; }

 private:
  const GloveProfile* profile_;
  std::size_t report_size_;
  std::optional<std::uint32_t> last_sequence_;
  DecodeStats stats_;
};

}  // namespace glovebake
