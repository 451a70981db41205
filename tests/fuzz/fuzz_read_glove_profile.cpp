// libFuzzer target for read_glove_profile: any profile JSON must give channels whose fields fit
// a HID report (kMaxReportBytes) with unique names, or throw InputError. A profile that reads
// then decodes a report of its report_size() (the input's bytes, repeated), in which every
// field must fit.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "capture/decode_report.h"
#include "capture/glove_profile.h"
#include "core/errors.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

void check_field(const glovebake::ReportField& f, std::size_t report_size) {
  GLOVEBAKE_FUZZ_CHECK(f.byte >= 0 && f.bit >= 0 && f.bit <= 7 && f.bits >= 1 && f.bits <= 32);
  GLOVEBAKE_FUZZ_CHECK(f.end_byte() <= report_size);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const glovebake::fuzz::Scratch scratch("read_glove_profile");
  const auto path = scratch.write("profile.json", data, size);
  try {
    const glovebake::GloveProfile profile = glovebake::read_glove_profile(path);
    const std::size_t report_size = profile.report_size();
    GLOVEBAKE_FUZZ_CHECK(!profile.channels.empty());
    GLOVEBAKE_FUZZ_CHECK(report_size <= std::size_t(glovebake::kMaxReportBytes));
    std::set<std::string> names;
    for (const auto& channel : profile.channels) {
      GLOVEBAKE_FUZZ_CHECK(names.insert(channel.name).second);
      GLOVEBAKE_FUZZ_CHECK(std::isfinite(channel.scale) && channel.scale != 0.0);
      GLOVEBAKE_FUZZ_CHECK(std::isfinite(channel.offset));
      check_field(channel.field, report_size);
    }
    if (profile.sequence) check_field(*profile.sequence, report_size);

    std::vector<std::uint8_t> report(report_size);
    for (std::size_t i = 0; i < report.size() && size > 0; ++i) report[i] = data[i % size];
    if (profile.report_id && !report.empty()) report[0] = *profile.report_id;
    std::vector<double> values(profile.channels.size());
    glovebake::ReportDecoder decoder(profile);
    GLOVEBAKE_FUZZ_CHECK(decoder.decode(report, values) == glovebake::ReportKind::kDecoded);
    for (double v : values) GLOVEBAKE_FUZZ_CHECK(std::isfinite(v));
  } catch (const glovebake::InputError& error) {
    glovebake::fuzz::refused(error);
  }
  return 0;
}
