#include "exporter/write_mesh.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <algorithm>
#include <cassert>
#include <cctype>
#include <cmath>
#include <string>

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

}  // namespace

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
