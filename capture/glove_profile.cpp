#include "capture/glove_profile.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string_view>

#include "capture/hid_device.h"
#include "capture/serial_port.h"
#include "core/errors.h"
#include "importers/json_reader.h"

namespace glovebake {
namespace {

using importers::json;
using importers::JsonReader;

constexpr const char* kFormatV1 = "glovebake-glove-profile/1";
constexpr const char* kFormatV2 = "glovebake-glove-profile/2";

int integer(const JsonReader& reader, const json& value, const std::string& pointer, int min,
            int max) {
  if (!value.is_number_integer()) {
    reader.fail(pointer, "expected a whole number, found " +
                             std::string(value.is_number() ? value.dump() : value.type_name()));
  }
  const long long v = value.get<long long>();
  if (v < min || v > max) {
    reader.fail(pointer, std::to_string(v) + " is out of range " + std::to_string(min) + ".." +
                             std::to_string(max));
  }
  return static_cast<int>(v);
}

bool boolean(const JsonReader& reader, const json& value, const std::string& pointer) {
  if (!value.is_boolean())
    reader.fail(pointer, "expected true or false, found " + std::string(value.type_name()));
  return value.get<bool>();
}

bool big_endian(const JsonReader& reader, const json& value, const std::string& pointer) {
  const std::string text = reader.string(value, pointer);
  if (text != "little" && text != "big")
    reader.fail(pointer, "expected \"little\" or \"big\", found \"" + text + "\"");
  return text == "big";
}

std::uint16_t hex_id(const JsonReader& reader, const json& value, const std::string& pointer) {
  auto id = value.is_string() ? parse_hex_id(value.get<std::string>()) : std::nullopt;
  if (!id)
    reader.fail(pointer,
                "expected a hexadecimal id string such as \"16c0\", found " + value.dump());
  return *id;
}

// Field keys shared by channels, "defaults" and "sequence". `from` supplies what is absent.
struct FieldDefaults {
  ReportField field;
  double scale = 1.0;
  double offset = 0.0;
};

void read_field_keys(const JsonReader& reader, const json& object, const std::string& pointer,
                     bool with_value_keys, FieldDefaults& into) {
  if (auto it = object.find("byte"); it != object.end()) {
    into.field.byte = integer(reader, *it, pointer + "/byte", 0, kMaxReportBytes - 1);
  }
  if (auto it = object.find("bit"); it != object.end())
    into.field.bit = integer(reader, *it, pointer + "/bit", 0, 7);
  if (auto it = object.find("bits"); it != object.end())
    into.field.bits = integer(reader, *it, pointer + "/bits", 1, 32);
  if (auto it = object.find("endian"); it != object.end())
    into.field.big_endian = big_endian(reader, *it, pointer + "/endian");
  if (!with_value_keys) return;
  if (auto it = object.find("signed"); it != object.end())
    into.field.is_signed = boolean(reader, *it, pointer + "/signed");
  if (auto it = object.find("scale"); it != object.end()) {
    into.scale = reader.number(*it, pointer + "/scale");
    if (into.scale == 0.0 || !std::isfinite(into.scale))
      reader.fail(pointer + "/scale", "scale must be finite and not 0");
  }
  if (auto it = object.find("offset"); it != object.end()) {
    into.offset = reader.number(*it, pointer + "/offset");
    if (!std::isfinite(into.offset)) reader.fail(pointer + "/offset", "offset must be finite");
  }
}

void check_fits(const JsonReader& reader, const ReportField& field, const std::string& pointer) {
  if (field.end_byte() > static_cast<std::size_t>(kMaxReportBytes)) {
    reader.fail(pointer, "field ends past byte " + std::to_string(kMaxReportBytes) +
                             " (the largest HID report or serial packet)");
  }
}

bool overlaps(const ReportField& a, const ReportField& b) {
  // Little and big endian number bits differently within a byte, so compare whole bytes then.
  if (a.big_endian != b.big_endian) {
    return a.byte < static_cast<int>(b.end_byte()) && b.byte < static_cast<int>(a.end_byte());
  }
  return a.first_bit() < b.first_bit() + b.bits && b.first_bit() < a.first_bit() + a.bits;
}

// "24 0a 03" or "240a03": hexadecimal bytes, spaces between them optional.
std::vector<std::uint8_t> hex_bytes(const JsonReader& reader, const json& value,
                                    const std::string& pointer, bool allow_empty) {
  const std::string text = value.is_string() ? value.get<std::string>() : std::string();
  if (!value.is_string())
    reader.fail(pointer, "expected a string of hexadecimal bytes such as \"24 0a\", found " +
                             std::string(value.type_name()));
  std::string digits;
  for (char c : text) {
    if (c == ' ') continue;
    if (!std::isxdigit(static_cast<unsigned char>(c)))
      reader.fail(pointer, "\"" + text + "\" is not hexadecimal bytes (such as \"24 0a\")");
    digits += c;
  }
  if (digits.size() % 2 != 0)
    reader.fail(pointer, "\"" + text + "\" has an odd number of hexadecimal digits");
  if (digits.empty() && !allow_empty) reader.fail(pointer, "needs at least one byte");
  std::vector<std::uint8_t> bytes;
  for (std::size_t i = 0; i < digits.size(); i += 2)
    bytes.push_back(static_cast<std::uint8_t>(std::stoi(digits.substr(i, 2), nullptr, 16)));
  return bytes;
}

std::vector<std::vector<std::uint8_t>> commands(const JsonReader& reader, const json& value,
                                                const std::string& pointer) {
  const json& list = reader.array(value, pointer);
  std::vector<std::vector<std::uint8_t>> out;
  for (std::size_t i = 0; i < list.size(); ++i)
    out.push_back(hex_bytes(reader, list[i], pointer + "/" + std::to_string(i), false));
  return out;
}

// "8N1": data bits 5-8, parity N/E/O, stop bits 1 or 2.
void line_framing(const JsonReader& reader, const json& value, const std::string& pointer,
                  SerialSettings& serial) {
  const std::string text = reader.string(value, pointer);
  const bool ok = text.size() == 3 && text[0] >= '5' && text[0] <= '8' &&
                  std::string_view("NEO").find(text[1]) != std::string_view::npos &&
                  (text[2] == '1' || text[2] == '2');
  if (!ok)
    reader.fail(pointer,
                "expected data bits, parity and stop bits such as \"8N1\", found \"" + text + "\"");
  serial.data_bits = text[0] - '0';
  serial.parity = text[1] == 'N' ? Parity::kNone : text[1] == 'E' ? Parity::kEven : Parity::kOdd;
  serial.stop_bits = text[2] - '0';
}

SerialPacket read_packet(const JsonReader& reader, const json& object, const std::string& pointer) {
  reader.only_keys(object, pointer, {"sync", "size", "length", "end", "checksum", "match"});
  SerialPacket packet;
  packet.sync = hex_bytes(reader, reader.member(object, pointer, "sync"), pointer + "/sync", false);
  const bool has_size = object.contains("size");
  const bool has_length = object.contains("length");
  if (has_size == has_length)
    reader.fail(pointer, "give the packet's \"size\" or a \"length\" field, one of them");
  if (auto it = object.find("end"); it != object.end())
    packet.end = hex_bytes(reader, *it, pointer + "/end", true);
  if (auto it = object.find("checksum"); it != object.end()) {
    const std::string at = pointer + "/checksum";
    const json& c = reader.object(*it, at);
    reader.only_keys(c, at, {"type", "from", "at"});
    PacketChecksum checksum;
    const std::string type = reader.string(reader.member(c, at, "type"), at + "/type");
    if (type != "sum8" && type != "xor8")
      reader.fail(at + "/type", "expected \"sum8\" or \"xor8\", found \"" + type + "\"");
    checksum.kind = type == "sum8" ? ChecksumKind::kSum8 : ChecksumKind::kXor8;
    if (auto f = c.find("from"); f != c.end())
      checksum.from = integer(reader, *f, at + "/from", 0, kMaxReportBytes - 1);
    checksum.at = integer(reader, reader.member(c, at, "at"), at + "/at", -kMaxReportBytes, -1);
    if (-checksum.at <= static_cast<int>(packet.end.size()))
      reader.fail(at + "/at", "the check byte falls in the packet's end bytes");
    packet.checksum = checksum;
  }
  if (has_size) {
    packet.size = integer(reader, object.at("size"), pointer + "/size", 1, kMaxReportBytes);
  } else {
    const std::string at = pointer + "/length";
    const json& l = reader.object(object.at("length"), at);
    reader.only_keys(l, at, {"byte", "bit", "bits", "endian", "add"});
    reader.member(l, at, "byte");
    reader.member(l, at, "bits");
    FieldDefaults f;
    read_field_keys(reader, l, at, false, f);
    if (f.field.bits > 16) reader.fail(at + "/bits", "a length field has at most 16 bits");
    PacketLength length{f.field, 0};
    if (auto a = l.find("add"); a != l.end())
      length.add = integer(reader, *a, at + "/add", -kMaxReportBytes, kMaxReportBytes);
    if (static_cast<int>(length.field.end_byte()) > kMaxReportBytes)
      reader.fail(at, "field ends past byte " + std::to_string(kMaxReportBytes));
    if (length.field.byte < static_cast<int>(packet.sync.size()))
      reader.fail(at + "/byte", "the length field overlaps the sync bytes");
    packet.length = length;
  }
  if (packet.min_size() > packet.max_size())
    reader.fail(pointer, "no packet size holds the sync, length, check and end bytes (at least " +
                             std::to_string(packet.min_size()) + " bytes, at most " +
                             std::to_string(packet.max_size()) + ")");
  if (auto it = object.find("match"); it != object.end()) {
    const json& list = reader.array(*it, pointer + "/match");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string at = pointer + "/match/" + std::to_string(i);
      const json& m = reader.object(list[i], at);
      reader.only_keys(m, at, {"byte", "value"});
      PacketMatch match;
      match.byte =
          integer(reader, reader.member(m, at, "byte"), at + "/byte", 0, kMaxReportBytes - 1);
      match.value = static_cast<std::uint8_t>(
          integer(reader, reader.member(m, at, "value"), at + "/value", 0, 255));
      packet.match.push_back(match);
    }
  }
  return packet;
}

SerialSettings read_serial_transport(const JsonReader& reader, const json& object,
                                     const std::string& pointer) {
  reader.only_keys(object, pointer,
                   {"type", "baud", "framing", "start", "stop", "command_gap_ms", "packet"});
  SerialSettings serial;
  const json& baud = reader.member(object, pointer, "baud");
  serial.baud = integer(reader, baud, pointer + "/baud", 1, 4000000);
  if (!is_standard_baud(serial.baud))
    reader.fail(pointer + "/baud", std::to_string(serial.baud) +
                                       " is not a standard serial speed (" + standard_bauds_text() +
                                       ")");
  if (auto it = object.find("framing"); it != object.end())
    line_framing(reader, *it, pointer + "/framing", serial);
  if (auto it = object.find("start"); it != object.end())
    serial.start_commands = commands(reader, *it, pointer + "/start");
  if (auto it = object.find("stop"); it != object.end())
    serial.stop_commands = commands(reader, *it, pointer + "/stop");
  if (auto it = object.find("command_gap_ms"); it != object.end())
    serial.command_gap_ms = integer(reader, *it, pointer + "/command_gap_ms", 0, 10000);
  serial.packet = read_packet(
      reader, reader.object(reader.member(object, pointer, "packet"), pointer + "/packet"),
      pointer + "/packet");
  return serial;
}

// Fixed bytes of the packet a channel may not take: the sync and the length field, and with a
// fixed size also the check and end bytes.
void check_packet_bytes(const JsonReader& reader, const SerialPacket& packet,
                        const ReportField& field, const std::string& pointer) {
  const int first = field.byte;
  const int last = static_cast<int>(field.end_byte()) - 1;
  auto taken = [&](int from, int to, const char* what) {  // bytes [from, to]
    if (first <= to && from <= last)
      reader.fail(pointer, std::string("overlaps the packet's ") + what);
  };
  taken(0, static_cast<int>(packet.sync.size()) - 1, "sync bytes");
  if (packet.length)
    taken(packet.length->field.byte, static_cast<int>(packet.length->field.end_byte()) - 1,
          "length field");
  for (const PacketMatch& m : packet.match) taken(m.byte, m.byte, "match byte");
  if (packet.size) {
    const int size = *packet.size;
    if (last >= size)
      reader.fail(pointer, "ends past the packet's " + std::to_string(size) + " bytes");
    if (!packet.end.empty())
      taken(size - static_cast<int>(packet.end.size()), size - 1, "end bytes");
    if (packet.checksum)
      taken(size + packet.checksum->at, size + packet.checksum->at, "check byte");
  }
}

}  // namespace

std::size_t GloveProfile::report_size() const {
  std::size_t size = report_id ? 1 : 0;
  if (sequence) size = std::max(size, sequence->end_byte());
  for (const auto& c : channels) size = std::max(size, c.field.end_byte());
  return size;
}

int SerialPacket::min_size() const {
  int size = static_cast<int>(sync.size() + end.size()) + (checksum ? 1 : 0);
  if (length) size = std::max(size, static_cast<int>(length->field.end_byte()));
  if (checksum) size = std::max(size, checksum->from - checksum->at);
  for (const PacketMatch& m : match) size = std::max(size, m.byte + 1);
  return this->size ? std::max(size, *this->size) : size;
}

int SerialPacket::max_size() const {
  if (size) return *size;
  const long long largest = (1LL << length->field.bits) - 1 + length->add;
  return static_cast<int>(std::min<long long>(largest, kMaxReportBytes));
}

std::string SerialSettings::line_settings() const {
  const char parity_letter = parity == Parity::kNone ? 'N' : parity == Parity::kEven ? 'E' : 'O';
  return std::to_string(baud) + " " + std::to_string(data_bits) + parity_letter +
         std::to_string(stop_bits);
}

std::vector<std::string> GloveProfile::channel_names() const {
  std::vector<std::string> names;
  for (const auto& c : channels) names.push_back(c.name);
  return names;
}

GloveProfile read_glove_profile(const std::filesystem::path& path) {
  const JsonReader reader(path);
  const json root = reader.parse();
  const std::string format =
      reader.string(reader.member(reader.object(root, ""), "", "format"), "/format");
  if (format != kFormatV1 && format != kFormatV2) {
    reader.fail("/format", "expected \"" + std::string(kFormatV1) + "\" or \"" + kFormatV2 +
                               "\", found \"" + format + "\"");
  }
  const bool v2 = format == kFormatV2;
  if (v2) {
    reader.only_keys(
        root, "",
        {"format", "name", "transport", "device", "report_id", "sequence", "defaults", "channels"});
  } else {
    reader.only_keys(root, "",
                     {"format", "name", "device", "report_id", "sequence", "defaults", "channels"});
  }

  GloveProfile profile;
  profile.source = path.string();
  profile.name = reader.string(reader.member(root, "", "name"), "/name");
  if (v2) {
    const json& transport = reader.object(reader.member(root, "", "transport"), "/transport");
    const std::string type =
        reader.string(reader.member(transport, "/transport", "type"), "/transport/type");
    if (type == "hid") {
      reader.only_keys(transport, "/transport", {"type"});
    } else if (type == "serial") {
      profile.transport = Transport::kSerial;
      profile.serial = read_serial_transport(reader, transport, "/transport");
      if (root.contains("device"))
        reader.fail("/device", "a serial glove is named by its port (--serial), not USB ids");
      if (auto it = root.find("report_id"); it != root.end() && !it->is_null())
        reader.fail(
            "/report_id",
            "report ids are for HID; a serial packet is selected by transport/packet/match");
    } else {
      reader.fail("/transport/type", "expected \"hid\" or \"serial\", found \"" + type + "\"");
    }
  }

  if (auto it = root.find("device"); it != root.end()) {
    const json& device = reader.object(*it, "/device");
    reader.only_keys(device, "/device", {"vendor_id", "product_id", "interface"});
    ProfileDevice d;
    d.vendor_id =
        hex_id(reader, reader.member(device, "/device", "vendor_id"), "/device/vendor_id");
    d.product_id =
        hex_id(reader, reader.member(device, "/device", "product_id"), "/device/product_id");
    if (auto i = device.find("interface"); i != device.end())
      d.interface_number = integer(reader, *i, "/device/interface", 0, 255);
    profile.device = d;
  }
  if (auto it = root.find("report_id"); it != root.end() && !it->is_null()) {
    // Report id 0 is reserved by HID for "no report ids".
    profile.report_id = static_cast<std::uint8_t>(integer(reader, *it, "/report_id", 1, 255));
  }
  if (auto it = root.find("sequence"); it != root.end()) {
    const json& sequence = reader.object(*it, "/sequence");
    reader.only_keys(sequence, "/sequence", {"byte", "bit", "bits", "endian"});
    reader.member(sequence, "/sequence", "byte");
    reader.member(sequence, "/sequence", "bits");
    FieldDefaults f;
    read_field_keys(reader, sequence, "/sequence", false, f);
    check_fits(reader, f.field, "/sequence");
    if (profile.serial) check_packet_bytes(reader, profile.serial->packet, f.field, "/sequence");
    profile.sequence = f.field;
  }
  FieldDefaults defaults;
  bool default_bits = false;  // the width has no silent default: a channel or "defaults" says it
  if (auto it = root.find("defaults"); it != root.end()) {
    const json& object = reader.object(*it, "/defaults");
    default_bits = object.contains("bits");
    reader.only_keys(object, "/defaults", {"bit", "bits", "signed", "endian", "scale", "offset"});
    read_field_keys(reader, object, "/defaults", true, defaults);
  }

  const json& channels = reader.array(reader.member(root, "", "channels"), "/channels");
  if (channels.empty()) reader.fail("/channels", "a profile needs at least one channel");
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const std::string pointer = "/channels/" + std::to_string(i);
    const json& object = reader.object(channels[i], pointer);
    reader.only_keys(object, pointer,
                     {"name", "byte", "bit", "bits", "signed", "endian", "scale", "offset"});
    ProfileChannel channel;
    channel.name = reader.string(reader.member(object, pointer, "name"), pointer + "/name");
    if (channel.name == "time" || channel.name.find_first_of(",\"\r\n#") != std::string::npos ||
        channel.name.front() == ' ' || channel.name.back() == ' ') {
      reader.fail(pointer + "/name", "\"" + channel.name + "\" cannot be a glove CSV column name");
    }
    for (const auto& other : profile.channels) {
      if (other.name == channel.name)
        reader.fail(pointer + "/name", "channel \"" + channel.name + "\" appears twice");
    }
    reader.member(object, pointer, "byte");
    if (!default_bits) reader.member(object, pointer, "bits");
    FieldDefaults f = defaults;
    read_field_keys(reader, object, pointer, true, f);
    channel.field = f.field;
    channel.scale = f.scale;
    channel.offset = f.offset;
    check_fits(reader, channel.field, pointer);
    if (profile.report_id && channel.field.byte == 0) {
      reader.fail(pointer + "/byte", "byte 0 holds the report id");
    }
    if (profile.serial) check_packet_bytes(reader, profile.serial->packet, channel.field, pointer);
    if (profile.sequence && overlaps(channel.field, *profile.sequence)) {
      reader.fail(pointer, "overlaps the sequence counter");
    }
    for (std::size_t j = 0; j < profile.channels.size(); ++j) {
      if (overlaps(channel.field, profile.channels[j].field)) {
        reader.fail(pointer, "overlaps channel \"" + profile.channels[j].name + "\" (/channels/" +
                                 std::to_string(j) + ")");
      }
    }
    profile.channels.push_back(std::move(channel));
  }
  if (profile.report_id && profile.sequence && profile.sequence->byte == 0) {
    reader.fail("/sequence/byte", "byte 0 holds the report id");
  }
  return profile;
}

std::filesystem::path find_glove_profile(const std::string& name_or_path,
                                         std::span<const std::filesystem::path> search_dirs) {
  std::filesystem::path direct(name_or_path);
  std::error_code error;
  const bool looks_like_path =
      name_or_path.find('/') != std::string::npos || direct.extension() == ".json";
  if (looks_like_path || std::filesystem::is_regular_file(direct, error)) return direct;
  std::string looked;
  for (const auto& dir : search_dirs) {
    const auto candidate = dir / (name_or_path + ".json");
    if (std::filesystem::is_regular_file(candidate, error)) return candidate;
    looked += (looked.empty() ? "" : ", ") + dir.string();
  }
  throw InputError(name_or_path, "",
                   "no such profile file, and no " + name_or_path +
                       ".json in the profile folders (" +
                       (looked.empty() ? std::string("none") : looked) + ")");
}

}  // namespace glovebake
