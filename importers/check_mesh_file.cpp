#include "importers/check_mesh_file.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string_view>
#include <system_error>
#include <vector>

#include "core/errors.h"
#include "importers/text_cells.h"

// OpenMesh 9.0's readers, as this file follows them (src/OpenMesh/Core/IO/reader/):
//   PLYReader  the header token by token; ascii data with >> (whitespace-separated, across
//              lines), binary data from 12 (CRLF: 14) bytes after the end of the last token
//              before end_header; vertices, then faces (a list's length first), then it stops
//   OBJReader  two passes over trimmed lines: vertices first, then faces and materials; a
//              corner's components with >> int, 0 when one is not a number
//   OFFReader  the first line is the header; the counts and each vertex's position and normal
//              with >> (the rest of a vertex line holds its colour and texture coordinate); a
//              face's length and indices with >> (its colour, with C, the rest of the line)

namespace glovebake {
namespace {

std::string place(std::size_t line) { return "line " + std::to_string(line); }

// A token quoted for a message: at most 40 characters, unprintable bytes as '?'.
std::string shown(std::string_view token) {
  std::string text = "'";
  for (char c : token.substr(0, 40)) text += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  return text + (token.size() > 40 ? "...'" : "'");
}

[[noreturn]] void fail(const std::string& source, std::size_t line, const std::string& what) {
  throw InputError(source, place(line), what);
}

class Lines {
 public:
  explicit Lines(const std::string& bytes) : bytes_(bytes) {}
  // Next line without its terminator; false at the end.
  bool next(std::string_view& line) {
    if (pos_ >= bytes_.size()) return false;
    begin_ = pos_;
    std::size_t end = bytes_.find('\n', pos_);
    if (end == std::string::npos) end = bytes_.size();
    line = std::string_view(bytes_).substr(pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = end + 1;
    ++number_;
    return true;
  }
  std::size_t number() const { return number_; }
  std::size_t begin() const { return begin_; }                              // of the last line
  std::size_t next_begin() const { return std::min(pos_, bytes_.size()); }  // after it

 private:
  const std::string& bytes_;
  std::size_t pos_ = 0;
  std::size_t begin_ = 0;
  std::size_t number_ = 0;
};

bool is_space(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// A number as >> reads it whole: [+-]digits[.digits][(e|E)[+-]digits], or .5 / 5. (strtod also
// takes "0x1p3", "inf" and "nan", of which >> reads a part or nothing).
bool is_decimal(std::string_view t) {
  std::size_t i = 0, digits = 0;
  if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
  for (; i < t.size() && is_digit(t[i]); ++i) ++digits;
  if (i < t.size() && t[i] == '.') {
    for (++i; i < t.size() && is_digit(t[i]); ++i) ++digits;
  }
  if (digits == 0) return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    std::size_t exponent = 0;
    for (; i < t.size() && is_digit(t[i]); ++i) ++exponent;
    if (exponent == 0) return false;
  }
  return i == t.size();
}

// [+-]digits that fits T (>> reads an int that does not fit as its limit, and "+-3" as nothing).
template <typename T>
bool parse_integer(std::string_view t, T& value) {
  const bool plus = !t.empty() && t.front() == '+';
  if (plus) t.remove_prefix(1);
  const bool minus = !plus && t.size() > 1 && t.front() == '-';
  if (t.empty() || !is_digit(t[minus ? 1 : 0])) return false;
  auto [end, error] = std::from_chars(t.data(), t.data() + t.size(), value);
  return error == std::errc() && end == t.data() + t.size();
}

// OpenMesh reads counts into unsigned int.
constexpr std::uint64_t kMaxCount = std::numeric_limits<std::uint32_t>::max();

// No element can have more records than the file has bytes: a count above that is refused
// before OpenMesh reserves for it or loops over it.
std::uint64_t count_limit(const std::string& bytes) {
  return std::min<std::uint64_t>(bytes.size(), kMaxCount);
}

// A count from a header: digits only (>> unsigned reads "-1" as 4294967295), at most `limit`.
bool parse_count(std::string_view t, std::uint64_t limit, std::uint64_t& value) {
  return !t.empty() && std::all_of(t.begin(), t.end(), is_digit) && parse_integer(t, value) &&
         value <= limit;
}

// Throws unless `token` is a decimal number that is finite as a float.
void check_coordinate(const std::string& source, std::size_t line, const std::string& what,
                      std::string_view token) {
  const std::string text(token);
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') {
    throw InputError(source, place(line),
                     what + ": coordinate " + shown(token) + " is not a number");
  }
  if (!std::isfinite(value) || std::abs(value) > std::numeric_limits<float>::max()) {
    throw InputError(source, place(line), what + " has a non-finite coordinate " + shown(token));
  }
  if (!is_decimal(token)) {
    throw InputError(source, place(line),
                     what + ": coordinate " + shown(token) + " is not a decimal number");
  }
}

// --- OBJ

// The OpenMesh reader's path for an mtllib: the folder of the .obj as written, plus the name.
std::string beside(const std::string& source, std::string_view name) {
  const std::size_t slash = source.rfind('/');
  return (slash == std::string::npos ? std::string("./") : source.substr(0, slash + 1)) +
         std::string(name);
}

std::string_view rest_after(std::string_view line, std::string_view keyword) {
  std::string_view rest = line.substr(line.find(keyword) + keyword.size());
  while (!rest.empty() && is_space(rest.front())) rest.remove_prefix(1);
  while (!rest.empty() && is_space(rest.back())) rest.remove_suffix(1);
  return rest;
}

void check_obj(const std::string& source, const std::string& bytes) {
  // Pass 1, as OpenMesh's: the vertices ("v x y z", more numbers being a colour).
  Lines lines(bytes);
  std::string_view line;
  long vertices = 0;
  while (lines.next(line)) {
    const auto t = tokens(line);
    if (t.empty() || t[0] != "v") continue;
    const std::string what = "vertex " + std::to_string(vertices);
    if (t.size() < 4)
      throw InputError(source, place(lines.number()), what + " has fewer than 3 coordinates");
    for (int k = 1; k <= 3; ++k) check_coordinate(source, lines.number(), what, t[k]);
    ++vertices;
  }
  // Pass 2: faces, whose corners OpenMesh takes as they are, and material libraries.
  Lines again(bytes);
  long vertices_so_far = 0;
  while (again.next(line)) {
    const auto t = tokens(line);
    if (t.empty() || t[0].front() == '#') continue;
    if (t[0] == "v") ++vertices_so_far;
    if (t[0] == "mtllib") {
      const std::string file = beside(source, rest_after(line, "mtllib"));
      std::error_code error;
      if (std::filesystem::exists(file, error) && !std::filesystem::is_regular_file(file, error)) {
        throw InputError(source, place(again.number()),
                         "mtllib " + shown(rest_after(line, "mtllib")) + " is not a regular file");
      }
    }
    if (t[0] != "f") continue;
    for (std::size_t c = 1; c < t.size(); ++c) {
      const std::string corner(t[c]);
      std::vector<std::string_view> parts;
      for (std::size_t start = 0;;) {
        const std::size_t slash = corner.find('/', start);
        parts.push_back(std::string_view(corner).substr(start, slash - start));
        if (slash == std::string::npos) break;
        start = slash + 1;
      }
      int index = 0;
      bool numbers = parts.size() <= 3 && parse_integer(parts[0], index);
      for (std::size_t k = 1; k < parts.size(); ++k) {
        int ignored = 0;
        numbers = numbers && (parts[k].empty() || parse_integer(parts[k], ignored));
      }
      if (!numbers) {
        throw InputError(
            source, place(again.number()),
            "face corner " + shown(corner) + " is not v, v/vt, v//vn or v/vt/vn (integers)");
      }
      const long resolved = index < 0 ? vertices_so_far + index + 1 : index;
      if (resolved < 1 || resolved > vertices) {
        throw InputError(source, place(again.number()),
                         "face corner " + shown(corner) +
                             " refers to a vertex index that does not exist (" +
                             std::to_string(vertices) + " vertices)");
      }
    }
  }
}

// --- OFF

void check_off(const std::string& source, const std::string& bytes) {
  Lines lines(bytes);
  std::string_view line;
  lines.next(line);
  const auto head = tokens(line);
  // OpenMesh takes the letters before "OFF" at the start of line 1 as [ST][C][N][4][n] and
  // does not read 4 or n; anything after them would be skipped or misread.
  std::string_view keyword = line;
  const bool texcoords = keyword.substr(0, 2) == "ST";
  if (texcoords) keyword.remove_prefix(2);
  const bool colours = !keyword.empty() && keyword.front() == 'C';
  if (colours) keyword.remove_prefix(1);
  const bool normals = !keyword.empty() && keyword.front() == 'N';
  if (normals) keyword.remove_prefix(1);
  if (keyword.substr(0, 3) != "OFF" || (keyword.size() > 3 && !is_space(keyword[3]))) {
    throw InputError(source, place(1),
                     "OFF file does not start with the OFF keyword ([ST][C][N]OFF on line 1)");
  }
  if (head.size() > 1 && text::lowercase(head[1]) == "binary") {
    throw InputError(source, place(1),
                     "binary OFF is not supported (OpenMesh reads it in the wrong byte order)");
  }
  if (head.size() > 1) {
    throw InputError(source, place(1),
                     "the counts go on the line after the OFF keyword (OpenMesh reads them there)");
  }

  // The next lines that are not blank: counts, then vertices, then faces. A '#' anywhere is
  // refused: OpenMesh reads comments as numbers.
  auto next = [&](std::vector<std::string_view>& t) {
    while (lines.next(line)) {
      t = tokens(line);
      if (line.find('#') != std::string_view::npos) {
        throw InputError(source, place(lines.number()),
                         "comments ('#') in OFF files are not supported (OpenMesh misreads them)");
      }
      if (!t.empty()) return true;
    }
    return false;
  };
  std::vector<std::string_view> t;
  std::uint64_t counts[3] = {0, 0, 0};
  if (!next(t)) throw InputError(source, place(lines.number()), "no vertex and face counts");
  if (t.size() != 3 || !parse_count(t[0], count_limit(bytes), counts[0]) ||
      !parse_count(t[1], count_limit(bytes), counts[1]) ||
      !parse_count(t[2], kMaxCount, counts[2])) {
    throw InputError(source, place(lines.number()),
                     "expected the counts 'vertices faces edges' (whole numbers, no more than the "
                     "file's size)");
  }
  const std::uint64_t vertex_count = counts[0], face_count = counts[1];
  for (std::uint64_t v = 0; v < vertex_count; ++v) {
    const std::string what = "vertex " + std::to_string(v);
    if (!next(t)) {
      throw InputError(source, place(lines.number()),
                       "the file ends after " + std::to_string(v) + " of " +
                           std::to_string(vertex_count) + " vertices");
    }
    const std::size_t numbers = normals ? 6 : 3;
    if (t.size() < numbers) {
      throw InputError(source, place(lines.number()),
                       what + " has fewer than " + std::to_string(numbers) +
                           (normals ? " numbers (position and normal)" : " coordinates"));
    }
    for (std::size_t k = 0; k < 3; ++k) check_coordinate(source, lines.number(), what, t[k]);
    for (std::size_t k = 3; k < numbers; ++k) {
      if (!is_decimal(t[k]))
        throw InputError(source, place(lines.number()),
                         what + ": normal " + shown(t[k]) + " is not a number");
    }
  }
  for (std::uint64_t f = 0; f < face_count; ++f) {
    const std::string what = "face " + std::to_string(f);
    if (!next(t)) {
      throw InputError(source, place(lines.number()),
                       "the file ends after " + std::to_string(f) + " of " +
                           std::to_string(face_count) + " faces");
    }
    std::uint64_t corners = 0;
    if (!parse_count(t[0], t.size() - 1, corners) || t.size() - 1 - corners > (colours ? 4u : 0u)) {
      throw InputError(source, place(lines.number()),
                       what + " is not 'n i1 ... in' with n vertex indices on its line" +
                           (colours ? " (and at most a colour)" : ""));
    }
    for (std::uint64_t k = 1; k <= corners; ++k) {
      std::uint64_t index = 0;
      if (!parse_count(t[k], kMaxCount, index) || index >= vertex_count) {
        throw InputError(source, place(lines.number()),
                         what + " refers to a vertex index that does not exist (" + shown(t[k]) +
                             ", " + std::to_string(vertex_count) + " vertices)");
      }
    }
  }
}

// --- PLY

struct PlyType {
  std::string_view name;
  int bytes;
  bool is_float;
};
constexpr std::array<PlyType, 16> kPlyTypes = {{{"char", 1, false},
                                                {"int8", 1, false},
                                                {"uchar", 1, false},
                                                {"uint8", 1, false},
                                                {"short", 2, false},
                                                {"int16", 2, false},
                                                {"ushort", 2, false},
                                                {"uint16", 2, false},
                                                {"int", 4, false},
                                                {"int32", 4, false},
                                                {"uint", 4, false},
                                                {"uint32", 4, false},
                                                {"float", 4, true},
                                                {"float32", 4, true},
                                                {"double", 8, true},
                                                {"float64", 8, true}}};

const PlyType* ply_type(std::string_view name) {
  for (const PlyType& type : kPlyTypes) {
    if (type.name == name) return &type;
  }
  return nullptr;
}

enum class PlyRole { kCoordinate, kAttribute, kColour, kOther, kIndices };

struct PlyProperty {
  std::string name;
  const PlyType* type = nullptr;        // of the value, or of a list's entries
  const PlyType* count_type = nullptr;  // a list's length; nullptr for a scalar
  PlyRole role = PlyRole::kOther;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  bool ascii = false;
  bool big_endian = false;
  std::vector<PlyElement> elements;
  long vertex_count = -1;
  std::size_t data_begin = 0;  // the byte after the end_header line
  std::size_t end_line = 0;    // its number
};

bool is_colour(std::string_view name) {
  for (std::string_view c :
       {"red", "green", "blue", "alpha", "diffuse_red", "diffuse_green", "diffuse_blue"}) {
    if (name == c) return true;
  }
  return false;
}

PlyRole vertex_role(std::string_view name) {
  if (name == "x" || name == "y" || name == "z") return PlyRole::kCoordinate;
  for (std::string_view a : {"nx", "ny", "nz", "u", "v", "s", "t"}) {
    if (name == a) return PlyRole::kAttribute;
  }
  return is_colour(name) ? PlyRole::kColour : PlyRole::kOther;
}

// The end of the last token of a line (where OpenMesh's stream is after reading it).
std::size_t last_token_end(std::size_t line_begin, std::string_view line) {
  std::size_t n = line.size();
  while (n > 0 && is_space(line[n - 1])) --n;
  return line_begin + n;
}

PlyHeader check_ply_header(const std::string& source, const std::string& bytes) {
  PlyHeader header;
  Lines lines(bytes);
  std::string_view line;
  if (!lines.next(line) || line != "ply") {
    throw InputError(source, place(1), "not a PLY file (it does not start with 'ply')");
  }
  auto t = lines.next(line) ? tokens(line) : std::vector<std::string_view>{};
  // OpenMesh reads the version into a float: one it cannot hold leaves its stream failed and its
  // header loop waiting for end_header for ever.
  if (t.size() != 3 || t[0] != "format" || !is_decimal(t[2]) ||
      !(std::abs(std::strtod(std::string(t[2]).c_str(), nullptr)) <=
        std::numeric_limits<float>::max()) ||
      (t[1] != "ascii" && t[1] != "binary_little_endian" && t[1] != "binary_big_endian")) {
    throw InputError(source, place(2),
                     "expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
  }
  header.ascii = t[1] == "ascii";
  header.big_endian = t[1] == "binary_big_endian";
  std::size_t reader_at = last_token_end(lines.begin(), line);  // OpenMesh's streamPos
  bool has_indices = false;
  while (lines.next(line)) {
    if (lines.next_begin() == bytes.size() && bytes.back() != '\n') break;  // a cut line
    t = tokens(line);
    if (t.empty()) continue;
    const std::string_view keyword = t[0];
    if (keyword == "end_header") {
      if (t.size() != 1) fail(source, lines.number(), "expected 'end_header' alone on its line");
      header.data_begin = lines.next_begin();
      header.end_line = lines.number();
      if (!header.ascii) {
        // OpenMesh seeks to 12 bytes ("\nend_header\n") after where it stood, 14 with CRLF.
        const bool crlf = reader_at + 1 < bytes.size() && bytes[reader_at] == '\r' &&
                          bytes[reader_at + 1] == '\n';
        const std::size_t reader_data = reader_at + (crlf ? 14 : 12);
        if (reader_data != header.data_begin) {
          fail(source, lines.number(),
               "binary data would be read from byte " + std::to_string(reader_data) + ", not " +
                   std::to_string(header.data_begin) +
                   " (OpenMesh: no comment, blank line or trailing space right before end_header, "
                   "and one kind of line end)");
        }
      }
      for (const PlyElement& e : header.elements) {
        if (e.name == "vertex") header.vertex_count = static_cast<long>(e.count);
      }
      return header;
    }
    if (keyword == "comment") {
      reader_at = lines.next_begin();
      continue;
    }
    reader_at = last_token_end(lines.begin(), line);
    if (keyword == "obj_info") {
      for (std::size_t k = 1; k < t.size(); ++k) {
        if (t[k] == "comment" || t[k] == "element" || t[k] == "property" || t[k] == "end_header")
          fail(source, lines.number(),
               "obj_info holds the keyword " + shown(t[k]) + " (OpenMesh reads it as one)");
      }
    } else if (keyword == "element") {
      PlyElement element;
      if (t.size() != 3 || !parse_count(t[2], count_limit(bytes), element.count)) {
        fail(source, lines.number(),
             "expected 'element <name> <count>' (a count no larger than the file's size)");
      }
      element.name = std::string(t[1]);
      for (const PlyElement& e : header.elements) {
        if (e.name == element.name && (e.name == "vertex" || e.name == "face"))
          fail(source, lines.number(), "a second " + shown(e.name) + " element");
      }
      header.elements.push_back(std::move(element));
    } else if (keyword == "property") {
      if (header.elements.empty()) fail(source, lines.number(), "a property before any element");
      PlyElement& element = header.elements.back();
      PlyProperty property;
      if (t.size() >= 2 && t[1] == "list") {
        if (t.size() != 5)
          fail(source, lines.number(), "expected 'property list <count type> <type> <name>'");
        property.name = std::string(t[4]);
        property.count_type = ply_type(t[2]);
        property.type = ply_type(t[3]);
        property.role = PlyRole::kIndices;
        if (element.name != "face" ||
            (property.name != "vertex_indices" && property.name != "vertex_index") || has_indices) {
          fail(source, lines.number(),
               "list property " + shown(property.name) + " of element " + shown(element.name) +
                   ": only one face vertex_indices list is supported (OpenMesh misreads others)");
        }
        if (property.count_type == nullptr ||
            !(t[2] == "uchar" || t[2] == "uint8" || t[2] == "uint16" || t[2] == "int")) {
          fail(source, lines.number(),
               "list count type " + shown(t[2]) +
                   " is not supported (OpenMesh reads uchar, uint8, uint16 and int)");
        }
        if (property.type == nullptr || property.type->is_float)
          fail(source, lines.number(),
               "vertex indices of type " + shown(t[3]) + ": expected an integer type");
        has_indices = true;
      } else {
        if (t.size() != 3) fail(source, lines.number(), "expected 'property <type> <name>'");
        property.name = std::string(t[2]);
        property.type = ply_type(t[1]);
        if (property.type == nullptr)
          fail(source, lines.number(), "unknown property type " + shown(t[1]));
        if (ply_type(t[2]) != nullptr)
          fail(source, lines.number(),
               "a property named like a type (" + shown(property.name) + ")");
        property.role = element.name == "vertex" ? vertex_role(property.name)
                        : element.name == "face" && is_colour(property.name) ? PlyRole::kColour
                                                                             : PlyRole::kOther;
        // OpenMesh reads positions, normals and texture coordinates in binary as float or double
        // only, colours as float or integers: another type would shift every later value.
        const bool coordinate_like =
            property.role == PlyRole::kCoordinate || property.role == PlyRole::kAttribute;
        if (!header.ascii && coordinate_like && !property.type->is_float) {
          fail(source, lines.number(),
               "vertex property " + shown(property.name) + " of type " + shown(t[1]) +
                   ": expected float or double");
        }
        if (property.role == PlyRole::kColour && property.type->bytes == 8)
          fail(source, lines.number(),
               "colour property " + shown(property.name) + " of type double is not supported");
      }
      element.properties.push_back(std::move(property));
    } else {
      fail(source, lines.number(), "unknown PLY header line " + shown(keyword));
    }
  }
  throw InputError(source, "", "PLY header has no end_header line (file truncated?)");
}

// The elements OpenMesh reads: up to the face element, or all when there is none.
std::size_t elements_read(const PlyHeader& header) {
  for (std::size_t e = 0; e < header.elements.size(); ++e) {
    if (header.elements[e].name == "face") return e + 1;
  }
  return header.elements.size();
}

[[noreturn]] void ply_ends(const std::string& source, const std::string& where,
                           const PlyElement& element, std::uint64_t record) {
  throw InputError(source, where,
                   "malformed PLY file: the data ends inside element " + shown(element.name) +
                       " (record " + std::to_string(record) + " of " +
                       std::to_string(element.count) + ")");
}

void check_ply_binary(const std::string& source, const std::string& bytes,
                      const PlyHeader& header) {
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  std::uint64_t at = header.data_begin;
  for (std::size_t e = 0; e < elements_read(header); ++e) {
    const PlyElement& element = header.elements[e];
    for (std::uint64_t r = 0; r < element.count; ++r) {
      const std::string record = "byte " + std::to_string(at);
      for (const PlyProperty& p : element.properties) {
        if (p.count_type == nullptr) {
          at += static_cast<std::uint64_t>(p.type->bytes);
          if (at > bytes.size()) ply_ends(source, record, element, r);
          continue;
        }
        const int size = p.count_type->bytes;
        if (at + static_cast<std::uint64_t>(size) > bytes.size())
          ply_ends(source, record, element, r);
        std::uint32_t length = 0;  // as OpenMesh reads it: an int's bits as unsigned
        for (int k = 0; k < size; ++k) {
          const int shift = 8 * (header.big_endian ? size - 1 - k : k);
          length |= static_cast<std::uint32_t>(data[at + static_cast<std::uint64_t>(k)]) << shift;
        }
        at += static_cast<std::uint64_t>(size) +
              static_cast<std::uint64_t>(length) * static_cast<std::uint64_t>(p.type->bytes);
        if (at > bytes.size()) ply_ends(source, record, element, r);
      }
    }
  }
}

// Ascii data as OpenMesh reads it: whitespace-separated tokens, each a whole number of the kind
// it reads (a float for positions, normals and texture coordinates, the declared kind for
// colours and list lengths and indices).
void check_ply_ascii(const std::string& source, const std::string& bytes, const PlyHeader& header) {
  std::size_t at = header.data_begin;
  std::size_t line = header.end_line + 1;  // of the last token read
  auto next = [&](std::string_view& token) {
    std::size_t token_line = line;
    while (at < bytes.size() && is_space(bytes[at])) token_line += bytes[at++] == '\n' ? 1 : 0;
    const std::size_t start = at;
    while (at < bytes.size() && !is_space(bytes[at])) ++at;
    token = std::string_view(bytes).substr(start, at - start);
    if (!token.empty()) line = token_line;
    return !token.empty();
  };
  std::string_view token;
  for (std::size_t e = 0; e < elements_read(header); ++e) {
    const PlyElement& element = header.elements[e];
    for (std::uint64_t r = 0; r < element.count; ++r) {
      const std::string what = element.name + " " + std::to_string(r);
      for (const PlyProperty& p : element.properties) {
        if (!next(token)) ply_ends(source, place(line), element, r);
        if (p.role == PlyRole::kCoordinate) {
          check_coordinate(source, line, what, token);
        } else if (p.role == PlyRole::kAttribute) {
          if (!is_decimal(token))
            throw InputError(source, place(line),
                             what + ": " + p.name + " " + shown(token) + " is not a number");
        } else if (p.role == PlyRole::kColour) {
          long long ignored = 0;
          if (p.type->is_float ? !is_decimal(token) : !parse_integer(token, ignored))
            throw InputError(source, place(line),
                             what + ": " + p.name + " " + shown(token) +
                                 " is not a number of type " + std::string(p.type->name));
        } else if (p.role == PlyRole::kIndices) {
          std::uint64_t length = 0;
          if (!parse_count(token, count_limit(bytes), length))
            throw InputError(source, place(line),
                             what + ": " + shown(token) + " is not a list length");
          for (std::uint64_t k = 0; k < length; ++k) {
            std::uint64_t index = 0;
            if (!next(token)) ply_ends(source, place(line), element, r);
            if (!parse_count(token, kMaxCount, index))
              throw InputError(source, place(line),
                               what + ": vertex index " + shown(token) + " is not a whole number");
          }
        }
      }
    }
  }
}

// --- STL

// Binary STL is 80 header bytes, a triangle count, 50 bytes per triangle. OpenMesh takes any
// file whose size does not match for ascii, so a truncated binary STL is caught here.
void check_stl(const std::string& source, const std::string& bytes) {
  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);  // little endian, as is the host (x86/ARM)
    if (84 + 50 * static_cast<std::uint64_t>(count) == bytes.size()) return;
  }
  std::size_t start = 0;
  while (start < bytes.size() && is_space(bytes[start])) ++start;
  if (text::lowercase(bytes.substr(start, 5)) != "solid") {
    std::string detail = "not an ascii STL (no 'solid') and not a complete binary STL";
    if (bytes.size() >= 84) {
      std::uint32_t count = 0;
      std::memcpy(&count, bytes.data() + 80, 4);
      detail += ": the header declares " + std::to_string(count) + " triangles, i.e. " +
                std::to_string(84 + 50 * static_cast<std::uint64_t>(count)) +
                " bytes, but the file has " + std::to_string(bytes.size()) + " (truncated?)";
    }
    throw InputError(source, "", detail);
  }
  Lines lines(bytes);
  std::string_view line;
  std::size_t corner = 0;
  while (lines.next(line)) {
    const auto t = tokens(line);
    if (t.empty() || text::lowercase(t[0]) != "vertex") continue;
    const std::string what =
        "facet " + std::to_string(corner / 3) + " vertex " + std::to_string(corner % 3);
    if (t.size() < 4)
      throw InputError(source, place(lines.number()), what + " has fewer than 3 coordinates");
    for (int k = 1; k <= 3; ++k) check_coordinate(source, lines.number(), what, t[k]);
    ++corner;
  }
}

}  // namespace

MeshFileFacts check_mesh_file(const std::string& source, MeshFileFormat format,
                              const std::string& bytes) {
  MeshFileFacts facts;
  switch (format) {
    case MeshFileFormat::kPly: {
      const PlyHeader header = check_ply_header(source, bytes);
      if (header.ascii) {
        check_ply_ascii(source, bytes, header);
      } else {
        check_ply_binary(source, bytes, header);
      }
      facts.ply_vertex_count = header.vertex_count;
      break;
    }
    case MeshFileFormat::kObj:
      check_obj(source, bytes);
      break;
    case MeshFileFormat::kStl:
      check_stl(source, bytes);
      break;
    case MeshFileFormat::kOff:
      check_off(source, bytes);
      break;
  }
  return facts;
}

}  // namespace glovebake
