#include "exporter/write_mesh.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/file_name.h"

namespace glovebake {
namespace {

struct WriteTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3f;
  using Normal = OpenMesh::Vec3f;
  using Color = OpenMesh::Vec4f;  // written as bytes (k / 255 here): OpenMesh's PLY reader
                                  // reads colours as bytes anyway
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<WriteTraits>;

constexpr std::streamsize kFloatDigits = 9;  // enough for any float to read back bit-exact

// TriangleMesh colours are linear; files conventionally hold 8-bit sRGB (alpha stays linear).
std::uint8_t linear_to_srgb_byte(float linear) {
  const double x = std::clamp(static_cast<double>(linear), 0.0, 1.0);
  const double s = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
  return static_cast<std::uint8_t>(std::lround(s * 255.0));
}

std::uint8_t unit_to_byte(float value) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(value, 0.0f, 1.0f) * 255.0f));
}

OmMesh::VertexHandle add_vertex(OmMesh& om, const TriangleMesh& mesh, std::uint32_t i,
                                float scale) {
  const Eigen::Vector3f p = mesh.positions_mm[i] * scale;
  OmMesh::VertexHandle vh = om.add_vertex(OmMesh::Point(p.x(), p.y(), p.z()));
  if (!mesh.normals.empty()) {
    const Eigen::Vector3f& n = mesh.normals[i];
    om.set_normal(vh, OmMesh::Normal(n.x(), n.y(), n.z()));
  }
  if (!mesh.colors.empty()) {
    const Eigen::Vector4f& c = mesh.colors[i];
    auto unit = [](std::uint8_t k) { return static_cast<float>(k) / 255.0f; };
    om.set_color(vh,
                 OmMesh::Color(unit(linear_to_srgb_byte(c.x())), unit(linear_to_srgb_byte(c.y())),
                               unit(linear_to_srgb_byte(c.z())), unit(unit_to_byte(c.w()))));
  }
  if (!mesh.uvs.empty()) {
    const Eigen::Vector2f& t = mesh.uvs[i];
    om.set_texcoord2D(vh, OmMesh::TexCoord2D(t.x(), t.y()));
  }
  return vh;
}

// OpenMesh's half-edge structure refuses triangles on a non-manifold edge or vertex (and with a
// repeated index); those get their own copies of their three vertices, so nothing is dropped.
OmMesh to_openmesh(const TriangleMesh& mesh, double mm_to_units) {
  const std::size_t n = mesh.vertex_count();
  assert(mesh.normals.empty() || mesh.normals.size() == n);
  assert(mesh.uvs.empty() || mesh.uvs.size() == n);
  assert(mesh.colors.empty() || mesh.colors.size() == n);
  OmMesh om;
  if (!mesh.normals.empty()) om.request_vertex_normals();
  if (!mesh.colors.empty()) om.request_vertex_colors();
  if (!mesh.uvs.empty()) om.request_vertex_texcoords2D();
  const auto scale = static_cast<float>(mm_to_units);
  std::vector<OmMesh::VertexHandle> handles;
  handles.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i) handles.push_back(add_vertex(om, mesh, i, scale));
  for (const auto& t : mesh.triangles) {
    assert(t[0] < n && t[1] < n && t[2] < n);
    OmMesh::FaceHandle fh;
    if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) {
      fh = om.add_face(handles[t[0]], handles[t[1]], handles[t[2]]);
    }
    if (!fh.is_valid()) {
      om.add_face(add_vertex(om, mesh, t[0], scale), add_vertex(om, mesh, t[1], scale),
                  add_vertex(om, mesh, t[2], scale));
    }
  }
  return om;
}

// Silences OpenMesh while writing: add_face complaints on a complex edge, "[OBJWriter] : write
// file" log lines. Nothing it would say there is for the user.
class QuietOpenMesh {
 public:
  QuietOpenMesh() {
    err_enabled_ = omerr().is_enabled();
    log_enabled_ = omlog().is_enabled();
    out_enabled_ = omout().is_enabled();
    omerr().disable();
    omlog().disable();
    omout().disable();
  }
  ~QuietOpenMesh() {
    if (err_enabled_) omerr().enable();
    if (log_enabled_) omlog().enable();
    if (out_enabled_) omout().enable();
  }
  QuietOpenMesh(const QuietOpenMesh&) = delete;
  QuietOpenMesh& operator=(const QuietOpenMesh&) = delete;

 private:
  bool err_enabled_ = true;
  bool log_enabled_ = true;
  bool out_enabled_ = true;
};

// The shortest decimal text that reads back as exactly `value`.
void append_float(std::string& out, float value) {
  std::array<char, 32> text{};
  const auto end = std::to_chars(text.data(), text.data() + text.size(), value).ptr;
  out.append(text.data(), end);
}

void append_floats(std::string& out, const char* tag, std::initializer_list<float> values) {
  out += tag;
  for (float v : values) {
    out += ' ';
    append_float(out, v);
  }
  out += '\n';
}

// A posed part moved into the file's frame: positions scaled and rotated, normals rotated.
struct PartFrame {
  Eigen::Matrix3f rotation;
  float scale;
  Eigen::Vector3f position(const Eigen::Vector3f& mm) const { return scale * (rotation * mm); }
  Eigen::Vector3f normal(const Eigen::Vector3f& n) const { return rotation * n; }
};

void write_obj_parts(std::ostream& out, std::span<const std::string> names,
                     std::span<const TriangleMesh> meshes, const PartFrame& frame,
                     const std::string& description) {
  const SharedAttributes shared = shared_attributes(meshes);  // OBJ has no colours
  const bool normals = shared.normals, uvs = shared.uvs;
  out << "# glovebake posed hand: " << description << "\n";
  std::string text;
  std::size_t base = 1;  // OBJ indices are 1-based and count over the whole file
  for (std::size_t n = 0; n < meshes.size(); ++n) {
    const TriangleMesh& m = meshes[n];
    if (m.vertex_count() == 0) continue;
    text += "o " + names[n] + "\ng " + names[n] + "\n";
    for (const Eigen::Vector3f& p : m.positions_mm) {
      const Eigen::Vector3f v = frame.position(p);
      append_floats(text, "v", {v.x(), v.y(), v.z()});
    }
    if (uvs) {
      for (const Eigen::Vector2f& t : m.uvs) append_floats(text, "vt", {t.x(), t.y()});
    }
    if (normals) {
      for (const Eigen::Vector3f& nv : m.normals) {
        const Eigen::Vector3f v = frame.normal(nv);
        append_floats(text, "vn", {v.x(), v.y(), v.z()});
      }
    }
    for (const auto& t : m.triangles) {
      text += 'f';
      for (std::uint32_t i : t) {
        const std::string index = std::to_string(base + i);
        text += ' ' + index;
        if (uvs || normals) text += '/' + (uvs ? index : std::string());
        if (normals) text += '/' + index;
      }
      text += '\n';
    }
    base += m.vertex_count();
    out << text;
    text.clear();
  }
}

template <typename T>
void append_binary(std::string& out, T value) {
  static_assert(std::endian::native == std::endian::little, "PLY output assumes little endian");
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

void write_ply_parts(std::ostream& out, std::span<const std::string> names,
                     std::span<const TriangleMesh> meshes, const PartFrame& frame,
                     const std::string& description) {
  const auto [normals, uvs, colors] = shared_attributes(meshes);
  std::size_t vertices = 0, faces = 0;
  for (const TriangleMesh& m : meshes) vertices += m.vertex_count(), faces += m.triangles.size();
  std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment glovebake posed hand: " + description + "\n";
  for (std::size_t n = 0; n < meshes.size(); ++n) {
    if (meshes[n].vertex_count() > 0)
      header += "comment segment " + std::to_string(n) + " " + names[n] + "\n";
  }
  header += "element vertex " + std::to_string(vertices) +
            "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) header += "property float nx\nproperty float ny\nproperty float nz\n";
  if (uvs) header += "property float s\nproperty float t\n";
  if (colors) {
    header +=
        "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n";
  }
  header += "element face " + std::to_string(faces) +
            "\nproperty list uchar uint vertex_indices\nproperty ushort segment\nend_header\n";
  out << header;
  std::string body;
  for (const TriangleMesh& m : meshes) {
    for (std::size_t i = 0; i < m.vertex_count(); ++i) {
      const Eigen::Vector3f p = frame.position(m.positions_mm[i]);
      for (float v : {p.x(), p.y(), p.z()}) append_binary(body, v);
      if (normals) {
        const Eigen::Vector3f nv = frame.normal(m.normals[i]);
        for (float v : {nv.x(), nv.y(), nv.z()}) append_binary(body, v);
      }
      if (uvs) append_binary(body, m.uvs[i].x()), append_binary(body, m.uvs[i].y());
      if (colors) {
        const Eigen::Vector4f& c = m.colors[i];
        for (float v : {c.x(), c.y(), c.z()}) append_binary(body, linear_to_srgb_byte(v));
        append_binary(body, unit_to_byte(c.w()));
      }
    }
  }
  std::uint32_t base = 0;
  for (std::size_t n = 0; n < meshes.size(); ++n) {
    for (const auto& t : meshes[n].triangles) {
      append_binary(body, std::uint8_t{3});
      for (std::uint32_t i : t) append_binary(body, base + i);
      append_binary(body, static_cast<std::uint16_t>(n));
    }
    base += static_cast<std::uint32_t>(meshes[n].vertex_count());
  }
  out.write(body.data(), static_cast<std::streamsize>(body.size()));
}

}  // namespace

void write_segment_meshes(const std::filesystem::path& path, std::span<const std::string> names,
                          std::span<const TriangleMesh> meshes, const MeshLayout& layout) {
  assert(names.size() == meshes.size());
  const std::string ext = lower_extension(path);
  if (ext != ".obj" && ext != ".ply") {
    throw OutputError(path.string(),
                      "unknown posed-hand extension '" + ext + "' (expected .obj or .ply)");
  }
  const PartFrame frame{layout.axes.cast<float>(), static_cast<float>(layout.mm_to_units)};
  AtomicFile file(path, ext == ".ply");
  if (ext == ".obj") {
    write_obj_parts(file.stream(), names, meshes, frame, layout.description);
  } else {
    write_ply_parts(file.stream(), names, meshes, frame, layout.description);
  }
  file.commit();
}

void write_mesh(const std::filesystem::path& path, const TriangleMesh& mesh, double mm_to_units) {
  const std::string ext = lower_extension(path);
  OpenMesh::IO::Options options;
  bool binary = false;
  if (ext == ".ply") {
    binary = true;
    options += OpenMesh::IO::Options::Binary;
    options += OpenMesh::IO::Options::LSB;
  } else if (ext == ".stl") {
    binary = true;
    options += OpenMesh::IO::Options::Binary;
  } else if (ext != ".obj" && ext != ".off") {
    throw OutputError(path.string(),
                      "unknown mesh extension '" + ext + "' (expected .ply, .obj, .stl or .off)");
  }
  if (ext != ".stl") {
    if (!mesh.normals.empty()) options += OpenMesh::IO::Options::VertexNormal;
    if (!mesh.uvs.empty()) options += OpenMesh::IO::Options::VertexTexCoord;
    if (!mesh.colors.empty() && ext != ".obj") {
      options += OpenMesh::IO::Options::VertexColor;
      options += OpenMesh::IO::Options::ColorAlpha;
    }
  }

  QuietOpenMesh quiet;
  OmMesh om = to_openmesh(mesh, mm_to_units);
  if (ext == ".stl") {
    om.request_face_normals();
    om.update_face_normals();
  }
  AtomicFile file(path, binary);
  if (!OpenMesh::IO::write_mesh(om, file.stream(), ext, options, kFloatDigits)) {
    throw OutputError(path.string(), "OpenMesh could not write the " + ext.substr(1) + " file");
  }
  file.commit();
}

}  // namespace glovebake
