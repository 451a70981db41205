#include "capture/decode_report.h"

#include <gtest/gtest.h>

#include <vector>

namespace glovebake {
namespace {

// Known answers, worked out by hand and checked against Python's int.from_bytes.
const std::vector<std::uint8_t> kReport = {0x01, 0x34, 0x12, 0xF0, 0xFF, 0xAB,
                                           0xCD, 0x80, 0x00, 0x00, 0x00};

std::int64_t field(int byte, int bit, int bits, bool is_signed, bool big_endian) {
  ReportField f;
  f.byte = byte;
  f.bit = bit;
  f.bits = bits;
  f.is_signed = is_signed;
  f.big_endian = big_endian;
  return extract_field(kReport, f);
}

TEST(ExtractField, EightBit) {
  EXPECT_EQ(field(1, 0, 8, false, false), 0x34);
  EXPECT_EQ(field(1, 0, 8, false, true), 0x34);
  EXPECT_EQ(field(3, 0, 8, false, false), 0xF0);
  EXPECT_EQ(field(3, 0, 8, true, false), -16);
}

TEST(ExtractField, SixteenBit) {
  EXPECT_EQ(field(1, 0, 16, false, false), 0x1234);
  EXPECT_EQ(field(1, 0, 16, false, true), 0x3412);
  EXPECT_EQ(field(3, 0, 16, true, false), -16);   // 0xFFF0
  EXPECT_EQ(field(3, 0, 16, true, true), -3841);  // 0xF0FF
  EXPECT_EQ(field(3, 0, 16, false, true), 0xF0FF);
}

TEST(ExtractField, ThirtyTwoBit) {
  EXPECT_EQ(field(1, 0, 32, false, false), 4293923380LL);  // 0xFFF01234
  EXPECT_EQ(field(1, 0, 32, true, false), -1043916);
  EXPECT_EQ(field(5, 0, 32, false, true), 2882371584LL);  // 0xABCD8000
  EXPECT_EQ(field(5, 0, 32, true, true), -1412595712);
}

TEST(ExtractField, TwelveBitPacked) {
  // Little endian: the HID bit order, low bits first.
  EXPECT_EQ(field(1, 0, 12, false, false), 0x234);
  EXPECT_EQ(field(2, 4, 12, false, false), 0xF01);
  EXPECT_EQ(field(2, 4, 12, true, false), -255);
  // Big endian: high bits first, bit 0 is the byte's most significant bit.
  EXPECT_EQ(field(5, 0, 12, false, true), 0xABC);
  EXPECT_EQ(field(6, 4, 12, false, true), 0xD80);
  EXPECT_EQ(field(6, 4, 12, true, true), -640);
}

TEST(ExtractField, OddWidthsAndOffsets) {
  EXPECT_EQ(field(1, 3, 3, false, false), 6);              // 0x34 = 0b0011'0100, bits 3..5
  EXPECT_EQ(field(1, 1, 3, false, true), 3);               // MSB-first bits 1..3 of 0b0011'0100
  EXPECT_EQ(field(1, 4, 32, false, false), 3221160227LL);  // 32 bits spanning five bytes
  EXPECT_EQ(field(7, 0, 1, true, true), -1);               // a set 1-bit signed field
  EXPECT_EQ(field(7, 1, 1, false, true), 0);
}

TEST(ReportField, EndByte) {
  ReportField f;
  f.byte = 2;
  f.bit = 4;
  f.bits = 12;
  EXPECT_EQ(f.end_byte(), 4u);
  f.bits = 13;
  EXPECT_EQ(f.end_byte(), 5u);
}

GloveProfile two_channel_profile() {
  GloveProfile profile;
  profile.report_id = 7;
  ReportField sequence;
  sequence.byte = 1;
  sequence.bits = 8;
  profile.sequence = sequence;
  ProfileChannel a;
  a.name = "a";
  a.field.byte = 2;
  a.field.bits = 16;
  a.scale = 0.5;
  a.offset = -10;
  ProfileChannel b;
  b.name = "b";
  b.field.byte = 4;
  b.field.bits = 8;
  b.field.is_signed = true;
  profile.channels = {a, b};
  return profile;
}

TEST(ReportDecoder, ScaleOffsetAndReportId) {
  const GloveProfile profile = two_channel_profile();
  ASSERT_EQ(profile.report_size(), 5u);
  ReportDecoder decoder(profile);
  std::vector<double> values(2);
  const std::vector<std::uint8_t> report = {7, 0, 0x34, 0x12, 0xFE};
  ASSERT_EQ(decoder.decode(report, values), ReportKind::kDecoded);
  EXPECT_EQ(values[0], 0x1234 * 0.5 - 10);
  EXPECT_EQ(values[1], -2);
  EXPECT_EQ(decoder.decode(std::vector<std::uint8_t>{8, 1, 0, 0, 0}, values),
            ReportKind::kOtherReport);
  EXPECT_EQ(decoder.decode(std::vector<std::uint8_t>{}, values), ReportKind::kOtherReport);
  EXPECT_EQ(decoder.decode(std::vector<std::uint8_t>{7, 1, 0, 0}, values), ReportKind::kMalformed);
  EXPECT_EQ(values[0], 0x1234 * 0.5 - 10) << "a malformed report leaves the values alone";
  EXPECT_EQ(decoder.stats().decoded, 1u);
  EXPECT_EQ(decoder.stats().other_reports, 2u);
  EXPECT_EQ(decoder.stats().malformed, 1u);
}

DecodeStats run_counters(std::vector<std::uint32_t> counters, int bits, int bit = 0) {
  GloveProfile profile;
  ReportField sequence;
  sequence.byte = 0;
  sequence.bit = bit;
  sequence.bits = bits;
  profile.sequence = sequence;
  ProfileChannel c;
  c.name = "c";
  c.field.byte = 4;
  profile.channels = {c};
  ReportDecoder decoder(profile);
  std::vector<double> values(1);
  for (std::uint32_t counter : counters) {
    const std::uint64_t shifted = static_cast<std::uint64_t>(counter) << bit;
    std::vector<std::uint8_t> report(5);
    for (int i = 0; i < 4; ++i) report[i] = static_cast<std::uint8_t>(shifted >> (8 * i));
    EXPECT_EQ(decoder.decode(report, values), ReportKind::kDecoded);
  }
  return decoder.stats();
}

TEST(ReportDecoder, SequenceCounterWraps) {
  auto s = run_counters({253, 254, 255, 0, 1, 2}, 8);
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_EQ(s.out_of_sequence, 0u);
  s = run_counters({65534, 65535, 0, 1}, 16);
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_EQ(s.out_of_sequence, 0u);
  // A 4-bit counter in the upper half of byte 0: 14, 15, 0 wraps; 0 -> 3 drops two.
  s = run_counters({14, 15, 0, 3}, 4, 4);
  EXPECT_EQ(s.dropped, 2u);
  EXPECT_EQ(s.out_of_sequence, 0u);
}

TEST(ReportDecoder, SequenceCounterDropsAcrossTheWrap) {
  const auto s = run_counters({254, 1}, 8);  // 255 and 0 missing
  EXPECT_EQ(s.dropped, 2u);
  EXPECT_EQ(s.out_of_sequence, 0u);
}

TEST(ReportDecoder, RepeatsAndLateReportsAreOutOfSequence) {
  // 5, 5 (repeat), 7 (6 dropped), 6 (late), 8 (in order after 7: the late one is not the base)
  const auto s = run_counters({5, 5, 7, 6, 8}, 8);
  EXPECT_EQ(s.out_of_sequence, 2u);
  EXPECT_EQ(s.dropped, 1u);
  EXPECT_EQ(s.decoded, 5u);
}

}  // namespace
}  // namespace glovebake
