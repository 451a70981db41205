#include "importers/read_mesh.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <tuple>

#include "core/errors.h"

namespace glovebake {
namespace {

struct ReadTraits : OpenMesh::DefaultTraits {
  using Color = OpenMesh::Vec4f;
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<ReadTraits>;

enum class Format { kPly, kObj, kStl, kOff };

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// OpenMesh reports problems on its own omerr()/omlog() streams (std::cerr by default). While a
// read runs they go into a buffer instead, so the user sees our InputError and nothing else.
// The streams are process-wide, hence the lock.
class CapturedOpenMeshMessages {
 public:
  CapturedOpenMeshMessages() : lock_(mutex()) {
    omerr().connect(text_);
    omlog().connect(text_);
    omout().connect(text_);
    err_had_cerr_ = omerr().disconnect(std::cerr);
    log_had_cerr_ = omlog().disconnect(std::cerr);
    out_had_cout_ = omout().disconnect(std::cout);
  }
  ~CapturedOpenMeshMessages() {
    omerr().flush();
    omlog().flush();
    omout().flush();
    if (err_had_cerr_) omerr().connect(std::cerr);
    if (log_had_cerr_) omlog().connect(std::cerr);
    if (out_had_cout_) omout().connect(std::cout);
    omerr().disconnect(text_);
    omlog().disconnect(text_);
    omout().disconnect(text_);
  }
  CapturedOpenMeshMessages(const CapturedOpenMeshMessages&) = delete;
  CapturedOpenMeshMessages& operator=(const CapturedOpenMeshMessages&) = delete;

  std::string text() {
    omerr().flush();
    omlog().flush();
    omout().flush();
    return text_.str();
  }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  std::ostringstream text_;
  bool err_had_cerr_ = false;
  bool log_had_cerr_ = false;
  bool out_had_cout_ = false;
};

std::string first_line(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
  return line;
}

// --- Pre-checks on the raw bytes: OpenMesh's ascii readers stop (or skip a vertex) at a number
// they cannot parse, which would shift every later index; so non-finite or non-numeric
// coordinates are found here first, with their line.

class Lines {
 public:
  explicit Lines(const std::string& bytes) : bytes_(bytes) {}
  // Next line without its terminator; false at the end.
  bool next(std::string_view& line) {
    if (pos_ >= bytes_.size()) return false;
    std::size_t end = bytes_.find('\n', pos_);
    if (end == std::string::npos) end = bytes_.size();
    line = std::string_view(bytes_).substr(pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = end + 1;
    ++number_;
    return true;
  }
  std::size_t number() const { return number_; }

 private:
  const std::string& bytes_;
  std::size_t pos_ = 0;
  std::size_t number_ = 0;
};

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    std::size_t start = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

// Throws unless `token` is a number that is finite as a float.
void check_coordinate(const std::string& source, std::size_t line, const std::string& what,
                      std::string_view token) {
  const std::string text(token);
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  const std::string place = "line " + std::to_string(line);
  if (end == text.c_str() || *end != '\0') {
    throw InputError(source, place, what + ": coordinate '" + text + "' is not a number");
  }
  if (!std::isfinite(value) || std::abs(value) > std::numeric_limits<float>::max()) {
    throw InputError(source, place, what + " has a non-finite coordinate '" + text + "'");
  }
}

void check_obj_text(const std::string& source, const std::string& bytes) {
  Lines lines(bytes);
  std::string_view line;
  std::size_t vertex = 0;
  while (lines.next(line)) {
    const auto t = tokens(line);
    if (t.empty() || t[0] != "v") continue;
    const std::string what = "vertex " + std::to_string(vertex);
    if (t.size() < 4) {
      throw InputError(source, "line " + std::to_string(lines.number()),
                       what + " has fewer than 3 coordinates");
    }
    for (int k = 1; k <= 3; ++k) check_coordinate(source, lines.number(), what, t[k]);
    ++vertex;
  }
}

// OFF: keyword (maybe with the counts on the same line), counts, then one vertex per line.
void check_off_text(const std::string& source, const std::string& bytes) {
  Lines lines(bytes);
  std::string_view line;
  std::vector<std::string_view> header;
  bool keyword_seen = false;
  long vertex_count = -1;
  long vertex = 0;
  while (lines.next(line)) {
    auto t = tokens(line);
    if (t.empty()) continue;
    if (keyword_seen && line.find('#') != std::string_view::npos) {
      throw InputError(source, "line " + std::to_string(lines.number()),
                       "comments ('#') in OFF files are not supported (OpenMesh misreads them)");
    }
    if (!keyword_seen) {
      keyword_seen = true;
      const std::string keyword = lower(std::string(t[0]));
      if (keyword.size() < 3 || keyword.compare(keyword.size() - 3, 3, "off") != 0) {
        throw InputError(source, "line " + std::to_string(lines.number()),
                         "OFF file does not start with the OFF keyword");
      }
      if (t.size() > 1 && lower(std::string(t[1])) == "binary") return;  // binary OFF
      t.erase(t.begin());
      if (t.empty()) continue;
    }
    if (vertex_count < 0) {
      vertex_count = std::strtol(std::string(t[0]).c_str(), nullptr, 10);
      continue;
    }
    if (vertex >= vertex_count) return;
    const std::string what = "vertex " + std::to_string(vertex);
    if (t.size() < 3) {
      throw InputError(source, "line " + std::to_string(lines.number()),
                       what + " has fewer than 3 coordinates");
    }
    for (int k = 0; k < 3; ++k) check_coordinate(source, lines.number(), what, t[k]);
    ++vertex;
  }
}

struct PlyHeader {
  bool ascii = false;
  long vertex_count = -1;
  std::size_t vertex_first_line = 0;  // 0-based data line of vertex 0 (ascii)
  std::vector<int> xyz_columns;       // column of x, y, z in a vertex line (ascii)
  std::size_t end_line = 0;           // line number of end_header
};

PlyHeader parse_ply_header(const std::string& source, const std::string& bytes) {
  PlyHeader header;
  Lines lines(bytes);
  std::string_view line;
  std::string element;
  std::size_t lines_before = 0;  // data lines of the elements before the current one
  int column = 0;
  bool in_vertex = false;
  std::vector<int> xyz(3, -1);
  if (!lines.next(line) || line != "ply") {
    throw InputError(source, "line 1", "not a PLY file (it does not start with 'ply')");
  }
  while (lines.next(line)) {
    const auto t = tokens(line);
    if (t.empty()) continue;
    if (t[0] == "format" && t.size() > 1) header.ascii = t[1] == "ascii";
    if (t[0] == "element" && t.size() > 2) {
      const long count = std::strtol(std::string(t[2]).c_str(), nullptr, 10);
      in_vertex = t[1] == "vertex";
      if (in_vertex) {
        header.vertex_count = count;
        header.vertex_first_line = lines_before;
      }
      lines_before += static_cast<std::size_t>(std::max(count, 0L));
      column = 0;
    }
    if (t[0] == "property" && t.size() > 2) {
      if (in_vertex) {
        const std::string_view name = t.back();
        if (name == "x") xyz[0] = column;
        if (name == "y") xyz[1] = column;
        if (name == "z") xyz[2] = column;
      }
      ++column;
    }
    if (t[0] == "end_header") {
      header.end_line = lines.number();
      if (std::count(xyz.begin(), xyz.end(), -1) == 0) header.xyz_columns = xyz;
      return header;
    }
  }
  throw InputError(source, "", "PLY header has no end_header line (file truncated?)");
}

void check_ply_text(const std::string& source, const std::string& bytes, const PlyHeader& header) {
  if (!header.ascii || header.xyz_columns.empty() || header.vertex_count <= 0) return;
  Lines lines(bytes);
  std::string_view line;
  while (lines.number() < header.end_line + header.vertex_first_line && lines.next(line)) {
  }
  for (long vertex = 0; vertex < header.vertex_count; ++vertex) {
    if (!lines.next(line)) return;  // truncation: OpenMesh reports it
    const auto t = tokens(line);
    const std::string what = "vertex " + std::to_string(vertex);
    for (int column : header.xyz_columns) {
      if (column >= static_cast<int>(t.size())) {
        throw InputError(source, "line " + std::to_string(lines.number()),
                         what + " has too few values");
      }
      check_coordinate(source, lines.number(), what, t[column]);
    }
  }
}

// Binary STL is 80 header bytes, a triangle count, 50 bytes per triangle. OpenMesh takes any
// file whose size does not match for ascii, so a truncated binary STL is caught here.
void check_stl_bytes(const std::string& source, const std::string& bytes) {
  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);  // little endian, as is the host (x86/ARM)
    if (84 + 50 * static_cast<std::uint64_t>(count) == bytes.size()) return;
  }
  std::size_t start = 0;
  while (start < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[start]))) ++start;
  if (lower(bytes.substr(start, 5)) != "solid") {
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
    if (t.empty() || lower(std::string(t[0])) != "vertex") continue;
    const std::string what =
        "facet " + std::to_string(corner / 3) + " vertex " + std::to_string(corner % 3);
    if (t.size() < 4) {
      throw InputError(source, "line " + std::to_string(lines.number()),
                       what + " has fewer than 3 coordinates");
    }
    for (int k = 1; k <= 3; ++k) check_coordinate(source, lines.number(), what, t[k]);
    ++corner;
  }
}

// --- Conversion from OpenMesh.

// Files hold 8-bit sRGB-encoded colours (the PLY/OFF convention); TriangleMesh holds linear.
float srgb_byte_to_linear(std::uint8_t k) {
  const double c = k / 255.0;
  return static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

Eigen::Vector4f color_from_file(const OpenMesh::Vec4f& c) {
  // OpenMesh hands over 8-bit channels as k / 255; recover k so the sRGB decode is exact.
  auto byte = [](float v) {
    return static_cast<std::uint8_t>(std::clamp(std::lround(v * 255.0f), 0L, 255L));
  };
  return {srgb_byte_to_linear(byte(c[0])), srgb_byte_to_linear(byte(c[1])),
          srgb_byte_to_linear(byte(c[2])), static_cast<float>(byte(c[3])) / 255.0f};
}

Eigen::Vector3f unit_normal(const std::string& source, std::size_t vertex,
                            const OpenMesh::Vec3f& n) {
  Eigen::Vector3f v(n[0], n[1], n[2]);
  const float length = v.norm();
  if (!std::isfinite(length) || length == 0.0f) {
    throw InputError(
        source, "", "vertex " + std::to_string(vertex) + " has a zero-length or non-finite normal");
  }
  if (std::abs(length - 1.0f) > 1e-5f) v /= length;  // unit normals pass through bit-exact
  return v;
}

std::string format_name(Format format) {
  switch (format) {
    case Format::kPly:
      return "PLY";
    case Format::kObj:
      return "OBJ";
    case Format::kStl:
      return "STL";
    case Format::kOff:
      return "OFF";
  }
  return "";
}

}  // namespace

TriangleMesh read_mesh(const std::filesystem::path& path, double units_to_mm) {
  const std::string source = path.string();
  const std::string ext = lower(path.extension().string());
  Format format;
  if (ext == ".ply") {
    format = Format::kPly;
  } else if (ext == ".obj") {
    format = Format::kObj;
  } else if (ext == ".stl") {
    format = Format::kStl;
  } else if (ext == ".off") {
    format = Format::kOff;
  } else {
    throw InputError(source, "",
                     "unknown mesh extension '" + ext + "' (expected .ply, .obj, .stl or .off)");
  }
  const std::string name = format_name(format);

  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw InputError(source, "",
                     std::filesystem::exists(path, error) ? "not a regular file" : "no such file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(source, "", std::string("cannot open: ") + std::strerror(errno));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(source, "", "read error");
  if (bytes.empty()) throw InputError(source, "", "empty file");

  PlyHeader ply;
  switch (format) {
    case Format::kPly:
      ply = parse_ply_header(source, bytes);
      check_ply_text(source, bytes, ply);
      break;
    case Format::kObj:
      check_obj_text(source, bytes);
      break;
    case Format::kStl:
      check_stl_bytes(source, bytes);
      break;
    case Format::kOff:
      check_off_text(source, bytes);
      break;
  }

  OmMesh om;
  om.request_vertex_normals();
  om.request_vertex_colors();
  om.request_vertex_texcoords2D();
  om.request_halfedge_texcoords2D();
  om.request_halfedge_normals();
  om.request_face_texture_index();
  OpenMesh::IO::Options options;
  options += OpenMesh::IO::Options::VertexNormal;
  options += OpenMesh::IO::Options::VertexTexCoord;
  if (format != Format::kObj) {
    options += OpenMesh::IO::Options::VertexColor;
    options += OpenMesh::IO::Options::ColorAlpha;
  } else {
    options += OpenMesh::IO::Options::FaceTexCoord;  // per-corner vt, and the mtl's map_Kd
  }
  bool ok = false;
  std::string messages;
  {
    CapturedOpenMeshMessages captured;
    ok = OpenMesh::IO::read_mesh(om, source, options);
    messages = captured.text();
  }
  const std::string said =
      first_line(messages).empty() ? "" : " (OpenMesh: " + first_line(messages) + ")";
  if (!ok) throw InputError(source, "", "malformed " + name + " file" + said);
  if (messages.find("invalid vertex index") != std::string::npos) {
    throw InputError(
        source, "",
        "malformed " + name + " file: a face refers to a vertex index that does not exist");
  }
  if (format == Format::kPly && ply.vertex_count >= 0 &&
      om.n_vertices() < static_cast<std::size_t>(ply.vertex_count)) {
    throw InputError(source, "",
                     "malformed PLY file: the header declares " + std::to_string(ply.vertex_count) +
                         " vertices, " + std::to_string(om.n_vertices()) + " could be read" + said);
  }
  if (om.n_vertices() == 0) throw InputError(source, "", name + " file has no vertices");
  if (om.n_faces() == 0) throw InputError(source, "", name + " file has no faces" + said);

  // Which attributes the file really had: STL has none, OBJ no vertex colours. (OpenMesh leaves
  // the flags it does not handle as requested, so they are not trusted for STL.)
  const bool has_normals = format != Format::kStl && options.vertex_has_normal();
  const bool has_colors =
      (format == Format::kPly || format == Format::kOff) && options.vertex_has_color();
  const bool has_uvs = format != Format::kStl && options.vertex_has_texcoord();
  // OBJ gives normals and uvs per face corner; a vertex with several becomes several vertices.
  const bool per_corner = format == Format::kObj && (has_uvs || has_normals);
  const bool corner_uvs = per_corner && has_uvs && options.face_has_texcoord();

  TriangleMesh mesh;
  auto add_vertex = [&](OmMesh::VertexHandle vh, OmMesh::HalfedgeHandle corner) {
    const std::size_t index = mesh.positions_mm.size();
    const OmMesh::Point& p = om.point(vh);
    const Eigen::Vector3f mm = (Eigen::Vector3d(p[0], p[1], p[2]) * units_to_mm).cast<float>();
    if (!mm.allFinite()) {
      throw InputError(source, "",
                       "vertex " + std::to_string(vh.idx()) +
                           " has a non-finite coordinate (or overflows a float in mm)");
    }
    mesh.positions_mm.push_back(mm);
    if (has_normals) {
      const OpenMesh::Vec3f& n = corner.is_valid() ? om.normal(corner) : om.normal(vh);
      mesh.normals.push_back(unit_normal(source, vh.idx(), n));
    }
    if (has_uvs) {
      const OpenMesh::Vec2f& t = corner_uvs ? om.texcoord2D(corner) : om.texcoord2D(vh);
      if (!std::isfinite(t[0]) || !std::isfinite(t[1])) {
        throw InputError(
            source, "",
            "vertex " + std::to_string(vh.idx()) + " has a non-finite texture coordinate");
      }
      mesh.uvs.emplace_back(t[0], t[1]);
    }
    if (has_colors) {
      // Alpha comes through even though OpenMesh does not flag it (ColorAlpha); without alpha
      // in the file its importer makes the colour opaque.
      mesh.colors.push_back(color_from_file(om.color(vh)));
    }
    return static_cast<std::uint32_t>(index);
  };

  mesh.triangles.reserve(om.n_faces());
  if (!per_corner) {
    mesh.positions_mm.reserve(om.n_vertices());
    for (OmMesh::VertexHandle vh : om.vertices()) add_vertex(vh, OmMesh::HalfedgeHandle());
    for (OmMesh::FaceHandle fh : om.faces()) {
      std::array<std::uint32_t, 3> t{};
      int k = 0;
      for (OmMesh::VertexHandle vh : om.fv_range(fh)) t[k++] = static_cast<std::uint32_t>(vh.idx());
      mesh.triangles.push_back(t);
    }
  } else {
    // Key: OpenMesh vertex plus the corner's attribute bits, so equal corners share a vertex.
    std::map<std::tuple<int, std::array<float, 5>>, std::uint32_t> corners;
    for (OmMesh::FaceHandle fh : om.faces()) {
      std::array<std::uint32_t, 3> t{};
      int k = 0;
      for (OmMesh::HalfedgeHandle heh : om.fh_range(fh)) {
        const OmMesh::VertexHandle vh = om.to_vertex_handle(heh);
        std::array<float, 5> key{};
        if (has_normals) {
          const auto& n = om.normal(heh);
          key[0] = n[0], key[1] = n[1], key[2] = n[2];
        }
        if (corner_uvs) key[3] = om.texcoord2D(heh)[0], key[4] = om.texcoord2D(heh)[1];
        auto [it, inserted] = corners.try_emplace({vh.idx(), key}, 0);
        if (inserted) it->second = add_vertex(vh, heh);
        t[k++] = it->second;
      }
      mesh.triangles.push_back(t);
    }
  }

  // OBJ texture: OpenMesh reads the mtllib's map_Kd into the "TextureMapping" mesh property
  // (texture id -> file name as written) and tags faces with the id.
  if (format == Format::kObj) {
    OpenMesh::MPropHandleT<std::map<int, std::string>> mapping;
    if (om.get_property_handle(mapping, "TextureMapping")) {
      std::set<std::string> used;
      for (OmMesh::FaceHandle fh : om.faces()) {
        auto it = om.property(mapping).find(om.texture_index(fh));
        if (it != om.property(mapping).end()) used.insert(it->second);
      }
      if (used.size() > 1) {
        throw InputError(source, "",
                         "faces use " + std::to_string(used.size()) +
                             " textures (map_Kd); a segment mesh may have one");
      }
      if (used.size() == 1) {
        const std::filesystem::path texture =
            (path.parent_path() / *used.begin()).lexically_normal();
        if (!std::filesystem::is_regular_file(texture, error)) {
          throw InputError(
              source, "",
              "texture '" + *used.begin() + "' (map_Kd) not found at " + texture.string());
        }
        mesh.texture_path = texture.string();
      }
    }
  }
  return mesh;
}

}  // namespace glovebake
