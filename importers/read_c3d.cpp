#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "core/errors.h"
#include "core/input_file.h"
#include "importers/read_markers.h"
#include "importers/text_cells.h"

// C3D as described in c3d.org's "C3D File Format User Guide":
//   block 1 (512 bytes): header. Byte 0 points to the first parameter block, byte 1 is 0x50.
//   parameter section: 4-byte header (byte 2 = block count, byte 3 = processor type 84 Intel,
//     85 DEC, 86 SGI/MIPS), then group and parameter records chained by 16-bit offsets.
//   data section from POINT:DATA_START: per frame POINT:USED × (x, y, z, residual word) then
//     the analog samples, all int16 when POINT:SCALE > 0, all float when POINT:SCALE < 0.
// Every read goes through Bytes, which bounds-checks against the file, so a truncated or hostile
// file throws InputError naming the byte offset (0-based) instead of reading past the end.

namespace glovebake {
namespace {

constexpr std::size_t kBlock = 512;
constexpr std::uint8_t kKey = 0x50;

enum class Processor { kIntel = 84, kDec = 85, kMips = 86 };

std::string hex_byte(std::uint8_t b) {
  constexpr char kDigits[] = "0123456789abcdef";
  return std::string("0x") + kDigits[b >> 4] + kDigits[b & 15];
}

class Bytes {
 public:
  Bytes(std::string source, std::vector<std::uint8_t> data)
      : source_(std::move(source)), data_(std::move(data)) {}

  std::size_t size() const { return data_.size(); }
  const std::string& source() const { return source_; }
  void set_processor(Processor processor) { processor_ = processor; }
  Processor processor() const { return processor_; }

  static std::string place(std::size_t offset, const std::string& context = {}) {
    return "byte " + std::to_string(offset) + (context.empty() ? "" : " (" + context + ")");
  }
  [[noreturn]] void fail(std::size_t offset, const std::string& detail) const {
    throw InputError(source_, place(offset), detail);
  }
  [[noreturn]] void fail(std::size_t offset, const std::string& context,
                         const std::string& detail) const {
    throw InputError(source_, place(offset, context), detail);
  }
  // A warning's text, in the form of InputError::what(): "file:byte N (context): detail".
  std::string warning(std::size_t offset, const std::string& context,
                      const std::string& detail) const {
    return source_ + ":" + place(offset, context) + ": " + detail;
  }

  // Throws unless [offset, offset + count) lies in the file; `what` names what was being read.
  void require(std::size_t offset, std::size_t count, const std::string& what) const {
    if (offset > data_.size() || count > data_.size() - offset) {
      fail(std::min(offset, data_.size()), "file is truncated: " + what + " needs bytes " +
                                               std::to_string(offset) + ".." +
                                               std::to_string(offset + count) +
                                               " but the file has " + std::to_string(data_.size()));
    }
  }

  std::uint8_t u8(std::size_t offset, const std::string& what) const {
    require(offset, 1, what);
    return data_[offset];
  }
  std::int8_t s8(std::size_t offset, const std::string& what) const {
    return static_cast<std::int8_t>(u8(offset, what));
  }
  std::uint16_t u16(std::size_t offset, const std::string& what) const {
    require(offset, 2, what);
    return u16_unchecked(offset);
  }
  std::int16_t s16(std::size_t offset, const std::string& what) const {
    return static_cast<std::int16_t>(u16(offset, what));
  }
  double real(std::size_t offset, const std::string& what) const {
    require(offset, 4, what);
    return real_unchecked(offset);
  }

  // For the data section, whose extent is checked once before the frame loop.
  std::uint16_t u16_unchecked(std::size_t offset) const {
    const std::uint8_t* p = data_.data() + offset;
    return processor_ == Processor::kMips ? std::uint16_t(p[0] << 8 | p[1])
                                          : std::uint16_t(p[1] << 8 | p[0]);
  }
  double real_unchecked(std::size_t offset) const {
    const std::uint8_t* p = data_.data() + offset;
    if (processor_ == Processor::kDec) return dec_real(p);
    std::uint32_t bits = processor_ == Processor::kMips
                             ? std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 |
                                   std::uint32_t(p[2]) << 8 | p[3]
                             : std::uint32_t(p[3]) << 24 | std::uint32_t(p[2]) << 16 |
                                   std::uint32_t(p[1]) << 8 | p[0];
    return static_cast<double>(std::bit_cast<float>(bits));
  }
  std::string_view text(std::size_t offset, std::size_t count, const std::string& what) const {
    require(offset, count, what);
    return {reinterpret_cast<const char*>(data_.data()) + offset, count};
  }

 private:
  // VAX F_floating, stored as two little-endian 16-bit words, high word first: sign, 8-bit
  // exponent (bias 128), 23-bit fraction with a hidden bit; value = 0.1f × 2^(e-128).
  // Exponent 0 is zero (sign 0) or the "reserved operand" (sign 1), read here as NaN.
  static double dec_real(const std::uint8_t* p) {
    const std::uint32_t high = std::uint32_t(p[1]) << 8 | p[0];
    const std::uint32_t low = std::uint32_t(p[3]) << 8 | p[2];
    const bool negative = (high & 0x8000u) != 0;
    const int exponent = static_cast<int>((high >> 7) & 0xffu);
    const std::uint32_t fraction = (high & 0x7fu) << 16 | low;
    if (exponent == 0) return negative ? std::numeric_limits<double>::quiet_NaN() : 0.0;
    const double magnitude =
        std::ldexp(1.0 + static_cast<double>(fraction) / double(1u << 23), exponent - 129);
    return negative ? -magnitude : magnitude;
  }

  std::string source_;
  std::vector<std::uint8_t> data_;
  Processor processor_ = Processor::kIntel;
};

struct Parameter {
  std::string name;  // "GROUP:NAME", upper case
  int type = 0;      // -1 char, 1 byte, 2 int16, 4 float
  std::vector<std::size_t> dims;
  std::size_t count = 1;  // product of dims (1 for a scalar)
  std::size_t data_offset = 0;
  std::size_t record_offset = 0;
};

std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

std::string_view trim(std::string_view s) {
  auto blank = [](char c) { return c == ' ' || c == '\0' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

// The parameter records, read from the section start to the last record whatever the block count
// in the parameter header says, as other readers (ezc3d, BTK, C3D.jl) do; each record is
// bounds-checked against the file instead. The last record is the one whose offset word is 0, a
// name length of 0 or, for a chain that points on, the first record that would start at or after
// `stop` (the data section). Of a parameter named twice in a group the first is kept, with a
// warning.
class Parameters {
 public:
  Parameters(const Bytes& bytes, std::size_t start, std::size_t stop,
             std::vector<std::string>& warnings)
      : bytes_(bytes) {
    parse(start, stop, warnings);
  }

  const Parameter* find(std::string_view name) const {
    auto it = index_.find(std::string(name));
    return it == index_.end() ? nullptr : &params_[it->second];
  }

  // One past the last byte of the last record's data (the descriptions are not read).
  std::size_t end() const { return end_; }

  [[noreturn]] void fail(const Parameter& p, const std::string& detail) const {
    bytes_.fail(p.record_offset, "parameter " + p.name, detail);
  }
  std::string warning(const Parameter& p, const std::string& detail) const {
    return bytes_.warning(p.record_offset, "parameter " + p.name, detail);
  }

  // Element i as a number, whatever the numeric type.
  double number(const Parameter& p, std::size_t i = 0) const {
    if (p.type == -1) fail(p, "expected a number, found character data");
    if (i >= p.count) fail(p, "has " + std::to_string(p.count) + " values, expected more");
    const std::size_t at = p.data_offset + i * static_cast<std::size_t>(p.type);
    if (p.type == 1) return bytes_.u8(at, p.name);
    if (p.type == 2) return bytes_.s16(at, p.name);
    return bytes_.real(at, p.name);
  }

  // A count or block number: 16-bit integers above 32767 are stored as negative int16 by some
  // writers, so they are read unsigned; floats must be whole and non-negative.
  std::size_t unsigned_value(const Parameter& p, std::size_t i = 0) const {
    if (p.type == 2) {
      if (i >= p.count) fail(p, "has no value");
      return bytes_.u16(p.data_offset + 2 * i, p.name);
    }
    const double v = number(p, i);
    if (!(v >= 0.0) || v > 4294967295.0 || v != std::floor(v)) {
      fail(p, "value " + std::to_string(v) + " is not a non-negative whole number");
    }
    return static_cast<std::size_t>(v);
  }

  // Character data as strings: dims[0] is the string length, the other dimensions the count.
  std::vector<std::string> strings(const Parameter& p) const {
    if (p.type != -1) fail(p, "expected character data");
    const std::size_t length = p.dims.empty() ? 1 : p.dims[0];
    std::vector<std::string> out;
    if (length == 0) return out;
    const std::size_t n = p.count / length;
    out.reserve(n);  // n <= p.count bytes, which parse() found inside the file
    for (std::size_t i = 0; i < n; ++i) {
      out.emplace_back(trim(bytes_.text(p.data_offset + i * length, length, p.name)));
    }
    return out;
  }

 private:
  void parse(std::size_t pos, std::size_t stop, std::vector<std::string>& warnings) {
    const std::size_t end = bytes_.size();
    end_ = pos;
    std::vector<std::pair<int, std::string>> groups;  // id, name
    std::vector<std::pair<int, Parameter>> pending;   // group id, parameter (name without group)
    // Each record's offset must point forward, so the walk ends after at most `end` steps; every
    // record takes at least 4 bytes, so `pending` stays proportional to the file's real size.
    while (pos + 2 <= end && pos < stop) {
      const std::int8_t name_chars = bytes_.s8(pos, "parameter record");
      if (name_chars == 0) break;  // no more records
      const int id = bytes_.s8(pos + 1, "parameter record");
      const std::size_t length = static_cast<std::size_t>(std::abs(int(name_chars)));
      const std::size_t offset_at = pos + 2 + length;
      const std::string name = upper(bytes_.text(pos + 2, length, "parameter name"));
      const int next = bytes_.s16(offset_at, "parameter " + name);
      end_ = std::max(end_, offset_at + 2);
      if (id == 0) bytes_.fail(pos + 1, "record " + name + " has group id 0");
      if (id < 0) {
        for (const auto& g : groups) {
          if (g.first == -id)
            bytes_.fail(pos + 1, "group id " + std::to_string(-id) + " of " + name +
                                     " is already used by group " + g.second);
        }
        groups.emplace_back(-id, name);
      } else {
        Parameter p;
        p.name = name;
        p.record_offset = pos;
        p.type = bytes_.s8(offset_at + 2, "parameter " + name);
        if (p.type != -1 && p.type != 1 && p.type != 2 && p.type != 4) {
          bytes_.fail(offset_at + 2, "parameter " + name,
                      "unknown data type " + std::to_string(p.type) + " (expected -1, 1, 2 or 4)");
        }
        const std::size_t rank = bytes_.u8(offset_at + 3, "parameter " + name);
        if (rank > 7) {
          bytes_.fail(offset_at + 3, "parameter " + name,
                      std::to_string(rank) + " dimensions (at most 7)");
        }
        p.data_offset = offset_at + 4 + rank;
        bytes_.require(offset_at + 4, rank, "the dimensions of parameter " + name);
        const std::size_t element = static_cast<std::size_t>(std::abs(p.type));
        const std::size_t room = end - p.data_offset;
        auto past_the_end = [&] {
          return "data size exceeds the end of the file (" + std::to_string(p.count * element) +
                 " bytes from byte " + std::to_string(p.data_offset) + ", the file has " +
                 std::to_string(end) + "): truncated, or dimensions too large";
        };
        for (std::size_t d = 0; d < rank; ++d) {
          const std::size_t dim = bytes_.u8(offset_at + 4 + d, "parameter " + name);
          p.dims.push_back(dim);
          p.count *= dim;
          // Stays small: each factor is < 256 and the product is checked against the room left.
          if (p.count * element > room)
            bytes_.fail(offset_at + 4 + d, "parameter " + name, past_the_end());
        }
        if (p.count * element > room)
          bytes_.fail(offset_at + 2, "parameter " + name, past_the_end());
        end_ = std::max(end_, p.data_offset + p.count * element);
        pending.emplace_back(id, std::move(p));
      }
      if (next == 0) break;  // last record
      if (next < 0)
        bytes_.fail(offset_at,
                    "record " + name + " points backwards (offset " + std::to_string(next) + ")");
      pos = offset_at + static_cast<std::size_t>(next);
    }
    params_.reserve(pending.size());
    for (auto& [group_id, p] : pending) {
      const std::string* group = nullptr;
      for (const auto& g : groups) {
        if (g.first == group_id) group = &g.second;
      }
      if (!group) continue;  // orphan parameter: unreachable by name, ignored
      p.name = *group + ":" + p.name;
      if (const Parameter* first = find(p.name)) {
        warnings.push_back(bytes_.warning(p.record_offset, "parameter " + p.name,
                                          "duplicate parameter " + p.name +
                                              " ignored; the first, at byte " +
                                              std::to_string(first->record_offset) + ", is used"));
        continue;
      }
      index_.emplace(p.name, params_.size());
      params_.push_back(std::move(p));
    }
  }

  const Bytes& bytes_;
  std::vector<Parameter> params_;
  std::unordered_map<std::string, std::size_t> index_;  // name -> params_ index
  std::size_t end_ = 0;
};

double units_to_mm(std::string_view units) {
  const std::string u = upper(units);
  if (u == "MM") return 1.0;
  if (u == "CM") return 10.0;
  if (u == "M") return 1000.0;
  return 0.0;
}

std::vector<std::uint8_t> read_all(const std::filesystem::path& path) {
  check_input_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "cannot open file");
  std::vector<std::uint8_t> data((std::istreambuf_iterator<char>(in)),
                                 std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path.string(), "", "read failed");
  return data;
}

// start + frames × frame_bytes as text, without overflowing for counts a hostile file claims.
std::string bytes_needed(std::size_t start, std::size_t frames, std::size_t frame_bytes) {
  if (frames > (std::numeric_limits<std::size_t>::max() - start) / frame_bytes)
    return "more than " + std::to_string(std::numeric_limits<std::size_t>::max());
  return std::to_string(start + frames * frame_bytes);
}

}  // namespace

MarkerData read_c3d(const std::filesystem::path& path) {
  Bytes bytes(path.string(), read_all(path));
  std::vector<std::string> warnings;
  bytes.require(0, kBlock, "the header block");
  const std::uint8_t parameter_block = bytes.u8(0, "header");
  if (bytes.u8(1, "header") != kKey) {
    bytes.fail(
        1, "not a C3D file: second byte is " + hex_byte(bytes.u8(1, "header")) + ", expected 0x50");
  }
  if (parameter_block < 2) {
    bytes.fail(0, "parameter section starts at block " + std::to_string(parameter_block) +
                      " (must be 2 or later)");
  }
  const std::size_t parameter_start = (parameter_block - 1) * kBlock;
  bytes.require(parameter_start, 4, "the parameter section header");
  const std::uint8_t processor = bytes.u8(parameter_start + 3, "parameter header");
  if (processor != 84 && processor != 85 && processor != 86) {
    bytes.fail(parameter_start + 3, "unknown processor type " + std::to_string(processor) +
                                        " (expected 84 Intel, 85 DEC or 86 MIPS)");
  }
  bytes.set_processor(static_cast<Processor>(processor));
  // The block count is checked after the records are read (below): they decide where the
  // section ends. A chain still pointing on at the header's data start ends there.
  const std::size_t parameter_blocks = bytes.u8(parameter_start + 2, "parameter header");
  const std::size_t header_data_block = bytes.u16(16, "header");
  const std::size_t stop =
      header_data_block >= 2 && (header_data_block - 1) * kBlock > parameter_start
          ? (header_data_block - 1) * kBlock
          : bytes.size();
  const Parameters params(bytes, parameter_start + 4, stop, warnings);

  // Parameters win over their header copies (the C3D standard: the header is a summary for old
  // readers and is sometimes stale); a disagreement is reported with both values.
  auto disagree = [&](const Parameter& p, const std::string& value, std::size_t header_offset,
                      const std::string& header_value) {
    warnings.push_back(params.warning(p, p.name + " is " + value + " but the header (byte " +
                                             std::to_string(header_offset) + ") says " +
                                             header_value + "; the parameter is used"));
  };
  auto count_param = [&](std::string_view name, std::size_t header_offset) -> std::size_t {
    const std::size_t header_value = bytes.u16(header_offset, "header");
    const Parameter* p = params.find(name);
    if (!p) return header_value;
    const std::size_t value = params.unsigned_value(*p);
    if (value != header_value)
      disagree(*p, std::to_string(value), header_offset, std::to_string(header_value));
    return value;
  };
  auto real_param = [&](const Parameter* p, std::size_t header_offset) -> double {
    const double header_value = bytes.real(header_offset, "header");
    if (!p) return header_value;
    const double value = params.number(*p);
    // NaN compares unequal to itself: only a real difference is reported.
    if (value != header_value && !(std::isnan(value) && std::isnan(header_value)))
      disagree(*p, text::format_exact(value), header_offset, text::format_exact(header_value));
    return value;
  };

  const std::size_t points = count_param("POINT:USED", 2);
  if (points == 0) bytes.fail(2, "the file has no 3D points (POINT:USED is 0)");

  const Parameter* scale_param = params.find("POINT:SCALE");
  const double scale = real_param(scale_param, 12);
  if (!std::isfinite(scale) || scale == 0.0) {
    const std::size_t at = scale_param ? scale_param->record_offset : 12;
    bytes.fail(at, "POINT:SCALE",
               "scale " + std::to_string(scale) + " must be finite and non-zero");
  }
  const bool floats = scale < 0.0;
  const std::size_t element = floats ? 4 : 2;

  const Parameter* rate_param = params.find("POINT:RATE");
  const double rate_hz = real_param(rate_param, 20);
  if (!std::isfinite(rate_hz) || rate_hz < 0.0) {
    bytes.fail(rate_param ? rate_param->record_offset : 20, "POINT:RATE",
               "rate " + std::to_string(rate_hz) + " Hz must be finite and non-negative");
  }

  // Analog samples follow the points in every frame; only their count matters here.
  std::size_t analog_per_frame = bytes.u16(4, "header");
  if (const Parameter* used = params.find("ANALOG:USED")) {
    const std::size_t channels = params.unsigned_value(*used);
    std::size_t samples = bytes.u16(18, "header");
    if (const Parameter* analog_rate = params.find("ANALOG:RATE"); analog_rate && channels > 0) {
      const double ratio = params.number(*analog_rate) / rate_hz;
      if (!std::isfinite(ratio) || ratio < 1.0 || ratio > 65535.0 ||
          std::abs(ratio - std::round(ratio)) > 1e-6 * ratio) {
        params.fail(*analog_rate, "ANALOG:RATE is not a whole multiple of POINT:RATE");
      }
      samples = static_cast<std::size_t>(std::round(ratio));
    }
    const std::size_t from_params = channels * samples;
    if (from_params != analog_per_frame) {
      params.fail(*used, "ANALOG:USED × samples per frame = " + std::to_string(from_params) +
                             " but the header says " + std::to_string(analog_per_frame) +
                             " analog values per frame");
    }
  }

  const std::size_t data_block = count_param("POINT:DATA_START", 16);
  if (data_block < 2) {
    bytes.fail(
        16, "POINT:DATA_START",
        "data section starts at block " + std::to_string(data_block) + " (must be 2 or later)");
  }
  const std::size_t data_start = (data_block - 1) * kBlock;

  // The records decide where the parameter section ends; the block count only gets a warning
  // when it disagrees. Records running into the data section contradict the file's own layout.
  const std::size_t declared_end = parameter_start + parameter_blocks * kBlock;
  if (params.end() > data_start) {
    bytes.fail(parameter_start, "parameter section",
               "the parameter records run to byte " + std::to_string(params.end()) +
                   ", into the data section, which starts at byte " + std::to_string(data_start));
  }
  if (params.end() > declared_end) {
    warnings.push_back(bytes.warning(
        parameter_start + 2, "parameter header",
        "the parameter records run to byte " + std::to_string(params.end()) + ", past the " +
            std::to_string(parameter_blocks) + " blocks (to byte " + std::to_string(declared_end) +
            ") the parameter header declares; read to the last record"));
  } else if (declared_end > data_start) {
    warnings.push_back(bytes.warning(
        parameter_start + 2, "parameter header",
        "the parameter header declares " + std::to_string(parameter_blocks) + " blocks (to byte " +
            std::to_string(declared_end) + "), past the start of the data section at byte " +
            std::to_string(data_start) + "; read to the last record, at byte " +
            std::to_string(params.end())));
  }

  // Frame range: the header's 16-bit words, or TRIAL:ACTUAL_*_FIELD (two 16-bit halves) for
  // takes longer than 65535 frames. The parameters win; a header that could have held their
  // value but says otherwise is reported.
  std::size_t first = bytes.u16(6, "header");
  std::size_t last = bytes.u16(8, "header");
  std::string frames_from = "header bytes 6-9";
  const Parameter* start_field = params.find("TRIAL:ACTUAL_START_FIELD");
  const Parameter* end_field = params.find("TRIAL:ACTUAL_END_FIELD");
  if (start_field && end_field && start_field->type == 2 && end_field->type == 2 &&
      start_field->count >= 2 && end_field->count >= 2) {
    const std::size_t first_param =
        params.unsigned_value(*start_field, 0) + 65536 * params.unsigned_value(*start_field, 1);
    const std::size_t last_param =
        params.unsigned_value(*end_field, 0) + 65536 * params.unsigned_value(*end_field, 1);
    if (first_param != first && first_param <= 65535) {
      disagree(*start_field, std::to_string(first_param), 6, std::to_string(first));
    }
    if (last_param != last && last_param <= 65535) {
      disagree(*end_field, std::to_string(last_param), 8, std::to_string(last));
    }
    first = first_param;
    last = last_param;
    frames_from = "TRIAL:ACTUAL_START_FIELD..ACTUAL_END_FIELD";
  }
  if (last < first) {
    bytes.fail(8, "last frame " + std::to_string(last) + " is before first frame " +
                      std::to_string(first));
  }
  if (first > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    bytes.fail(6, "first frame " + std::to_string(first) + " is out of range");
  }
  const std::size_t frames = last - first + 1;
  if (frames > 1 && rate_hz == 0.0) {
    bytes.fail(rate_param ? rate_param->record_offset : 20, "POINT:RATE",
               "rate is 0 Hz for " + std::to_string(frames) + " frames");
  }

  // The counts above come from the file and may be anything up to 2^32 (frames) and 2^32
  // (points): they are checked against the bytes the file really has before anything is
  // allocated from them. frame_bytes < 2^40 and frames × frame_bytes is only formed once it is
  // known to fit in the file, so nothing here can overflow either.
  const std::size_t frame_bytes = (points * 4 + analog_per_frame) * element;
  const std::size_t available = data_start <= bytes.size() ? bytes.size() - data_start : 0;
  if (frames > available / frame_bytes) {
    const std::size_t complete = available / frame_bytes;
    throw InputError(bytes.source(),
                     "frame " + std::to_string(first + complete) + ", byte " +
                         std::to_string(data_start + complete * frame_bytes),
                     "file is truncated: " + std::to_string(frames) + " frames (" + frames_from +
                         ") of " + std::to_string(frame_bytes) + " bytes (" +
                         std::to_string(points) + " points, " + std::to_string(analog_per_frame) +
                         " analog values) from byte " + std::to_string(data_start) + " need " +
                         bytes_needed(data_start, frames, frame_bytes) + " bytes, the file has " +
                         std::to_string(bytes.size()));
  }

  MarkerData data;
  data.rate_hz = rate_hz;
  data.first_frame = static_cast<int>(first);

  // Labels: POINT:LABELS, continued in LABELS2, LABELS3, ... when there are more than 255.
  {
    const Parameter* p = params.find("POINT:LABELS");
    if (!p) bytes.fail(parameter_start, "the file has no POINT:LABELS");
    std::unordered_set<std::string> seen;
    for (int part = 2; p && data.labels.size() < points; ++part) {
      const std::vector<std::string> labels = params.strings(*p);
      for (std::size_t i = 0; i < labels.size() && data.labels.size() < points; ++i) {
        if (labels[i].empty()) params.fail(*p, "label " + std::to_string(i + 1) + " is empty");
        if (!seen.insert(labels[i]).second) {
          params.fail(*p, "duplicate label \"" + labels[i] + "\"");
        }
        data.labels.push_back(labels[i]);
      }
      p = params.find("POINT:LABELS" + std::to_string(part));
    }
    if (data.labels.size() < points) {
      bytes.fail(parameter_start, "POINT:LABELS",
                 "only " + std::to_string(data.labels.size()) + " labels for " +
                     std::to_string(points) + " points");
    }
  }

  double to_mm = 1.0;
  if (const Parameter* p = params.find("POINT:UNITS")) {
    const std::vector<std::string> units = params.strings(*p);
    data.source_units = units.empty() ? "" : units[0];
    to_mm = units_to_mm(data.source_units);
    if (to_mm == 0.0) {
      params.fail(*p, "unknown unit \"" + data.source_units + "\" (expected mm, cm or m)");
    }
  }  // absent: the C3D default, millimetres

  data.times_s.resize(frames);
  data.positions_mm.resize(frames * points);
  const double int_scale = scale * to_mm;
  for (std::size_t f = 0; f < frames; ++f) {
    data.times_s[f] = rate_hz > 0.0 ? static_cast<double>(f) / rate_hz : 0.0;
    const std::size_t frame_start = data_start + f * frame_bytes;
    for (std::size_t m = 0; m < points; ++m) {
      const std::size_t at = frame_start + m * 4 * element;
      Eigen::Vector3d& p = data.positions_mm[f * points + m];
      bool missing;
      if (floats) {
        for (int k = 0; k < 3; ++k) p[k] = bytes.real_unchecked(at + 4 * k) * to_mm;
        const double residual = bytes.real_unchecked(at + 12);
        missing = !(residual > -1.0) || !p.allFinite();  // (int16) of (-1, 0) is 0: valid
      } else {
        for (int k = 0; k < 3; ++k) {
          p[k] = static_cast<std::int16_t>(bytes.u16_unchecked(at + 2 * k)) * int_scale;
        }
        missing = static_cast<std::int16_t>(bytes.u16_unchecked(at + 6)) < 0;
      }
      if (missing) p = Eigen::Vector3d::Constant(kMissing);
    }
  }
  data.warnings = std::move(warnings);
  return data;
}

}  // namespace glovebake
