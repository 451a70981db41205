#pragma once
// The raw log of a take (TAKE.hidlog): every input report as received, with its time, so a
// take can be decoded again later with a corrected profile. A serial glove's log (TAKE.serlog)
// is the same with "GBSERLOG": each record is the bytes of one read. Layout (docs/formats.md):
//   "GBHIDLOG", u32 version = 1, u32 header length H, H bytes of "key: value\n" text,
//   then records: u64 time_ns, u16 size, size bytes, u32 CRC-32 of the previous fields.
// All integers little endian. A torn last record (crash, power loss) is detected and dropped.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "capture/glove_profile.h"
#include "capture/hid_device.h"

namespace glovebake {

struct HidLogHeader {
  Transport transport = Transport::kHid;  // the file's magic: GBHIDLOG or GBSERLOG
  HidDeviceInfo device;                   // a serial log has only the path
  std::string line_settings;              // serial: "230400 8N1"
  std::string profile;                    // name of the profile used live (information only)
  std::string started_utc;                // wall clock at the start, ISO 8601 (information only)
};

struct HidLogRecord {
  std::uint64_t time_ns = 0;  // monotonic clock, since the start of the capture
  std::vector<std::uint8_t> bytes;
};

struct HidLog {
  HidLogHeader header;
  std::vector<HidLogRecord> records;  // times never decrease
  std::size_t valid_bytes = 0;        // file size up to the end of the last good record
  std::size_t torn_tail_bytes = 0;    // bytes after that: a torn last record, dropped
};

inline constexpr std::size_t kHidLogRecordOverhead = 8 + 2 + 4;

/// Everything before the first record.
std::string encode_hid_log_header(const HidLogHeader& header);
/// Appends one record to `out`. Precondition: report.size() <= 65535.
void append_hid_log_record(std::string& out, std::uint64_t time_ns,
                           std::span<const std::uint8_t> report);

/// Reads a whole log. A bad last record (incomplete, or failing its checksum with nothing or
/// only zero bytes after it) is a torn tail; any other damage is an InputError naming the byte.
HidLog read_hid_log(const std::filesystem::path& path);

/// CRC-32 (IEEE 802.3, as zlib computes it).
std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0);

}  // namespace glovebake
