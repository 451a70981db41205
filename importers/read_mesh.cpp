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
#include "core/file_name.h"
#include "core/input_file.h"
#include "importers/check_mesh_file.h"

namespace glovebake {
namespace {

struct ReadTraits : OpenMesh::DefaultTraits {
  using Color = OpenMesh::Vec4f;
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<ReadTraits>;

using Format = MeshFileFormat;

// OpenMesh reports problems on its own omerr()/omlog()/omout() streams (std::cerr / std::cout by
// default). While a read runs they go into a buffer instead, so the user sees our InputError and
// nothing else. The streams are process-wide, hence the lock. They are rerouted once, through a
// sink per stream that passes text on to the standard stream outside reads: OpenMesh's
// disconnect() drops the target object its connect() allocated without deleting it (OpenMesh 9.0,
// Core/System/mostream.hh), so connecting and disconnecting around every read leaked six small
// objects per mesh (and made libFuzzer give up its leak check after every input).
class OpenMeshSink {
 public:
  // multiplex_target<OpenMeshSink> hands over each flushed piece of text with this.
  friend OpenMeshSink& operator<<(OpenMeshSink& sink, const std::string& text) {
    if (sink.capture_ != nullptr) {
      *sink.capture_ << text;
    } else if (sink.fallback_ != nullptr) {
      *sink.fallback_ << text;
    }
    return sink;
  }

  std::ostream* fallback_ = nullptr;  // the standard stream OpenMesh wrote to, if it did
  std::ostringstream* capture_ = nullptr;
};

class CapturedOpenMeshMessages {
 public:
  CapturedOpenMeshMessages() : lock_(streams().mutex) {
    for (OpenMeshSink* sink : {&streams().err, &streams().log, &streams().out})
      sink->capture_ = &text_;
  }
  ~CapturedOpenMeshMessages() {
    flush();
    for (OpenMeshSink* sink : {&streams().err, &streams().log, &streams().out})
      sink->capture_ = nullptr;
  }
  CapturedOpenMeshMessages(const CapturedOpenMeshMessages&) = delete;
  CapturedOpenMeshMessages& operator=(const CapturedOpenMeshMessages&) = delete;

  std::string text() {
    flush();
    return text_.str();
  }

 private:
  struct Streams {
    Streams() {
      err.fallback_ = omerr().disconnect(std::cerr) ? &std::cerr : nullptr;
      log.fallback_ = omlog().disconnect(std::cerr) ? &std::cerr : nullptr;
      out.fallback_ = omout().disconnect(std::cout) ? &std::cout : nullptr;
      omerr().connect(err);
      omlog().connect(log);
      omout().connect(out);
    }
    std::mutex mutex;
    OpenMeshSink err, log, out;
  };
  // Never destroyed: OpenMesh's streams keep a reference to the sinks until the process ends.
  static Streams& streams() {
    static Streams* const all = new Streams;
    return *all;
  }
  static void flush() {
    omerr().flush();
    omlog().flush();
    omout().flush();
  }

  std::lock_guard<std::mutex> lock_;
  std::ostringstream text_;
};

std::string first_line(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
  return line;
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
  // The length in double: in float the squares of components near 1e-20 or 1e20 underflow or
  // overflow, and the "normalised" normal came out far from unit length (a fuzz finding).
  const Eigen::Vector3d d(n[0], n[1], n[2]);
  const double length = d.norm();
  if (!std::isfinite(length) || length == 0.0) {
    throw InputError(
        source, "", "vertex " + std::to_string(vertex) + " has a zero-length or non-finite normal");
  }
  if (std::abs(length - 1.0) <= 1e-5) return {n[0], n[1], n[2]};  // unit normals pass bit-exact
  return (d / length).cast<float>();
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
  const std::string ext = lower_extension(path);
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

  check_input_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(source, "", std::string("cannot open: ") + std::strerror(errno));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(source, "", "read error");
  if (bytes.empty()) throw InputError(source, "", "empty file");

  const MeshFileFacts facts = check_mesh_file(source, format, bytes);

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
  if (format == Format::kPly && facts.ply_vertex_count >= 0 &&
      om.n_vertices() < static_cast<std::size_t>(facts.ply_vertex_count)) {
    throw InputError(source, "",
                     "malformed PLY file: the header declares " +
                         std::to_string(facts.ply_vertex_count) + " vertices, " +
                         std::to_string(om.n_vertices()) + " could be read" + said);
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
        std::error_code error;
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
