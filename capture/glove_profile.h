#pragma once
// A glove's device profile: how its HID input report maps to named sensor channels
// (file format: docs/formats.md, "Glove device profiles").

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

struct GloveProfile {
  std::string name;
  std::string source;                     // the file it was read from, for messages
  std::optional<std::uint8_t> report_id;  // reports with another id are skipped, not decoded
  std::optional<ReportField> sequence;    // unsigned counter, +1 per report, wraps at 2^bits
  std::vector<ProfileChannel> channels;   // CSV column order
  std::optional<ProfileDevice> device;

  /// The shortest report that holds the report id, the sequence counter and every channel.
  std::size_t report_size() const;
  std::vector<std::string> channel_names() const;
};

inline constexpr int kMaxReportBytes = 4096;  // hidraw's largest report

/// Reads and validates a profile: unknown keys, out-of-range or overlapping fields, duplicate
/// channel names are InputErrors naming the file and the JSON pointer.
GloveProfile read_glove_profile(const std::filesystem::path& path);

/// `name_or_path` itself when it names an existing file or looks like a path (has a '/' or
/// ends in ".json"); otherwise `<dir>/<name_or_path>.json` in the first of `search_dirs` that
/// has it. An InputError lists the places looked at when there is none.
std::filesystem::path find_glove_profile(const std::string& name_or_path,
                                         std::span<const std::filesystem::path> search_dirs);

}  // namespace glovebake
