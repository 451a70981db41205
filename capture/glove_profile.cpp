#include "capture/glove_profile.h"

#include <algorithm>
#include <cmath>

#include "capture/hid_device.h"
#include "core/errors.h"
#include "importers/json_reader.h"

namespace glovebake {
namespace {

using importers::json;
using importers::JsonReader;

constexpr const char* kFormat = "glovebake-glove-profile/1";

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
                             " (the largest HID report)");
  }
}

bool overlaps(const ReportField& a, const ReportField& b) {
  // Little and big endian number bits differently within a byte, so compare whole bytes then.
  if (a.big_endian != b.big_endian) {
    return a.byte < static_cast<int>(b.end_byte()) && b.byte < static_cast<int>(a.end_byte());
  }
  return a.first_bit() < b.first_bit() + b.bits && b.first_bit() < a.first_bit() + a.bits;
}

}  // namespace

std::size_t GloveProfile::report_size() const {
  std::size_t size = report_id ? 1 : 0;
  if (sequence) size = std::max(size, sequence->end_byte());
  for (const auto& c : channels) size = std::max(size, c.field.end_byte());
  return size;
}

std::vector<std::string> GloveProfile::channel_names() const {
  std::vector<std::string> names;
  for (const auto& c : channels) names.push_back(c.name);
  return names;
}

GloveProfile read_glove_profile(const std::filesystem::path& path) {
  const JsonReader reader(path);
  const json root = reader.parse();
  reader.format(root, kFormat);
  reader.only_keys(root, "",
                   {"format", "name", "device", "report_id", "sequence", "defaults", "channels"});

  GloveProfile profile;
  profile.source = path.string();
  profile.name = reader.string(reader.member(root, "", "name"), "/name");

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
