#include "importers/check_mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <string>

#include "importers/read_mesh.h"
#include "tests/test_data.h"

namespace glovebake {
namespace {

// Axis-aligned cube [0, side]^3, 12 triangles, outward.
TriangleMesh cube(float side, Eigen::Vector3f offset = Eigen::Vector3f::Zero()) {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.positions_mm.push_back(
        offset + side * Eigen::Vector3f(float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1)));
  }
  mesh.triangles = {{{0, 2, 1}}, {{1, 2, 3}}, {{4, 5, 6}}, {{5, 7, 6}},   // z = 0, z = side
                    {{0, 1, 4}}, {{1, 5, 4}}, {{2, 6, 3}}, {{3, 6, 7}},   // y = 0, y = side
                    {{0, 4, 2}}, {{2, 4, 6}}, {{1, 3, 5}}, {{3, 7, 5}}};  // x = 0, x = side
  return mesh;
}

void append(TriangleMesh& mesh, const TriangleMesh& other) {
  const auto base = static_cast<std::uint32_t>(mesh.vertex_count());
  mesh.positions_mm.insert(mesh.positions_mm.end(), other.positions_mm.begin(),
                           other.positions_mm.end());
  for (auto t : other.triangles) mesh.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

// Icosahedron with circumradius r, subdivided `levels` times onto the sphere.
TriangleMesh icosphere(float r, int levels) {
  const float g = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<Eigen::Vector3f> p = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                                    {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                                    {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  std::vector<std::array<std::uint32_t, 3>> t = {
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (auto& v : p) v = v.normalized() * r;
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto middle = [&](std::uint32_t a, std::uint32_t b) {
      auto [it, inserted] = mid.try_emplace({std::min(a, b), std::max(a, b)}, 0);
      if (inserted) {
        it->second = static_cast<std::uint32_t>(p.size());
        p.push_back((p[a] + p[b]).normalized() * r);
      }
      return it->second;
    };
    std::vector<std::array<std::uint32_t, 3>> finer;
    for (auto [a, b, c] : t) {
      const std::uint32_t ab = middle(a, b), bc = middle(b, c), ca = middle(c, a);
      finer.push_back({a, ab, ca});
      finer.push_back({b, bc, ab});
      finer.push_back({c, ca, bc});
      finer.push_back({ab, bc, ca});
    }
    t = finer;
  }
  TriangleMesh mesh;
  mesh.positions_mm = p;
  mesh.triangles = t;
  return mesh;
}

bool has_finding(const MeshReport& report, const std::string& text) {
  return std::any_of(report.findings.begin(), report.findings.end(),
                     [&](const std::string& f) { return f == text; });
}

TEST(CheckMesh, CubeIsClosedOutwardWithExactVolumeAndArea) {
  const MeshReport r = check_mesh(cube(2.0f));
  EXPECT_EQ(r.vertices, 8u);
  EXPECT_EQ(r.triangles, 12u);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.outward);
  EXPECT_FALSE(r.self_intersecting);
  EXPECT_EQ(r.border_edges, 0u);
  EXPECT_EQ(r.non_manifold_edges, 0u);
  EXPECT_EQ(r.degenerate_triangles, 0u);
  EXPECT_EQ(r.volume_mm3, 8.0);
  EXPECT_EQ(r.area_mm2, 24.0);
  EXPECT_TRUE(r.findings.empty()) << r.findings.front();
}

TEST(CheckMesh, IcosahedronAndIcosphereKnownAnswers) {
  const double r = 10.0;
  const MeshReport ico = check_mesh(icosphere(float(r), 0));
  // Edge a of the icosahedron with circumradius r; V = 5/12 (3 + √5) a³, A = 5 √3 a².
  const double a = 4.0 * r / std::sqrt(10.0 + 2.0 * std::sqrt(5.0));
  EXPECT_NEAR(ico.volume_mm3, 5.0 / 12.0 * (3.0 + std::sqrt(5.0)) * a * a * a, 1e-3);
  EXPECT_NEAR(ico.area_mm2, 5.0 * std::sqrt(3.0) * a * a, 1e-3);
  EXPECT_TRUE(ico.closed && ico.outward);
  EXPECT_TRUE(ico.findings.empty());

  const MeshReport sphere = check_mesh(icosphere(float(r), 3));
  EXPECT_EQ(sphere.triangles, 20u * 64u);
  EXPECT_TRUE(sphere.closed && sphere.outward && !sphere.self_intersecting);
  EXPECT_TRUE(sphere.findings.empty());
  const double ball = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  EXPECT_LT(sphere.volume_mm3, ball);
  EXPECT_GT(sphere.volume_mm3, 0.98 * ball);
  EXPECT_LT(sphere.area_mm2, 4.0 * std::numbers::pi * r * r);
}

TEST(CheckMesh, InsideOutCubeIsInward) {
  TriangleMesh mesh = cube(2.0f);
  for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  const MeshReport r = check_mesh(mesh);
  EXPECT_TRUE(r.closed);
  EXPECT_FALSE(r.outward);
  EXPECT_EQ(r.volume_mm3, -8.0);
  EXPECT_EQ(r.misoriented_edges, 0u);
  ASSERT_EQ(r.findings.size(), 1u);
  EXPECT_EQ(r.findings[0], "inward oriented (normals point into the solid)");
}

TEST(CheckMesh, OneFlippedTriangle) {
  TriangleMesh mesh = cube(2.0f);
  std::swap(mesh.triangles[4][1], mesh.triangles[4][2]);
  const MeshReport r = check_mesh(mesh);
  EXPECT_TRUE(r.closed);
  EXPECT_FALSE(r.outward);
  EXPECT_EQ(r.misoriented_edges, 3u);
  EXPECT_FALSE(r.self_intersecting);
  ASSERT_EQ(r.findings.size(), 1u);
  EXPECT_EQ(r.findings[0],
            "3 edges join triangles of opposite orientation (inconsistently oriented; flipped "
            "triangles?)");
}

TEST(CheckMesh, OneTriangleRemovedIsOpen) {
  TriangleMesh mesh = cube(2.0f);
  mesh.triangles.pop_back();
  const MeshReport r = check_mesh(mesh);
  EXPECT_FALSE(r.closed);
  EXPECT_FALSE(r.outward);
  EXPECT_EQ(r.border_edges, 3u);
  ASSERT_EQ(r.findings.size(), 1u);
  EXPECT_EQ(r.findings[0], "3 border edges (mesh is open)");
}

TEST(CheckMesh, OverlappingSecondShellSelfIntersects) {
  TriangleMesh mesh = cube(2.0f);
  append(mesh, cube(2.0f, Eigen::Vector3f(1.0f, 0.5f, 0.25f)));
  const MeshReport r = check_mesh(mesh);
  EXPECT_TRUE(r.closed);  // two closed shells
  EXPECT_TRUE(r.self_intersecting);
  EXPECT_GT(r.self_intersection_pairs, 0u);
  EXPECT_TRUE(has_finding(
      r, "self-intersecting (" + std::to_string(r.self_intersection_pairs) + " triangle pairs)"));
  // Apart: no intersection.
  TriangleMesh apart = cube(2.0f);
  append(apart, cube(2.0f, Eigen::Vector3f(5.0f, 0.0f, 0.0f)));
  const MeshReport a = check_mesh(apart);
  EXPECT_FALSE(a.self_intersecting);
  EXPECT_TRUE(a.outward);
  EXPECT_EQ(a.volume_mm3, 16.0);
  EXPECT_TRUE(a.findings.empty());
}

TEST(CheckMesh, ZeroAreaAndRepeatedVertexTriangles) {
  TriangleMesh mesh = cube(2.0f);
  mesh.triangles.push_back({0, 0, 1});  // repeated vertex: no edges of its own
  const MeshReport repeated = check_mesh(mesh);
  EXPECT_EQ(repeated.degenerate_triangles, 1u);
  EXPECT_TRUE(repeated.closed && repeated.outward);
  ASSERT_EQ(repeated.findings.size(), 1u);
  EXPECT_EQ(repeated.findings[0], "1 degenerate triangle (zero area or repeated vertex)");

  // A closed cube with a zero-area triangle in it: split triangle (0, 2, 1) at the midpoint m of
  // edge 0-1 into (0, 2, m), (m, 2, 1); the sliver (0, m, 1) then closes edge 0-1 against the
  // neighbour (0, 1, 4), consistently oriented.
  TriangleMesh sliver = cube(2.0f);
  sliver.positions_mm.push_back({1.0f, 0.0f, 0.0f});  // m = 8
  sliver.triangles[0] = {0, 2, 8};
  sliver.triangles.push_back({8, 2, 1});
  sliver.triangles.push_back({0, 8, 1});  // collinear: zero area
  const MeshReport r = check_mesh(sliver);
  EXPECT_EQ(r.degenerate_triangles, 1u);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.outward);  // decided by the volume: CGAL's copy has a hole at the sliver
  EXPECT_EQ(r.volume_mm3, 8.0);
  ASSERT_EQ(r.findings.size(), 2u);
  EXPECT_EQ(r.findings[0], "1 degenerate triangle (zero area or repeated vertex)");
  // Without the sliver, m is a T-junction on triangle (0, 1, 4), which CGAL sees overlapping
  // (0, 2, m) and (m, 2, 1) along the edge: reported, so the user removes the sliver properly.
  EXPECT_EQ(r.findings[1], "self-intersecting (2 triangle pairs)");
}

TEST(CheckMesh, NonManifoldEdgeIsReportedNotCrashed) {
  TriangleMesh mesh;
  mesh.positions_mm = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  mesh.triangles = {{{0, 1, 2}}, {{1, 0, 3}}, {{0, 1, 4}}};
  const MeshReport r = check_mesh(mesh);
  EXPECT_EQ(r.non_manifold_edges, 1u);
  EXPECT_EQ(r.border_edges, 6u);
  EXPECT_FALSE(r.closed);
  EXPECT_FALSE(r.self_intersecting);  // they only share the edge
  EXPECT_TRUE(has_finding(r, "1 non-manifold edge (shared by more than two triangles)"));
}

TEST(CheckMesh, UnweldedCopiesOfVerticesAreWelded) {
  TriangleMesh soup;
  const TriangleMesh c = cube(2.0f);
  for (const auto& t : c.triangles) {
    const auto base = static_cast<std::uint32_t>(soup.vertex_count());
    for (std::uint32_t v : t) soup.positions_mm.push_back(c.positions_mm[v]);
    soup.triangles.push_back({base, base + 1, base + 2});
  }
  const MeshReport r = check_mesh(soup);
  EXPECT_EQ(r.vertices, 36u);
  EXPECT_TRUE(r.closed && r.outward && !r.self_intersecting);
  EXPECT_TRUE(r.findings.empty());
}

TEST(CheckMesh, EmptyMesh) {
  const MeshReport r = check_mesh(TriangleMesh{});
  EXPECT_FALSE(r.closed);
  EXPECT_FALSE(r.outward);
  EXPECT_TRUE(has_finding(r, "no triangles with a non-zero area"));
}

TEST(CheckMesh, RealPhalanxMeshesAreClean) {
  const std::map<std::string, std::pair<double, double>> volume_area = {
      {"2distph.stl", {200.028, 227.032}},
      {"2midph.stl", {639.705, 520.795}},
      {"2proxph.stl", {2021.41, 1171.48}}};
  for (const auto& [file, expected] : volume_area) {
    const MeshReport r = check_mesh(read_mesh(testing::test_data("meshes/" + file), 1000.0));
    EXPECT_TRUE(r.closed) << file;
    EXPECT_TRUE(r.outward) << file;
    EXPECT_FALSE(r.self_intersecting) << file;
    EXPECT_EQ(r.degenerate_triangles, 0u) << file;
    EXPECT_TRUE(r.findings.empty()) << file;
    EXPECT_NEAR(r.volume_mm3, expected.first, 0.01) << file;
    EXPECT_NEAR(r.area_mm2, expected.second, 0.01) << file;
  }
}

}  // namespace
}  // namespace glovebake
