#include "importers/read_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include "core/errors.h"
#include "exporter/write_mesh.h"
#include "tests/test_data.h"

namespace glovebake {
namespace {

class ReadMeshTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device seed;
    dir_ = std::filesystem::temp_directory_path() /
           ("glovebake-read-mesh-" + std::to_string(seed()) + std::to_string(seed()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path write(const std::string& name, const std::string& bytes) const {
    const std::filesystem::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }
  std::string slurp(const std::filesystem::path& path) const {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

  // Expects InputError naming `path`, with `needle` in its detail, and nothing on stderr.
  void expect_input_error(const std::filesystem::path& path, const std::string& needle,
                          const std::string& place = "") const {
    ::testing::internal::CaptureStderr();
    try {
      read_mesh(path);
      ::testing::internal::GetCapturedStderr();
      ADD_FAILURE() << "no InputError for " << path;
    } catch (const InputError& e) {
      const std::string err = ::testing::internal::GetCapturedStderr();
      EXPECT_EQ(e.source(), path.string());
      EXPECT_NE(e.detail().find(needle), std::string::npos) << e.what();
      if (!place.empty()) {
        EXPECT_EQ(e.place(), place) << e.what();
      }
      EXPECT_EQ(err, "") << "OpenMesh printed to stderr";
    }
  }

  std::filesystem::path dir_;
};

TriangleMesh tetrahedron() {
  TriangleMesh mesh;
  mesh.positions_mm = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, 0, 10}};
  mesh.triangles = {{{0, 2, 1}}, {{0, 1, 3}}, {{1, 2, 3}}, {{0, 3, 2}}};
  return mesh;
}

struct PhalanxExpectation {
  const char* file;
  std::size_t vertices;
  std::size_t triangles;
  float long_axis_mm;  // extent along y, the bone's axis in these files
};

TEST_F(ReadMeshTest, RealBinaryStlPhalangesInMetres) {
  for (const PhalanxExpectation& e : {PhalanxExpectation{"2distph.stl", 1105, 2206, 15.64f},
                                      PhalanxExpectation{"2midph.stl", 1002, 2000, 23.738f},
                                      PhalanxExpectation{"2proxph.stl", 2563, 5122, 40.866f}}) {
    const TriangleMesh mesh =
        read_mesh(testing::test_data("meshes/" + std::string(e.file)), 1000.0);
    EXPECT_EQ(mesh.vertex_count(), e.vertices) << e.file;
    EXPECT_EQ(mesh.triangles.size(), e.triangles) << e.file;
    EXPECT_EQ(
        mesh.triangles.size(),
        (std::filesystem::file_size(testing::test_data("meshes/" + std::string(e.file))) - 84) /
            50);
    EXPECT_TRUE(mesh.normals.empty() && mesh.uvs.empty() && mesh.colors.empty());
    Eigen::Vector3f lo = mesh.positions_mm[0], hi = lo;
    for (const auto& p : mesh.positions_mm) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const Eigen::Vector3f extent = hi - lo;
    EXPECT_NEAR(extent.y(), e.long_axis_mm, 0.01f) << e.file;
    // A finger bone: a few mm thick, 1-5 cm long, near the origin of the hand model.
    EXPECT_GT(extent.x(), 3.0f);
    EXPECT_LT(extent.x(), 20.0f);
    EXPECT_GT(extent.z(), 3.0f);
    EXPECT_LT(extent.z(), 20.0f);
    EXPECT_GT(extent.y(), extent.x());
    EXPECT_LT(hi.y(), 0.0f);
    EXPECT_GT(lo.y(), -60.0f);
  }
  // The same file in its own units is a thousand times smaller.
  const TriangleMesh metres = read_mesh(testing::test_data("meshes/2distph.stl"));
  const TriangleMesh mm = read_mesh(testing::test_data("meshes/2distph.stl"), 1000.0);
  EXPECT_NEAR(metres.positions_mm[7].x() * 1000.0f, mm.positions_mm[7].x(), 1e-4f);
}

TEST_F(ReadMeshTest, AsciiPlyWithColoursAndStTexcoordsAndAQuad) {
  const auto path = write("quad.ply",
                          "ply\nformat ascii 1.0\ncomment hi\nelement vertex 4\n"
                          "property float x\nproperty float y\nproperty float z\n"
                          "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                          "property float s\nproperty float t\n"
                          "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                          "0 0 0 255 0 0 0 0\n2 0 0 0 128 0 1 0\n2 2 0 0 0 255 1 1\n"
                          "0 2 0 188 188 188 0 1\n4 0 1 2 3\n");
  const TriangleMesh mesh = read_mesh(path, 10.0);
  ASSERT_EQ(mesh.vertex_count(), 4u);
  ASSERT_EQ(mesh.triangles.size(), 2u);  // the quad, triangulated
  EXPECT_EQ(mesh.positions_mm[2], Eigen::Vector3f(20, 20, 0));
  EXPECT_TRUE(mesh.normals.empty());
  ASSERT_EQ(mesh.uvs.size(), 4u);
  EXPECT_EQ(mesh.uvs[1], Eigen::Vector2f(1, 0));
  ASSERT_EQ(mesh.colors.size(), 4u);
  EXPECT_EQ(mesh.colors[0], Eigen::Vector4f(1, 0, 0, 1));  // no alpha in the file: opaque
  EXPECT_NEAR(mesh.colors[1].y(), 0.2158605f, 1e-6f);      // sRGB 128 decoded to linear
  EXPECT_NEAR(mesh.colors[3].x(), 0.5028865f, 1e-6f);      // sRGB 188
  for (const auto& t : mesh.triangles) {
    for (std::uint32_t v : t) EXPECT_LT(v, 4u);
  }
}

TEST_F(ReadMeshTest, ObjSplitsVerticesAtUvSeamsAndFindsTheTexture) {
  std::filesystem::create_directories(dir_ / "tex");
  write("tex/skin.png", "not really a png");
  write("skin.mtl", "newmtl skin\nKd 1 1 1\nmap_Kd tex/skin.png\n");
  const auto path = write("seam.obj",
                          "mtllib skin.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                          "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\nvn 0 0 2\n"
                          "usemtl skin\nf 1/1/1 2/2/1 3/3/1\nf 1/5/1 3/3/1 4/4/1\n");
  const TriangleMesh mesh = read_mesh(path);
  ASSERT_EQ(mesh.triangles.size(), 2u);
  EXPECT_EQ(mesh.vertex_count(), 5u);  // vertex 1 has two uvs
  ASSERT_EQ(mesh.uvs.size(), 5u);
  ASSERT_EQ(mesh.normals.size(), 5u);
  for (const auto& n : mesh.normals) EXPECT_EQ(n, Eigen::Vector3f(0, 0, 1));  // normalised
  EXPECT_EQ(mesh.positions_mm[mesh.triangles[0][0]], mesh.positions_mm[mesh.triangles[1][0]]);
  EXPECT_EQ(mesh.uvs[mesh.triangles[0][0]], Eigen::Vector2f(0, 0));
  EXPECT_EQ(mesh.uvs[mesh.triangles[1][0]], Eigen::Vector2f(0.5f, 0.5f));
  EXPECT_EQ(mesh.texture_path, (dir_ / "tex" / "skin.png").string());

  std::filesystem::remove(dir_ / "tex" / "skin.png");
  expect_input_error(path, "map_Kd");
}

TEST_F(ReadMeshTest, OffQuadIsTriangulated) {
  const auto path = write("q.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  const TriangleMesh mesh = read_mesh(path);
  EXPECT_EQ(mesh.vertex_count(), 4u);
  EXPECT_EQ(mesh.triangles.size(), 2u);
  // OpenMesh's OFF reader misreads comment lines, so they are refused rather than misread.
  expect_input_error(write("c.off", "OFF\n# a comment\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                     "comments", "line 2");
}

TEST_F(ReadMeshTest, MissingFileAndUnknownExtension) {
  expect_input_error(dir_ / "missing.ply", "no such file");
  expect_input_error(write("mesh.fbx", "whatever"), "unknown mesh extension");
  expect_input_error(dir_, "unknown mesh extension");
}

TEST_F(ReadMeshTest, EmptyFilesOfEveryFormat) {
  for (const char* name : {"e.ply", "e.stl", "e.obj", "e.off"}) {
    expect_input_error(write(name, ""), "empty file");
  }
}

TEST_F(ReadMeshTest, GarbageBytes) {
  std::mt19937 random(42);
  std::string garbage(3000, '\0');
  for (char& c : garbage) c = static_cast<char>(random());
  expect_input_error(write("g.ply", garbage), "not a PLY file", "line 1");
  expect_input_error(write("g.stl", garbage), "not a complete binary STL");
  expect_input_error(write("g.obj", garbage), "no vertices");
  expect_input_error(write("g.off", garbage), "OFF keyword", "line 1");
}

TEST_F(ReadMeshTest, TruncatedBinaryPlyAndStl) {
  write_mesh(dir_ / "t.ply", tetrahedron());
  write_mesh(dir_ / "t.stl", tetrahedron());
  const std::string ply = slurp(dir_ / "t.ply");
  const std::string stl = slurp(dir_ / "t.stl");
  ASSERT_EQ(read_mesh(dir_ / "t.ply").triangles.size(), 4u);
  expect_input_error(write("cut-faces.ply", ply.substr(0, ply.size() - 5)), "malformed PLY");
  expect_input_error(write("cut-vertices.ply", ply.substr(0, ply.find("end_header") + 20)),
                     "malformed PLY");
  expect_input_error(write("cut-header.ply", ply.substr(0, 40)), "end_header");
  expect_input_error(write("cut.stl", stl.substr(0, stl.size() - 10)),
                     "declares 4 triangles, i.e. 284 bytes, but the file has 274");
  expect_input_error(write("short.stl", stl.substr(0, 50)), "not a complete binary STL");
}

TEST_F(ReadMeshTest, FaceIndexOutOfRange) {
  expect_input_error(write("bad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 7\nf 1 2 3\n"),
                     "vertex index that does not exist");
  expect_input_error(write("bad.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 9\n"),
                     "vertex index that does not exist");
  expect_input_error(write("neg.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 -9\n"),
                     "vertex index that does not exist");
}

TEST_F(ReadMeshTest, NonFiniteCoordinates) {
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  expect_input_error(write("nan.ply", header + "0 0 0\n1 0 0\n0 nan 0\n3 0 1 2\n"),
                     "vertex 2 has a non-finite coordinate 'nan'", "line 12");
  expect_input_error(write("text.ply", header + "0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n"),
                     "vertex 1: coordinate 'zero' is not a number", "line 11");
  expect_input_error(write("inf.obj", "v 0 0 0\nv 1 0 0\nv 1 -inf 0\nf 1 2 3\n"),
                     "vertex 2 has a non-finite coordinate '-inf'", "line 3");
  expect_input_error(write("big.off", "OFF\n3 1 0\n0 0 0\n1e39 0 0\n0 1 0\n3 0 1 2\n"),
                     "vertex 1 has a non-finite coordinate '1e39'", "line 4");
  expect_input_error(write("nan.stl",
                           "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                           "vertex 1 0 0\nvertex 0 NaN 0\nendloop\nendfacet\nendsolid x\n"),
                     "facet 0 vertex 2 has a non-finite coordinate", "line 6");

  // Binary files carry NaN as bits: caught after reading, naming the vertex.
  TriangleMesh mesh = tetrahedron();
  mesh.positions_mm[3].z() = std::numeric_limits<float>::quiet_NaN();
  write_mesh(dir_ / "nan-binary.ply", mesh);
  expect_input_error(dir_ / "nan-binary.ply", "vertex 3 has a non-finite coordinate");
  // Finite in metres, too large for a float in millimetres.
  mesh.positions_mm[3].z() = 1e36f;
  write_mesh(dir_ / "huge.ply", mesh);
  EXPECT_NO_THROW(read_mesh(dir_ / "huge.ply"));
  EXPECT_THROW(read_mesh(dir_ / "huge.ply", 1000.0), InputError);
}

TEST_F(ReadMeshTest, NoFaces) {
  expect_input_error(write("points.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\n"), "no faces");
  expect_input_error(write("points.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n"), "no faces");
}

// Fuzz findings (fuzz_read_mesh_*, tests/fuzz): files that crashed OpenMesh, made it write
// outside its arrays, allocate gigabytes or loop for ever. Each is the input the fuzzer found
// (or its trigger cut out of it) and is kept in tests/fuzz/corpus/read_mesh_<format>/finding-*.

TEST_F(ReadMeshTest, FuzzOffWithoutCountsIsRefusedNotReserved) {
  // OpenMesh reserved for the uninitialised counts: malloc(2159135108).
  expect_input_error(write("finding-no-counts.off", "OFF"), "no vertex and face counts", "line 1");
  expect_input_error(write("few.off", "OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                     "expected the counts", "line 2");
  expect_input_error(write("huge.off", "OFF\n4000000000 1 0\n0 0 0\n"), "expected the counts",
                     "line 2");
}

TEST_F(ReadMeshTest, FuzzOffFaceLineWithMoreThanItsIndicesIsRefused) {
  // OpenMesh took "OFFCOFF" for OFF, then read the face "0  255111111111..." token by token:
  // the next face's length overflowed to 4294967295 and it read that many indices (a hang).
  const std::string found =
      "OFFCOFF\n3 2 0\n0 1 0 0 0255\n3 0 1 @\n0 0 0\n\n0  255111111111\xf6\xcf\xdf\xca 0 255 255\n"
      " 0 13 0 1 0\n\n11 \n11 0 0 255";
  expect_input_error(write("finding-face-count-overflow.off", found), "OFF keyword", "line 1");
  expect_input_error(write("extra.off",
                           "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n0 255111111111 0\n"
                           "3 0 1 2\n"),
                     "face 0 is not 'n i1 ... in'", "line 6");
  expect_input_error(write("binary.off", "OFF BINARY\n"), "binary OFF is not supported", "line 1");
  expect_input_error(write("same-line.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                     "counts go on the line after", "line 1");
  // Colours on faces are allowed with C (OpenMesh reads the rest of the line then).
  EXPECT_EQ(read_mesh(write("c.off",
                            "COFF\n3 1 0\n0 0 0 9 9 9 255\n1 0 0 9 9 9 255\n"
                            "0 1 0 9 9 9 255\n3 0 1 2 10 20 30\n"))
                .triangles.size(),
            1u);
}

TEST_F(ReadMeshTest, FuzzPlyPropertyBeforeAnElementIsRefusedNotACrash) {
  // OpenMesh's header parser wrote through an empty element list (SEGV): "elementperty" is no
  // keyword, so the "property" lines after it belong to no element.
  const std::string found =
      "ply\nformat ascii 1.0\nelementperty float y\nproperty float z\nproperty uchar red\n"
      "property uchar green\nproperty uchar blue\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n0 0 0 255 0 0\n1 0 0 0 255 0\n"
      "0 1 0 0 0 255\n3 0 1 2\n";
  expect_input_error(write("finding-property-before-element.ply", found),
                     "unknown PLY header line 'elementperty'", "line 3");
  expect_input_error(write("orphan.ply", "ply\nformat ascii 1.0\nproperty float x\nend_header\n"),
                     "a property before any element", "line 3");
}

TEST_F(ReadMeshTest, FuzzPlyVersionBeyondFloatIsRefusedNotAHang) {
  // OpenMesh reads the version into a float; this one failed its stream, and its header loop
  // then waited for end_header for ever.
  const std::string version(90, '8');
  const std::string found = "ply\nformat binary_big_endian 1" + version +
                            ".0\nelement vertex 3\nproperty float x\nobj_info float y\n"
                            "property float z\nelement face 4\n"
                            "property list uchar int vertex_indices\nend_header\n" +
                            std::string(24, '\0');
  expect_input_error(write("finding-version-overflow.ply", found), "expected 'format", "line 2");
}

TEST_F(ReadMeshTest, FuzzPlyHeadersOpenMeshWouldMisreadAreRefused) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\n";
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  const std::string faces = "element face 1\nproperty list uchar int vertex_indices\n";
  const std::string body = "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  expect_input_error(
      write("count.ply", "ply\nformat ascii 1.0\nelement vertex -1\n" + xyz + faces + body),
      "expected 'element <name> <count>'", "line 3");
  expect_input_error(write("list.ply", head + xyz + "property list uchar float n\n" + faces + body),
                     "list property 'n' of element 'vertex'", "line 7");
  expect_input_error(
      write("uint.ply",
            head + xyz + "element face 1\nproperty list uint int vertex_indices\n" + body),
      "list count type 'uint' is not supported", "line 8");
  expect_input_error(write("type.ply", head + xyz + "property half q\n" + faces + body),
                     "unknown property type 'half'", "line 7");
  // A list length past the data: OpenMesh would read that many indices at the end of the file.
  expect_input_error(write("long.ply", head + xyz + faces +
                                           "end_header\n0 0 0\n1 0 0\n0 1 0\n"
                                           "20 0 1 2\n"),
                     "malformed PLY file: the data ends inside element 'face'", "line 13");
  expect_input_error(write("longer.ply", head + xyz + faces +
                                             "end_header\n0 0 0\n1 0 0\n0 1 0\n"
                                             "4000000000 0 1 2\n"),
                     "face 0: '4000000000' is not a list length", "line 13");
  expect_input_error(write("int-colour.ply", head + xyz + "property uchar red\n" + faces +
                                                 "end_header\n0 0 0 1\n1 0 0 0.5\n0 1 0 2\n"
                                                 "3 0 1 2\n"),
                     "red '0.5' is not a number of type uchar", "line 12");
  // Binary data where OpenMesh would not start reading it (a comment right before end_header).
  std::string binary = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n" + xyz + faces +
                       "comment last\nend_header\n" + std::string(36, '\0') + "\x03" +
                       std::string(12, '\0');
  expect_input_error(write("comment.ply", binary), "binary data would be read from byte");
}

TEST_F(ReadMeshTest, FuzzNormalsOfTinyOrHugeComponentsComeOutUnit) {
  // The length was computed in float: components near 1e-22 squared to denormals and the
  // "normalised" normal was far from unit length (the found file is binary; its trigger here in
  // ascii); components near 1e20 overflowed to an infinite length and were refused.
  const std::string file =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0 3e-22 4e-22 0\n1 0 0 3e20 4e20 0\n0 1 0 0 0 1\n3 0 1 2\n";
  const TriangleMesh mesh = read_mesh(write("finding-normal-not-unit.ply", file));
  ASSERT_EQ(mesh.normals.size(), 3u);
  for (const auto& n : mesh.normals) EXPECT_NEAR(n.norm(), 1.0f, 1e-6f) << n.transpose();
  EXPECT_NEAR(mesh.normals[0].x(), 0.6f, 1e-6f);
  EXPECT_NEAR(mesh.normals[1].y(), 0.8f, 1e-6f);
  EXPECT_EQ(mesh.normals[2], Eigen::Vector3f(0, 0, 1));  // unit ones pass bit-exact
}

TEST_F(ReadMeshTest, FuzzObjCornerThatIsNotAnIndexIsRefusedNotWrittenThrough) {
  // OpenMesh read the corner's vertex "\xb3" as 0 and set the texture coordinate of vertex -1
  // (an assertion in OpenMesh's property array; a write before it without asserts).
  const std::string found =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nf 1/1/1 3/2/1 \xb3/1/1\n";
  expect_input_error(write("finding-corner-not-a-number.obj", found),
                     "face corner '?/1/1' is not v, v/vt, v//vn or v/vt/vn", "line 8");
  // A vertex past the end with a texture coordinate: the same write, past the array's end.
  expect_input_error(write("past.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 9/1\n"),
                     "face corner '9/1' refers to a vertex index that does not exist", "line 5");
  expect_input_error(write("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 0/1 2/1 3/1\n"),
                     "vertex index that does not exist", "line 5");
  // Found later: "+-3" passed as -3 here, and OpenMesh read it as 0 (a normal set on vertex -1).
  expect_input_error(write("finding-corner-plus-minus.obj",
                           "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf -2//1 +-3//1 2//1 -1//1 1\n"),
                     "face corner '+-3//1' is not v, v/vt, v//vn or v/vt/vn", "line 5");
  // An mtllib that is not a file OpenMesh could finish reading.
  std::filesystem::create_directories(dir_ / "folder.mtl");
  expect_input_error(write("dir.obj", "mtllib folder.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
                     "mtllib 'folder.mtl' is not a regular file", "line 1");
}

}  // namespace
}  // namespace glovebake
