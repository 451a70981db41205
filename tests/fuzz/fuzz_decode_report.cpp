// libFuzzer target for ReportDecoder (HID input reports -> channel values). The input is a
// profile selector byte (profiles/generic.json, profiles/teensy-flex18.json, or the fixture
// tests/fuzz/fixtures/profiles/mixed.json: big endian, signed, odd widths), then reports, each
// a one-byte length and that many bytes (a short last one is taken as it is). Every report must
// be classified and counted once; a decoded value is raw * scale + offset for a raw value that
// fits the field.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "capture/decode_report.h"
#include "capture/glove_profile.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

using glovebake::GloveProfile;

const std::array<GloveProfile, 3>& profiles() {
  static const std::array<GloveProfile, 3> all = {
      glovebake::read_glove_profile(GLOVEBAKE_PROFILES_DIR "/generic.json"),
      glovebake::read_glove_profile(GLOVEBAKE_PROFILES_DIR "/teensy-flex18.json"),
      glovebake::read_glove_profile(GLOVEBAKE_FUZZ_FIXTURES "/profiles/mixed.json")};
  return all;
}

void check_value(const glovebake::ProfileChannel& channel, double value) {
  const int bits = channel.field.bits;
  const double low = channel.field.is_signed ? -std::ldexp(1.0, bits - 1) : 0.0;
  const double high =
      channel.field.is_signed ? std::ldexp(1.0, bits - 1) - 1 : std::ldexp(1.0, bits) - 1;
  const double raw = (value - channel.offset) / channel.scale;
  GLOVEBAKE_FUZZ_CHECK(std::isfinite(value));
  GLOVEBAKE_FUZZ_CHECK(raw >= low - 1e-3 && raw <= high + 1e-3);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const GloveProfile& profile = profiles()[data[0] % profiles().size()];
  glovebake::ReportDecoder decoder(profile);
  std::vector<double> values(profile.channels.size());
  std::size_t reports = 0, decoded = 0, other = 0, malformed = 0;
  for (std::size_t at = 1; at < size;) {
    const std::size_t length = std::min<std::size_t>(data[at], size - at - 1);
    const std::span<const std::uint8_t> report(data + at + 1, length);
    at += 1 + length;
    ++reports;
    switch (decoder.decode(report, values)) {
      case glovebake::ReportKind::kDecoded:
        ++decoded;
        GLOVEBAKE_FUZZ_CHECK(report.size() >= profile.report_size());
        for (std::size_t c = 0; c < values.size(); ++c) check_value(profile.channels[c], values[c]);
        break;
      case glovebake::ReportKind::kOtherReport:
        ++other;
        GLOVEBAKE_FUZZ_CHECK(profile.report_id &&
                             (report.empty() || report[0] != *profile.report_id));
        break;
      case glovebake::ReportKind::kMalformed:
        ++malformed;
        GLOVEBAKE_FUZZ_CHECK(report.size() < profile.report_size());
        break;
    }
  }
  const glovebake::DecodeStats& stats = decoder.stats();
  GLOVEBAKE_FUZZ_CHECK(stats.decoded == decoded && stats.other_reports == other &&
                       stats.malformed == malformed && decoded + other + malformed == reports);
  GLOVEBAKE_FUZZ_CHECK(stats.out_of_sequence <= decoded);
  return 0;
}
