#pragma once
// A glove's device profile: how its HID input report, or the packets of its serial stream, map
// to named sensor channels (file format: docs/formats.md, "Glove device profiles").

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace glovebake {

/// One integer field of an input report. Bytes count from the report's first byte as the
/// device delivers it (byte 0 is the report id when the device numbers its reports).
/// Little endian (the HID convention): bit k of the report is bit k % 8 of byte k / 8, `bit`
/// counts from the least significant bit of `byte` and the field's low bits come first.
/// Big endian: bit k is bit 7 - k % 8 of byte k / 8, `bit` counts from the most significant
/// bit of `byte` and the field's high bits come first. Byte-aligned multiples of 8 bits are
/// then the ordinary little/big-endian integers.
struct ReportField {
  int byte = 0;            // 0 .. kMaxReportBytes - 1
  int bit = 0;             // 0..7
  int bits = 8;            // 1..32
  bool is_signed = false;  // two's complement
  bool big_endian = false;

  int first_bit() const { return byte * 8 + bit; }
  /// Bytes a report must have to hold this field.
  std::size_t end_byte() const { return static_cast<std::size_t>((first_bit() + bits + 7) / 8); }
};

struct ProfileChannel {
  std::string name;  // the glove CSV column (a HandRig sensor name)
  ReportField field;
  double scale = 1.0;  // value = raw * scale + offset, in raw glove units
  double offset = 0.0;
};

/// Which device the profile is for, used when the command line names none.
struct ProfileDevice {
  std::uint16_t vendor_id = 0;
  std::uint16_t product_id = 0;
  int interface_number = -1;  // -1: any
};

enum class Transport { kHid, kSerial };

enum class Parity { kNone, kEven, kOdd };

enum class ChecksumKind { kSum8, kXor8 };

/// One check byte: the 8-bit sum (or XOR) of the packet's bytes from `from` up to, not
/// including, the check byte, which is at `at` counted from the packet's end (-1: the last).
struct PacketChecksum {
  ChecksumKind kind = ChecksumKind::kSum8;
  int from = 0;
  int at = -1;
};

/// The packet's size is `field`'s value + `add` (e.g. a length byte that counts the payload).
struct PacketLength {
  ReportField field;
  int add = 0;
};

/// A byte every glove-data packet has; framed packets without it are other packets (command
/// replies, another streaming mode), counted and skipped.
struct PacketMatch {
  int byte = 0;
  std::uint8_t value = 0;
};

/// How a serial glove's byte stream divides into packets. Byte offsets count from the packet's
/// first sync byte; channel fields are read from the packet like a HID report.
struct SerialPacket {
  std::vector<std::uint8_t> sync;      // the first bytes of every packet (at least one)
  std::optional<int> size;             // a fixed packet size, or
  std::optional<PacketLength> length;  // a length field
  std::vector<std::uint8_t> end;       // the last bytes of every packet (may be none)
  std::optional<PacketChecksum> checksum;
  std::vector<PacketMatch> match;

  /// The sizes a packet may have: a length field giving another is a framing error.
  int min_size() const;
  int max_size() const;
};

struct SerialSettings {
  int baud = 115200;
  int data_bits = 8;  // 5..8
  Parity parity = Parity::kNone;
  int stop_bits = 1;                                      // 1 or 2
  std::vector<std::vector<std::uint8_t>> start_commands;  // written once the take files exist
  std::vector<std::vector<std::uint8_t>> stop_commands;   // written at a clean end
  int command_gap_ms = 100;  // wait after each command, for firmware that reads slowly
  SerialPacket packet;

  /// "230400 8N1".
  std::string line_settings() const;
};

struct GloveProfile {
  std::string name;
  std::string source;  // the file it was read from, for messages
  Transport transport = Transport::kHid;
  std::optional<SerialSettings> serial;   // set when transport == kSerial
  std::optional<std::uint8_t> report_id;  // reports with another id are skipped, not decoded
  std::optional<ReportField> sequence;    // unsigned counter, +1 per report, wraps at 2^bits
  std::vector<ProfileChannel> channels;   // CSV column order
  std::optional<ProfileDevice> device;

  /// The shortest report that holds the report id, the sequence counter and every channel.
  std::size_t report_size() const;
  std::vector<std::string> channel_names() const;
};

inline constexpr int kMaxReportBytes = 4096;  // hidraw's largest report

/// Reads and validates a profile (format version 1: HID; version 2: a `transport`, HID or
/// serial): unknown keys, out-of-range or overlapping fields, duplicate channel names are
/// InputErrors naming the file and the JSON pointer.
GloveProfile read_glove_profile(const std::filesystem::path& path);

/// `name_or_path` itself when it names an existing file or looks like a path (has a '/' or
/// ends in ".json"); otherwise `<dir>/<name_or_path>.json` in the first of `search_dirs` that
/// has it. An InputError lists the places looked at when there is none.
std::filesystem::path find_glove_profile(const std::string& name_or_path,
                                         std::span<const std::filesystem::path> search_dirs);

}  // namespace glovebake
