#include "capture/hid_log.h"

#include <gtest/gtest.h>

#include "core/errors.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using testing::TempDir;

HidLogHeader sample_header() {
  HidLogHeader header;
  header.device.vendor_id = 0x16c0;
  header.device.product_id = 0x0486;
  header.device.manufacturer = "Maker\nwith newline";
  header.device.product = "Glöve";
  header.device.serial = "S1";
  header.device.usage_page = 0xffab;
  header.device.usage = 0x0200;
  header.device.interface_number = 2;
  header.device.path = "/dev/hidraw7";
  header.profile = "generic";
  header.started_utc = "2024-01-02T03:04:05Z";
  return header;
}

const std::vector<std::vector<std::uint8_t>> kReports = {
    {1, 2, 3}, {}, {0xFF}, std::vector<std::uint8_t>(300, 0xA5)};
const std::vector<std::uint64_t> kTimes = {0, 5, 5, 123456789012ULL};

std::string sample_log() {
  std::string log = encode_hid_log_header(sample_header());
  for (std::size_t i = 0; i < kReports.size(); ++i)
    append_hid_log_record(log, kTimes[i], kReports[i]);
  return log;
}

TEST(Crc32, KnownAnswer) {
  const std::string text = "123456789";
  EXPECT_EQ(crc32({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}), 0xCBF43926u);
}

TEST(HidLog, RoundTrip) {
  TempDir dir;
  const auto path = dir.write("t.hidlog", sample_log());
  const HidLog log = read_hid_log(path);
  const HidDeviceInfo& d = log.header.device;
  EXPECT_EQ(d.vendor_id, 0x16c0);
  EXPECT_EQ(d.product_id, 0x0486);
  EXPECT_EQ(d.manufacturer, "Maker with newline");  // one line per header key
  EXPECT_EQ(d.product, "Glöve");
  EXPECT_EQ(d.serial, "S1");
  EXPECT_EQ(d.usage_page, 0xffab);
  EXPECT_EQ(d.usage, 0x0200);
  EXPECT_EQ(d.interface_number, 2);
  EXPECT_EQ(d.path, "/dev/hidraw7");
  EXPECT_EQ(log.header.profile, "generic");
  EXPECT_EQ(log.header.started_utc, "2024-01-02T03:04:05Z");
  ASSERT_EQ(log.records.size(), kReports.size());
  for (std::size_t i = 0; i < kReports.size(); ++i) {
    EXPECT_EQ(log.records[i].time_ns, kTimes[i]);
    EXPECT_EQ(log.records[i].bytes, kReports[i]);
  }
  EXPECT_EQ(log.torn_tail_bytes, 0u);
  EXPECT_EQ(log.valid_bytes, sample_log().size());
}

TEST(HidLog, EveryTruncationKeepsTheWholeRecordsBeforeIt) {
  TempDir dir;
  const std::string full = sample_log();
  const std::size_t header_size = encode_hid_log_header(sample_header()).size();
  std::vector<std::size_t> record_ends = {header_size};
  for (const auto& r : kReports)
    record_ends.push_back(record_ends.back() + kHidLogRecordOverhead + r.size());
  ASSERT_EQ(record_ends.back(), full.size());
  for (std::size_t size = header_size; size <= full.size(); ++size) {
    const auto path = dir.write("cut.hidlog", full.substr(0, size));
    const HidLog log = read_hid_log(path);
    std::size_t whole = 0;
    while (whole + 1 < record_ends.size() && record_ends[whole + 1] <= size) ++whole;
    ASSERT_EQ(log.records.size(), whole) << "size " << size;
    EXPECT_EQ(log.valid_bytes, record_ends[whole]);
    EXPECT_EQ(log.torn_tail_bytes, size - record_ends[whole]);
  }
}

TEST(HidLog, ZeroFilledTailIsTorn) {
  // What a power loss can leave: the file grew but the last blocks were never written.
  TempDir dir;
  const auto path = dir.write("z.hidlog", sample_log() + std::string(4096, '\0'));
  const HidLog log = read_hid_log(path);
  EXPECT_EQ(log.records.size(), kReports.size());
  EXPECT_EQ(log.torn_tail_bytes, 4096u);
}

TEST(HidLog, CorruptLastRecordIsTorn) {
  TempDir dir;
  std::string log = sample_log();
  log[log.size() - 20] ^= 0x01;  // inside the last record's report bytes
  const HidLog read = read_hid_log(dir.write("c.hidlog", log));
  EXPECT_EQ(read.records.size(), kReports.size() - 1);
  EXPECT_GT(read.torn_tail_bytes, 0u);
}

TEST(HidLog, DamageInTheMiddleIsAnError) {
  TempDir dir;
  std::string log = sample_log();
  const std::size_t first_record = encode_hid_log_header(sample_header()).size();
  log[first_record + 11] ^= 0x40;  // first record's second report byte
  const auto path = dir.write("m.hidlog", log);
  const std::string place = "m.hidlog:byte " + std::to_string(first_record);
  EXPECT_INPUT_ERROR(read_hid_log(path), place.c_str(), "checksum");
}

TEST(HidLog, TimeGoingBackIsAnError) {
  TempDir dir;
  std::string log = encode_hid_log_header(sample_header());
  append_hid_log_record(log, 10, kReports[0]);
  append_hid_log_record(log, 9, kReports[0]);
  EXPECT_INPUT_ERROR(read_hid_log(dir.write("b.hidlog", log)), "time goes back");
}

TEST(HidLog, BadHeadersAreErrors) {
  TempDir dir;
  EXPECT_INPUT_ERROR(read_hid_log(dir.write("a.hidlog", "time,a\n0,1\n")), "a.hidlog:byte 0",
                     "not a glovebake raw log");
  std::string log = sample_log();
  EXPECT_INPUT_ERROR(read_hid_log(dir.write("h.hidlog", log.substr(0, 40))), "h.hidlog:byte 12",
                     "runs past");
  log[8] = 2;
  EXPECT_INPUT_ERROR(read_hid_log(dir.write("v.hidlog", log)), "v.hidlog:byte 8", "version 2");
  EXPECT_INPUT_ERROR(read_hid_log(dir / "missing.hidlog"), "cannot open");
}

// Reading a directory threw std::ios_base::failure (libstdc++'s filebuf on EISDIR).
TEST(HidLog, DirectoryIsAnInputError) {
  TempDir dir;
  std::filesystem::create_directories(dir / "take.hidlog");
  EXPECT_INPUT_ERROR(read_hid_log(dir / "take.hidlog"), "take.hidlog", "not a regular file");
}

}  // namespace
}  // namespace glovebake
