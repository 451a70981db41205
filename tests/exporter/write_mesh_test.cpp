#include "exporter/write_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include "core/errors.h"
#include "importers/read_mesh.h"

namespace glovebake {
namespace {

class WriteMeshTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device seed;
    dir_ = std::filesystem::temp_directory_path() /
           ("glovebake-write-mesh-" + std::to_string(seed()) + std::to_string(seed()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path file(const std::string& name) const { return dir_ / name; }
  std::size_t files_in_dir() const {
    return static_cast<std::size_t>(std::distance(std::filesystem::directory_iterator(dir_),
                                                  std::filesystem::directory_iterator()));
  }
  std::filesystem::path dir_;
};

// The sRGB decode of an 8-bit value, as files store colours.
float srgb_byte(int k) {
  const double c = k / 255.0;
  return static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

// A tetrahedron with awkward float coordinates and every attribute.
TriangleMesh tetrahedron() {
  TriangleMesh mesh;
  mesh.positions_mm = {{0.1f, -12.345f, 3.3e-3f},
                       {101.7f, 0.0f, -0.2f},
                       {1.0f / 3.0f, 77.77f, 5.5f},
                       {-8.125f, 4.0f, 63.0001f}};
  mesh.triangles = {{{0, 2, 1}}, {{0, 1, 3}}, {{1, 2, 3}}, {{0, 3, 2}}};
  mesh.normals = {{0.0f, 0.0f, 1.0f}, {1.0f, 0.0f, 0.0f}, {0.0f, -1.0f, 0.0f}, {0.6f, 0.8f, 0.0f}};
  mesh.uvs = {{0.0f, 0.0f}, {0.125f, 0.9f}, {1.0f / 7.0f, 0.5f}, {1.0f, 1.0f}};
  mesh.colors = {{srgb_byte(255), srgb_byte(0), srgb_byte(0), 1.0f},
                 {srgb_byte(0), srgb_byte(128), srgb_byte(0), 128 / 255.0f},
                 {srgb_byte(1), srgb_byte(2), srgb_byte(254), 0.0f},
                 {srgb_byte(77), srgb_byte(200), srgb_byte(33), 40 / 255.0f}};
  return mesh;
}

// Corner by corner: the same positions (exactly) and, when `attributes`, normals and uvs.
void expect_same_corners(const TriangleMesh& written, const TriangleMesh& read, bool normals,
                         bool uvs, bool colors) {
  ASSERT_EQ(read.triangles.size(), written.triangles.size());
  for (std::size_t f = 0; f < written.triangles.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t w = written.triangles[f][k];
      const std::uint32_t r = read.triangles[f][k];
      ASSERT_LT(r, read.vertex_count());
      EXPECT_EQ(read.positions_mm[r], written.positions_mm[w]) << "triangle " << f;
      if (normals) {
        EXPECT_EQ(read.normals[r], written.normals[w]) << "triangle " << f;
      }
      if (uvs) {
        EXPECT_EQ(read.uvs[r], written.uvs[w]) << "triangle " << f;
      }
      if (colors) {
        EXPECT_EQ(read.colors[r], written.colors[w]) << "triangle " << f;
      }
    }
  }
}

TEST_F(WriteMeshTest, PlyRoundTripIsExactWithAllAttributes) {
  const TriangleMesh mesh = tetrahedron();
  write_mesh(file("t.ply"), mesh);
  std::ifstream in(file("t.ply"), std::ios::binary);
  std::string header(300, '\0');
  in.read(header.data(), 300);
  EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);

  const TriangleMesh back = read_mesh(file("t.ply"));
  EXPECT_EQ(back.positions_mm, mesh.positions_mm);
  EXPECT_EQ(back.normals, mesh.normals);
  EXPECT_EQ(back.uvs, mesh.uvs);
  EXPECT_EQ(back.colors, mesh.colors);
  EXPECT_EQ(back.triangles, mesh.triangles);
}

TEST_F(WriteMeshTest, OffRoundTripIsExactWithAllAttributes) {
  const TriangleMesh mesh = tetrahedron();
  write_mesh(file("t.off"), mesh);
  const TriangleMesh back = read_mesh(file("t.off"));
  EXPECT_EQ(back.positions_mm, mesh.positions_mm);
  EXPECT_EQ(back.normals, mesh.normals);
  EXPECT_EQ(back.uvs, mesh.uvs);
  EXPECT_EQ(back.colors, mesh.colors);
  EXPECT_EQ(back.triangles, mesh.triangles);
}

TEST_F(WriteMeshTest, ObjRoundTripKeepsPositionsNormalsAndUvsNotColours) {
  const TriangleMesh mesh = tetrahedron();
  write_mesh(file("t.obj"), mesh);
  const TriangleMesh back = read_mesh(file("t.obj"));
  EXPECT_EQ(back.vertex_count(), mesh.vertex_count());
  EXPECT_TRUE(back.colors.empty());
  ASSERT_EQ(back.normals.size(), back.vertex_count());
  ASSERT_EQ(back.uvs.size(), back.vertex_count());
  expect_same_corners(mesh, back, true, true, false);
}

TEST_F(WriteMeshTest, StlRoundTripKeepsExactPositionsOnly) {
  const TriangleMesh mesh = tetrahedron();
  write_mesh(file("t.stl"), mesh);
  EXPECT_EQ(std::filesystem::file_size(file("t.stl")), 84u + 50u * 4u);  // binary STL
  const TriangleMesh back = read_mesh(file("t.stl"));
  EXPECT_EQ(back.vertex_count(), 4u);  // OpenMesh welds the corners again
  EXPECT_TRUE(back.normals.empty());
  EXPECT_TRUE(back.uvs.empty());
  EXPECT_TRUE(back.colors.empty());
  expect_same_corners(mesh, back, false, false, false);
}

TEST_F(WriteMeshTest, PositionsOnlyMeshWritesNoAttributes) {
  TriangleMesh mesh = tetrahedron();
  mesh.normals.clear();
  mesh.uvs.clear();
  mesh.colors.clear();
  for (const char* name : {"p.ply", "p.off", "p.obj"}) {
    write_mesh(file(name), mesh);
    const TriangleMesh back = read_mesh(file(name));
    EXPECT_TRUE(back.normals.empty()) << name;
    EXPECT_TRUE(back.uvs.empty()) << name;
    EXPECT_TRUE(back.colors.empty()) << name;
    EXPECT_EQ(back.positions_mm, mesh.positions_mm) << name;
    EXPECT_EQ(back.triangles, mesh.triangles) << name;
  }
}

TEST_F(WriteMeshTest, ScalesToUnitsAndBack) {
  const TriangleMesh mesh = tetrahedron();
  write_mesh(file("m.ply"), mesh, 0.001);
  const TriangleMesh metres = read_mesh(file("m.ply"));
  EXPECT_NEAR(metres.positions_mm[1].x(), 0.1017f, 1e-7f);
  const TriangleMesh back = read_mesh(file("m.ply"), 1000.0);
  for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
    EXPECT_TRUE(back.positions_mm[i].isApprox(mesh.positions_mm[i], 1e-6f)) << i;
  }
}

TEST_F(WriteMeshTest, NonManifoldTrianglesAreNotDropped) {
  // Three triangles on one edge: OpenMesh cannot hold the third on the shared vertices.
  TriangleMesh mesh;
  mesh.positions_mm = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  mesh.triangles = {{{0, 1, 2}}, {{1, 0, 3}}, {{0, 1, 4}}};
  ::testing::internal::CaptureStderr();
  write_mesh(file("nm.ply"), mesh);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  const TriangleMesh back = read_mesh(file("nm.ply"));
  expect_same_corners(mesh, back, false, false, false);
}

TEST_F(WriteMeshTest, UnknownExtensionThrowsAndLeavesNothing) {
  EXPECT_THROW(write_mesh(file("t.fbx"), tetrahedron()), OutputError);
  EXPECT_EQ(files_in_dir(), 0u);
}

TEST_F(WriteMeshTest, MissingFolderThrowsOutputError) {
  EXPECT_THROW(write_mesh(file("no/such/dir/t.ply"), tetrahedron()), OutputError);
}

TEST_F(WriteMeshTest, LeavesNoTemporaryBehindAndReplacesAtomically) {
  write_mesh(file("t.PLY"), tetrahedron());  // extension case does not matter
  write_mesh(file("t.PLY"), tetrahedron());
  EXPECT_EQ(files_in_dir(), 1u);
  EXPECT_EQ(read_mesh(file("t.PLY")).vertex_count(), 4u);
}

// Two tetrahedra named "palm" and "thumb_1" with an empty segment between them.
struct Parts {
  std::vector<std::string> names{"palm", "empty", "thumb_1"};
  std::vector<TriangleMesh> meshes;
  Parts() {
    meshes.push_back(tetrahedron());
    meshes.emplace_back();
    TriangleMesh second = tetrahedron();
    for (Eigen::Vector3f& p : second.positions_mm) p += Eigen::Vector3f(200.5f, -3.25f, 1.0f);
    meshes.push_back(second);
  }
  // Both parts merged, as a reader of the file without parts sees them.
  TriangleMesh merged() const {
    TriangleMesh out = meshes[0];
    const auto offset = static_cast<std::uint32_t>(out.vertex_count());
    for (const Eigen::Vector3f& p : meshes[2].positions_mm) out.positions_mm.push_back(p);
    out.normals.insert(out.normals.end(), meshes[2].normals.begin(), meshes[2].normals.end());
    out.uvs.insert(out.uvs.end(), meshes[2].uvs.begin(), meshes[2].uvs.end());
    out.colors.insert(out.colors.end(), meshes[2].colors.begin(), meshes[2].colors.end());
    for (const auto& t : meshes[2].triangles)
      out.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    return out;
  }
};

// The rig frame in mm. (Not `{1.0, {}, …}`: an Eigen matrix from `{}` is uninitialised.)
MeshLayout millimetres() {
  MeshLayout layout;
  layout.description = "units mm";
  return layout;
}

std::string read_file_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST_F(WriteMeshTest, ObjHasAnObjectAndGroupPerSegmentAndReadsBackExactly) {
  const Parts parts;
  write_segment_meshes(file("hand.obj"), parts.names, parts.meshes, millimetres());
  const std::string text = read_file_text(file("hand.obj"));
  EXPECT_EQ(text.rfind("# glovebake posed hand: units mm\n", 0), 0u) << text;
  const std::size_t palm = text.find("\no palm\ng palm\nv ");
  const std::size_t thumb = text.find("\no thumb_1\ng thumb_1\nv ");
  EXPECT_NE(palm, std::string::npos) << text;
  EXPECT_NE(thumb, std::string::npos) << text;
  EXPECT_LT(palm, thumb);
  EXPECT_EQ(text.find("empty"), std::string::npos);  // no part for a segment without a mesh
  // The second part's faces index the file's vertices after the first part's four.
  EXPECT_NE(text.find("\nf 5/5/5 7/7/7 6/6/6\n"), std::string::npos) << text;
  const TriangleMesh back = read_mesh(file("hand.obj"));
  expect_same_corners(parts.merged(), back, true, true, false);
}

TEST_F(WriteMeshTest, PlyFacesCarryTheirSegmentAndReadBackExactly) {
  const Parts parts;
  write_segment_meshes(file("hand.ply"), parts.names, parts.meshes, millimetres());
  const std::string bytes = read_file_text(file("hand.ply"));
  const std::string end = "end_header\n";
  const std::size_t body = bytes.find(end) + end.size();
  const std::string header = bytes.substr(0, body);
  for (const char* line :
       {"format binary_little_endian 1.0\n", "comment glovebake posed hand: units mm\n",
        "comment segment 0 palm\n", "comment segment 2 thumb_1\n", "element vertex 8\n",
        "element face 8\nproperty list uchar uint vertex_indices\nproperty ushort segment\n"}) {
    EXPECT_NE(header.find(line), std::string::npos) << line << " in\n" << header;
  }
  EXPECT_EQ(header.find("segment 1"), std::string::npos) << header;
  // Vertices: x y z nx ny nz s t (float) r g b a (uchar) = 36 bytes; faces 1 + 12 + 2 bytes.
  ASSERT_EQ(bytes.size(), body + 8 * 36 + 8 * 15);
  for (std::size_t f = 0; f < 8; ++f) {
    std::uint16_t segment = 0;
    std::memcpy(&segment, bytes.data() + body + 8 * 36 + f * 15 + 13, 2);
    EXPECT_EQ(segment, f < 4 ? 0 : 2) << "face " << f;
  }
  const TriangleMesh back = read_mesh(file("hand.ply"));
  const TriangleMesh merged = parts.merged();
  EXPECT_EQ(back.positions_mm, merged.positions_mm);
  EXPECT_EQ(back.normals, merged.normals);
  EXPECT_EQ(back.uvs, merged.uvs);
  EXPECT_EQ(back.colors, merged.colors);
  EXPECT_EQ(back.triangles, merged.triangles);
}

// Metres, +Y up from a +Z up rig: x' = 0.001 (x, z, -y); normals turned alike.
TEST_F(WriteMeshTest, SegmentMeshesAreScaledAndTurnedIntoTheFilesAxes) {
  const Parts parts;
  Eigen::Matrix3d y_up;
  y_up << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  for (const char* name : {"m.obj", "m.ply"}) {
    SCOPED_TRACE(name);
    write_segment_meshes(file(name), parts.names, parts.meshes, {0.001, y_up, "units m, +Y up"});
    const TriangleMesh back = read_mesh(file(name));
    const TriangleMesh merged = parts.merged();
    ASSERT_EQ(back.triangles.size(), merged.triangles.size());
    for (std::size_t f = 0; f < merged.triangles.size(); ++f) {
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3f& p = merged.positions_mm[merged.triangles[f][k]];
        const Eigen::Vector3f& n = merged.normals[merged.triangles[f][k]];
        const Eigen::Vector3f& got = back.positions_mm[back.triangles[f][k]];
        const Eigen::Vector3f& got_normal = back.normals[back.triangles[f][k]];
        EXPECT_EQ(got, Eigen::Vector3f(0.001f * p.x(), 0.001f * p.z(), -0.001f * p.y()));
        EXPECT_EQ(got_normal, Eigen::Vector3f(n.x(), n.z(), -n.y()));
      }
    }
  }
}

TEST_F(WriteMeshTest, SegmentMeshesRefuseOtherFormatsAndLeaveNothing) {
  const Parts parts;
  EXPECT_THROW(write_segment_meshes(file("hand.stl"), parts.names, parts.meshes, {}), OutputError);
  EXPECT_THROW(write_segment_meshes(file("no/such/dir/hand.obj"), parts.names, parts.meshes, {}),
               OutputError);
  EXPECT_EQ(files_in_dir(), 0u);
}

}  // namespace
}  // namespace glovebake
