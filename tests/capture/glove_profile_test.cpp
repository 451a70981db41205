#include "capture/glove_profile.h"

#include <gtest/gtest.h>

#include "core/errors.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using testing::TempDir;

const std::string kSourceProfiles = std::string(GLOVEBAKE_SOURCE_DIR) + "/profiles";

std::string profile_json(const std::string& channels, const std::string& extra = "") {
  return R"({"format": "glovebake-glove-profile/1", "name": "t", )" + extra + R"("channels": [)" +
         channels + "]}";
}

TEST(ReadGloveProfile, ReadsEveryKey) {
  TempDir dir;
  const auto path = dir.write(
      "p.json",
      profile_json(
          R"({"name": "a", "byte": 2, "bits": 12, "bit": 4, "signed": true, "endian": "big", "scale": 0.5, "offset": 3},
         {"name": "b", "byte": 5})",
          R"("device": {"vendor_id": "0x16C0", "product_id": "0486", "interface": 1}, "report_id": 3,
         "sequence": {"byte": 1, "bits": 8}, "defaults": {"bits": 16, "endian": "little", "scale": 2}, )"));
  const GloveProfile p = read_glove_profile(path);
  EXPECT_EQ(p.name, "t");
  ASSERT_TRUE(p.device);
  EXPECT_EQ(p.device->vendor_id, 0x16c0);
  EXPECT_EQ(p.device->product_id, 0x0486);
  EXPECT_EQ(p.device->interface_number, 1);
  EXPECT_EQ(p.report_id, 3);
  ASSERT_TRUE(p.sequence);
  EXPECT_EQ(p.sequence->byte, 1);
  ASSERT_EQ(p.channels.size(), 2u);
  const auto& a = p.channels[0];
  EXPECT_EQ(a.field.byte, 2);
  EXPECT_EQ(a.field.bit, 4);
  EXPECT_EQ(a.field.bits, 12);
  EXPECT_TRUE(a.field.is_signed);
  EXPECT_TRUE(a.field.big_endian);
  EXPECT_EQ(a.scale, 0.5);
  EXPECT_EQ(a.offset, 3);
  const auto& b = p.channels[1];  // from the defaults
  EXPECT_EQ(b.field.bits, 16);
  EXPECT_FALSE(b.field.big_endian);
  EXPECT_FALSE(b.field.is_signed);
  EXPECT_EQ(b.scale, 2);
  EXPECT_EQ(p.report_size(), 7u);
  EXPECT_EQ(p.channel_names(), (std::vector<std::string>{"a", "b"}));
}

// A profile that must be refused: its text, the JSON pointer the error names, and what it says.
struct BadProfile {
  std::string json;
  std::string pointer;
  std::string what;
};

void expect_profile_errors(const std::vector<BadProfile>& cases) {
  TempDir dir;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto path = dir.write("bad" + std::to_string(i) + ".json", cases[i].json);
    SCOPED_TRACE(cases[i].json);
    // Named strings: the macro keeps only their c_str() pointers.
    const std::string file = path.string();
    const std::string pointer = ":" + cases[i].pointer + ":";
    EXPECT_INPUT_ERROR(read_glove_profile(path), file.c_str(), pointer.c_str(),
                       cases[i].what.c_str());
  }
}

TEST(ReadGloveProfile, ErrorsNameFileAndPointer) {
  const std::vector<BadProfile> cases = {
      {profile_json(R"({"name": "a", "byte": 1, "bitz": 8})"), "/channels/0/bitz", "unknown key"},
      {profile_json(R"({"name": "a", "byte": 1, "bits": 8}, {"name": "b", "byte": 2, "bits": 33})"),
       "/channels/1/bits", "out of range"},
      {profile_json(R"({"name": "a", "byte": 1})"), "/channels/0", "missing \"bits\""},
      {profile_json(R"({"name": "a", "byte": 1.5, "bits": 8})"), "/channels/0/byte",
       "whole number"},
      {profile_json(R"({"name": "a", "byte": 1, "bits": 8, "bit": 8})"), "/channels/0/bit",
       "out of range"},
      {profile_json(R"({"name": "a", "byte": 1, "bits": 8, "endian": "middle"})"),
       "/channels/0/endian", "little"},
      {profile_json(R"({"name": "a", "byte": 1, "bits": 8, "scale": 0})"), "/channels/0/scale",
       "not 0"},
      {profile_json(R"({"name": "a", "byte": 1, "bits": 8}, {"name": "a", "byte": 2, "bits": 8})"),
       "/channels/1/name", "twice"},
      {profile_json(R"({"name": "time", "byte": 1, "bits": 8})"), "/channels/0/name",
       "column name"},
      {profile_json(R"({"name": "a,b", "byte": 1, "bits": 8})"), "/channels/0/name", "column name"},
      {profile_json(R"({"name": "a", "byte": 1, "bits": 16}, {"name": "b", "byte": 2, "bits": 8})"),
       "/channels/1", "overlaps channel \"a\""},
      {profile_json(
           R"({"name": "a", "byte": 1, "bits": 4}, {"name": "b", "byte": 1, "bit": 3, "bits": 2})"),
       "/channels/1", "overlaps"},
      {profile_json(R"({"name": "a", "byte": 0, "bits": 8})", R"("report_id": 1, )"),
       "/channels/0/byte", "report id"},
      {profile_json(R"({"name": "a", "byte": 1, "bits": 8})",
                    R"("sequence": {"byte": 1, "bits": 8}, )"),
       "/channels/0", "sequence"},
      {profile_json(R"({"name": "a", "byte": 4095, "bits": 16})"), "/channels/0",
       "largest HID report or serial packet"},
      {profile_json(R"({"name": "a", "byte": 1, "bits": 8})", R"("report_id": 0, )"), "/report_id",
       "out of range"},
      {profile_json(R"({"name": "a", "byte": 1, "bits": 8})",
                    R"("device": {"vendor_id": 5824, "product_id": "1"}, )"),
       "/device/vendor_id", "hexadecimal"},
      {profile_json(""), "/channels", "at least one channel"},
      {R"({"format": "glovebake-hand/1"})", "/format",
       "expected \"glovebake-glove-profile/1\" or \"glovebake-glove-profile/2\""},
  };
  expect_profile_errors(cases);
}

TEST(ReadGloveProfile, InvalidJsonNamesTheByte) {
  TempDir dir;
  const auto path = dir.write("broken.json", R"({"format": )");
  EXPECT_INPUT_ERROR(read_glove_profile(path), "broken.json:byte ", "invalid JSON");
}

// Fuzz finding (fuzz_read_model; JsonReader is shared): a number beyond double was an
// nlohmann out_of_range, not an InputError.
TEST(ReadGloveProfile, NumberOverflowIsAnInputError) {
  TempDir dir;
  const auto path = dir.write("big.json", profile_json(R"({"name": "a", "byte": 1e999})"));
  EXPECT_INPUT_ERROR(read_glove_profile(path), "big.json:byte ", "number overflow");
}

std::string serial_json(const std::string& packet, const std::string& channels,
                        const std::string& transport_extra = "", const std::string& extra = "") {
  return R"({"format": "glovebake-glove-profile/2", "name": "s", )" + extra +
         R"("transport": {"type": "serial", "baud": 115200, )" + transport_extra + R"("packet": )" +
         packet + R"(}, "channels": [)" + channels + "]}";
}

TEST(ReadGloveProfile, SerialTransportReadsEveryKey) {
  TempDir dir;
  const auto path = dir.write(
      "s.json",
      serial_json(
          R"({"sync": "aa 55", "length": {"byte": 2, "bits": 8, "add": 4}, "end": "0d0a",
              "checksum": {"type": "xor8", "from": 2, "at": -3}, "match": [{"byte": 3, "value": 7}]})",
          R"({"name": "a", "byte": 4, "bits": 16, "endian": "big"})",
          R"("framing": "7E2", "start": ["01 02", "03"], "stop": ["ff"], "command_gap_ms": 5, )"));
  const GloveProfile p = read_glove_profile(path);
  EXPECT_EQ(p.transport, Transport::kSerial);
  ASSERT_TRUE(p.serial);
  const SerialSettings& s = *p.serial;
  EXPECT_EQ(s.baud, 115200);
  EXPECT_EQ(s.data_bits, 7);
  EXPECT_EQ(s.parity, Parity::kEven);
  EXPECT_EQ(s.stop_bits, 2);
  EXPECT_EQ(s.line_settings(), "115200 7E2");
  EXPECT_EQ(s.start_commands, (std::vector<std::vector<std::uint8_t>>{{1, 2}, {3}}));
  EXPECT_EQ(s.stop_commands, (std::vector<std::vector<std::uint8_t>>{{0xff}}));
  EXPECT_EQ(s.command_gap_ms, 5);
  EXPECT_EQ(s.packet.sync, (std::vector<std::uint8_t>{0xaa, 0x55}));
  ASSERT_TRUE(s.packet.length);
  EXPECT_EQ(s.packet.length->field.byte, 2);
  EXPECT_EQ(s.packet.length->add, 4);
  EXPECT_EQ(s.packet.end, (std::vector<std::uint8_t>{0x0d, 0x0a}));
  ASSERT_TRUE(s.packet.checksum);
  EXPECT_EQ(s.packet.checksum->kind, ChecksumKind::kXor8);
  EXPECT_EQ(s.packet.checksum->from, 2);
  EXPECT_EQ(s.packet.checksum->at, -3);
  ASSERT_EQ(s.packet.match.size(), 1u);
  EXPECT_EQ(s.packet.match[0].value, 7);
  EXPECT_EQ(s.packet.min_size(), 5);  // sync 2 + end 2 + check 1
  EXPECT_EQ(s.packet.max_size(), 259);
}

TEST(ReadGloveProfile, Version2HidIsVersion1WithATransport) {
  TempDir dir;
  const auto path = dir.write(
      "h.json",
      R"({"format": "glovebake-glove-profile/2", "name": "h", "transport": {"type": "hid"},
                   "report_id": 1, "channels": [{"name": "a", "byte": 1, "bits": 8}]})");
  const GloveProfile p = read_glove_profile(path);
  EXPECT_EQ(p.transport, Transport::kHid);
  EXPECT_FALSE(p.serial);
  EXPECT_EQ(p.report_id, 1);
}

TEST(ReadGloveProfile, SerialErrorsNameFileAndPointer) {
  const std::string a = R"({"name": "a", "byte": 2, "bits": 8})";
  const std::string fixed = R"({"sync": "53", "size": 20, "end": "00"})";
  const std::vector<BadProfile> cases = {
      {R"({"format": "glovebake-glove-profile/2", "name": "s", "channels": [)" + a + "]}", "/",
       "missing \"transport\""},
      {R"({"format": "glovebake-glove-profile/1", "name": "s", "transport": {"type": "hid"},
          "channels": [)" +
           a + "]}",
       "/transport", "unknown key"},
      {R"({"format": "glovebake-glove-profile/2", "name": "s", "transport": {"type": "usb"},
          "channels": [)" +
           a + "]}",
       "/transport/type", "\"hid\" or \"serial\""},
      {R"({"format": "glovebake-glove-profile/2", "name": "s", "transport": {"type": "serial",
          "baud": 12345, "packet": {"sync": "53", "size": 20}}, "channels": [)" +
           a + "]}",
       "/transport/baud", "not a standard serial speed"},
      {serial_json(fixed, a, R"("framing": "9N1", )"), "/transport/framing", "\"8N1\""},
      {serial_json(R"({"sync": "5g", "size": 20})", a), "/transport/packet/sync",
       "not hexadecimal"},
      {serial_json(R"({"sync": "", "size": 20})", a), "/transport/packet/sync", "at least one"},
      {serial_json(R"({"sync": "535", "size": 20})", a), "/transport/packet/sync", "odd number"},
      {serial_json(R"({"sync": "53"})", a), "/transport/packet", "\"size\" or a \"length\""},
      {serial_json(R"({"sync": "53", "size": 20, "length": {"byte": 1, "bits": 8}})", a),
       "/transport/packet", "one of them"},
      {serial_json(
           R"({"sync": "53", "size": 20, "end": "00", "checksum": {"type": "sum8", "at": -1}})", a),
       "/transport/packet/checksum/at", "end bytes"},
      {serial_json(R"({"sync": "53", "size": 20, "checksum": {"type": "crc16", "at": -1}})", a),
       "/transport/packet/checksum/type", "sum8"},
      {serial_json(R"({"sync": "53", "length": {"byte": 0, "bits": 8}})", a),
       "/transport/packet/length/byte", "sync"},
      {serial_json(R"({"sync": "53", "size": 2, "end": "00 00"})", a), "/transport/packet",
       "no packet size"},
      {serial_json(R"({"sync": "53", "size": 20, "match": [{"byte": 1, "value": 256}]})", a),
       "/transport/packet/match/0/value", "out of range"},
      {serial_json(fixed, R"({"name": "a", "byte": 0, "bits": 8})"), "/channels/0", "sync bytes"},
      {serial_json(fixed, R"({"name": "a", "byte": 19, "bits": 8})"), "/channels/0", "end bytes"},
      {serial_json(fixed, R"({"name": "a", "byte": 19, "bits": 16})"), "/channels/0",
       "past the packet's 20 bytes"},
      {serial_json(fixed, a, "", R"("device": {"vendor_id": "1", "product_id": "2"}, )"), "/device",
       "--serial"},
      {serial_json(fixed, a, "", R"("report_id": 1, )"), "/report_id", "match"},
      {serial_json(fixed, a, R"("start": ["zz"], )"), "/transport/start/0", "not hexadecimal"},
  };
  expect_profile_errors(cases);
}

TEST(ReadGloveProfile, ShippedSerialProfilesSayTheyAreUnverified) {
  for (const char* name : {"vmg30", "vmg30-raw", "cyberglove-18"}) {
    SCOPED_TRACE(name);
    const std::vector<std::filesystem::path> dirs = {kSourceProfiles};
    const GloveProfile p = read_glove_profile(find_glove_profile(name, dirs));
    EXPECT_EQ(p.transport, Transport::kSerial);
    EXPECT_NE(p.name.find("not verified on hardware"), std::string::npos);
    EXPECT_GE(p.channels.size(), 16u);
  }
}

TEST(ReadGloveProfile, ShippedProfilesReadAndFitTheSampleGlove) {
  for (const char* name : {"generic", "teensy-flex18"}) {
    SCOPED_TRACE(name);
    const std::vector<std::filesystem::path> dirs = {kSourceProfiles};
    const GloveProfile p = read_glove_profile(find_glove_profile(name, dirs));
    EXPECT_EQ(p.channels.size(), 18u);
    EXPECT_TRUE(p.sequence.has_value());
  }
}

TEST(FindGloveProfile, BareNamesSearchTheFoldersInOrder) {
  TempDir dir;
  dir.write("first/x.json", "{}");
  dir.write("second/x.json", "{}");
  dir.write("second/y.json", "{}");
  const std::vector<std::filesystem::path> dirs = {dir / "first", dir / "second"};
  EXPECT_EQ(find_glove_profile("x", dirs), dir / "first/x.json");
  EXPECT_EQ(find_glove_profile("y", dirs), dir / "second/y.json");
  // Paths are taken as they are, found or not (read_glove_profile then names a missing file).
  EXPECT_EQ(find_glove_profile("some/where.json", dirs), std::filesystem::path("some/where.json"));
  const std::string second = (dir / "second").string();
  EXPECT_INPUT_ERROR(find_glove_profile("z", dirs), "z:", "no such profile", second.c_str());
}

}  // namespace
}  // namespace glovebake
