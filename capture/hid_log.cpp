#include "capture/hid_log.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "core/errors.h"

namespace glovebake {
namespace {

constexpr char kHidMagic[8] = {'G', 'B', 'H', 'I', 'D', 'L', 'O', 'G'};
constexpr char kSerialMagic[8] = {'G', 'B', 'S', 'E', 'R', 'L', 'O', 'G'};
constexpr std::uint32_t kVersion = 1;
constexpr std::uint32_t kMaxHeaderBytes = 65536;

std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}

void put(std::string& out, std::uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out += static_cast<char>((value >> (8 * i)) & 0xFFu);
}

std::uint64_t get(const std::uint8_t* p, int bytes) {
  std::uint64_t value = 0;
  for (int i = 0; i < bytes; ++i) value |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return value;
}

std::string one_line(std::string text) {
  std::replace_if(
      text.begin(), text.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return text;
}

std::string hex4(std::uint16_t value) { return format_vid_pid(value, 0).substr(0, 4); }

void parse_header_text(const std::string& text, HidLogHeader& header, const std::string& source) {
  std::size_t start = 0;
  std::size_t line = 0;
  while (start < text.size()) {
    ++line;
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string entry = text.substr(start, end - start);
    start = end + 1;
    const auto colon = entry.find(": ");
    if (colon == std::string::npos)
      throw InputError(source, "header line " + std::to_string(line), "expected 'key: value'");
    const std::string key = entry.substr(0, colon);
    const std::string value = entry.substr(colon + 2);
    auto id = [&] {
      auto parsed = parse_hex_id(value);
      if (!parsed)
        throw InputError(source, "header line " + std::to_string(line), key + " is not a hex id");
      return *parsed;
    };
    // Unknown keys are kept for later versions' sake: the header is information only.
    if (key == "path")
      header.device.path = value;
    else if (key == "vendor_id")
      header.device.vendor_id = id();
    else if (key == "product_id")
      header.device.product_id = id();
    else if (key == "manufacturer")
      header.device.manufacturer = value;
    else if (key == "product")
      header.device.product = value;
    else if (key == "serial")
      header.device.serial = value;
    else if (key == "usage_page")
      header.device.usage_page = id();
    else if (key == "usage")
      header.device.usage = id();
    else if (key == "interface")
      std::from_chars(value.data(), value.data() + value.size(), header.device.interface_number);
    else if (key == "profile")
      header.profile = value;
    else if (key == "line")
      header.line_settings = value;
    else if (key == "started_utc")
      header.started_utc = value;
  }
}

}  // namespace

std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc) {
  static const auto table = make_crc_table();
  crc = ~crc;
  for (std::uint8_t b : bytes) crc = table[(crc ^ b) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

std::string encode_hid_log_header(const HidLogHeader& header) {
  const HidDeviceInfo& d = header.device;
  const bool serial = header.transport == Transport::kSerial;
  std::string text;
  text += "clock: monotonic, record times in ns since the start of the capture\n";
  text += "path: " + one_line(d.path) + "\n";
  if (serial) text += "line: " + one_line(header.line_settings) + "\n";
  if (!serial) {
    text += "vendor_id: " + hex4(d.vendor_id) + "\n";
    text += "product_id: " + hex4(d.product_id) + "\n";
    text += "manufacturer: " + one_line(d.manufacturer) + "\n";
    text += "product: " + one_line(d.product) + "\n";
    text += "serial: " + one_line(d.serial) + "\n";
    text += "usage_page: " + hex4(d.usage_page) + "\n";
    text += "usage: " + hex4(d.usage) + "\n";
    text += "interface: " + std::to_string(d.interface_number) + "\n";
  }
  text += "profile: " + one_line(header.profile) + "\n";
  text += "started_utc: " + one_line(header.started_utc) + "\n";
  assert(text.size() <= kMaxHeaderBytes);
  std::string out(serial ? kSerialMagic : kHidMagic, 8);
  put(out, kVersion, 4);
  put(out, text.size(), 4);
  return out + text;
}

void append_hid_log_record(std::string& out, std::uint64_t time_ns,
                           std::span<const std::uint8_t> report) {
  assert(report.size() <= 0xFFFF);
  const std::size_t start = out.size();
  put(out, time_ns, 8);
  put(out, report.size(), 2);
  out.append(reinterpret_cast<const char*>(report.data()), report.size());
  const auto* fields = reinterpret_cast<const std::uint8_t*>(out.data() + start);
  put(out, crc32({fields, out.size() - start}), 4);
}

HidLog read_hid_log(const std::filesystem::path& path) {
  const std::string source = path.string();
  // A directory opens; reading it throws (libstdc++'s filebuf on EISDIR).
  std::error_code error;
  if (std::filesystem::exists(path, error) && !std::filesystem::is_regular_file(path, error))
    throw InputError(source, "", "not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(source, "", "cannot open the raw log");
  const std::string file{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const auto* data = reinterpret_cast<const std::uint8_t*>(file.data());
  const std::size_t size = file.size();

  const bool hid = size >= 16 && std::memcmp(data, kHidMagic, 8) == 0;
  const bool serial = size >= 16 && std::memcmp(data, kSerialMagic, 8) == 0;
  if (!hid && !serial) {
    throw InputError(source, "byte 0", "not a glovebake raw log (no GBHIDLOG or GBSERLOG header)");
  }
  const auto version = static_cast<std::uint32_t>(get(data + 8, 4));
  if (version != kVersion) {
    throw InputError(source, "byte 8",
                     "raw log version " + std::to_string(version) + " (this glovebake reads 1)");
  }
  const auto header_bytes = static_cast<std::uint32_t>(get(data + 12, 4));
  if (header_bytes > kMaxHeaderBytes || 16 + header_bytes > size) {
    throw InputError(source, "byte 12",
                     "header length " + std::to_string(header_bytes) + " runs past the file");
  }
  HidLog log;
  log.header.transport = serial ? Transport::kSerial : Transport::kHid;
  parse_header_text(file.substr(16, header_bytes), log.header, source);

  std::size_t at = 16 + header_bytes;
  while (at < size) {
    const std::size_t left = size - at;
    bool good = left >= kHidLogRecordOverhead;
    std::size_t record_bytes = 0;
    std::uint16_t report_bytes = 0;
    if (good) {
      report_bytes = static_cast<std::uint16_t>(get(data + at + 8, 2));
      record_bytes = kHidLogRecordOverhead + report_bytes;
      good = record_bytes <= left &&
             crc32({data + at, record_bytes - 4}) ==
                 static_cast<std::uint32_t>(get(data + at + record_bytes - 4, 4));
    }
    if (!good) {
      const bool incomplete = left < kHidLogRecordOverhead || record_bytes > left;
      const bool last = incomplete || record_bytes == left;
      const bool zeros = std::all_of(data + at, data + size, [](std::uint8_t b) { return b == 0; });
      if (last || zeros) {
        log.torn_tail_bytes = left;
        break;
      }
      throw InputError(source, "byte " + std::to_string(at),
                       "damaged record (checksum mismatch) in the middle of the log");
    }
    HidLogRecord record;
    record.time_ns = get(data + at, 8);
    if (!log.records.empty() && record.time_ns < log.records.back().time_ns) {
      throw InputError(source, "byte " + std::to_string(at), "record time goes back");
    }
    record.bytes.assign(data + at + 10, data + at + 10 + report_bytes);
    log.records.push_back(std::move(record));
    at += record_bytes;
  }
  log.valid_bytes = at;
  return log;
}

}  // namespace glovebake
