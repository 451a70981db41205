// The only file that includes CGAL (it is slow to compile).
#include "importers/check_mesh.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <iterator>
#include <map>
#include <utility>
#include <vector>

namespace glovebake {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using CgalMesh = CGAL::Surface_mesh<Point>;
namespace pmp = CGAL::Polygon_mesh_processing;
using Soup = std::vector<std::vector<std::size_t>>;

using Welded = std::map<std::array<double, 3>, std::size_t>;

// Welds vertices with bit-identical positions (an unwelded STL would otherwise look all open);
// returns the new index of every vertex and fills `points` and `seen`.
std::vector<std::size_t> weld(const TriangleMesh& mesh, std::vector<Point>& points, Welded& seen) {
  std::vector<std::size_t> index(mesh.vertex_count());
  for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
    const Eigen::Vector3f& p = mesh.positions_mm[i];
    auto [it, inserted] =
        seen.try_emplace({double(p.x()), double(p.y()), double(p.z())}, points.size());
    if (inserted) points.emplace_back(p.x(), p.y(), p.z());
    index[i] = it->second;
  }
  return index;
}

std::string plural(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace

MeshReport check_mesh(const TriangleMesh& mesh) {
  MeshReport report;
  report.vertices = mesh.vertex_count();
  report.triangles = mesh.triangles.size();

  std::vector<Point> points;
  Welded weld_ids;
  const std::vector<std::size_t> welded = weld(mesh, points, weld_ids);

  // Measures from the triangles as given (double): exact for small-integer coordinates.
  double six_volume = 0.0;
  for (const auto& t : mesh.triangles) {
    assert(t[0] < mesh.vertex_count() && t[1] < mesh.vertex_count() && t[2] < mesh.vertex_count());
    const Eigen::Vector3d a = mesh.positions_mm[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.positions_mm[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.positions_mm[t[2]].cast<double>();
    six_volume += a.dot(b.cross(c));
    report.area_mm2 += (b - a).cross(c - a).norm() / 2.0;
  }
  report.volume_mm3 = six_volume / 6.0;

  // Degenerate triangles are counted, then left out of everything CGAL sees (its predicates
  // assume non-degenerate faces). Collinearity is decided exactly.
  Soup soup;
  soup.reserve(mesh.triangles.size());
  // Undirected edge (low, high) -> uses in direction low->high and high->low.
  std::map<std::pair<std::size_t, std::size_t>, std::array<std::size_t, 2>> edges;
  for (const auto& t : mesh.triangles) {
    const std::array<std::size_t, 3> v{welded[t[0]], welded[t[1]], welded[t[2]]};
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) {
      ++report.degenerate_triangles;
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const std::size_t from = v[k];
      const std::size_t to = v[(k + 1) % 3];
      ++edges[{std::min(from, to), std::max(from, to)}][from < to ? 0 : 1];
    }
    if (CGAL::collinear(points[v[0]], points[v[1]], points[v[2]])) {
      ++report.degenerate_triangles;
      continue;
    }
    soup.push_back({v[0], v[1], v[2]});
  }

  std::size_t misoriented_edges = 0;
  for (const auto& [edge, uses] : edges) {
    const std::size_t count = uses[0] + uses[1];
    if (count == 1) ++report.border_edges;
    if (count > 2) ++report.non_manifold_edges;
    if (count == 2 && uses[0] != 1) ++misoriented_edges;
  }
  report.misoriented_edges = misoriented_edges;
  report.closed = !soup.empty() && report.border_edges == 0 && report.non_manifold_edges == 0;

  // A Surface_mesh straight from the soup when it is one (manifold, consistently oriented);
  // otherwise orient_polygon_soup first, which flips faces and splits non-manifold vertices
  // until it is. Orientation results are only taken from the unrepaired mesh.
  bool as_given = !soup.empty() && pmp::is_polygon_soup_a_polygon_mesh(soup);
  if (!as_given && !soup.empty()) {
    pmp::orient_polygon_soup(points, soup);
  }
  CgalMesh cgal;
  if (!soup.empty() && pmp::is_polygon_soup_a_polygon_mesh(soup)) {
    pmp::polygon_soup_to_polygon_mesh(points, soup, cgal);
    std::vector<std::pair<CgalMesh::Face_index, CgalMesh::Face_index>> pairs;
    pmp::self_intersections(cgal, std::back_inserter(pairs));
    // The repair split non-manifold edges apart, so CGAL sees triangles on such an edge as merely
    // touching. Two triangles sharing an edge (by welded vertex) meet only along it unless they
    // are coplanar and on the same side; such pairs are not self-intersections.
    auto id = [&](CgalMesh::Vertex_index v) {
      const Point& p = cgal.point(v);
      return weld_ids.at({p.x(), p.y(), p.z()});
    };
    for (const auto& [f, g] : pairs) {
      std::vector<std::size_t> a, b;
      std::vector<Point> pa, pb;
      for (auto v : CGAL::vertices_around_face(cgal.halfedge(f), cgal))
        a.push_back(id(v)), pa.push_back(cgal.point(v));
      for (auto v : CGAL::vertices_around_face(cgal.halfedge(g), cgal))
        b.push_back(id(v)), pb.push_back(cgal.point(v));
      std::size_t shared = 0;
      int b_only = -1;
      for (int k = 0; k < 3; ++k) {
        if (std::find(a.begin(), a.end(), b[k]) != a.end())
          ++shared;
        else
          b_only = k;
      }
      if (shared == 2) {
        int a_only = 0;
        while (std::find(b.begin(), b.end(), a[a_only]) != b.end()) ++a_only;
        const Point& u = pa[(a_only + 1) % 3];
        const Point& w = pa[(a_only + 2) % 3];
        if (CGAL::orientation(pa[0], pa[1], pa[2], pb[b_only]) != CGAL::COPLANAR) continue;
        // Coplanar: they only meet on the edge when on opposite sides of it.
        if (CGAL::coplanar_orientation(u, w, pa[a_only], pb[b_only]) == CGAL::NEGATIVE) continue;
      }
      ++report.self_intersection_pairs;
    }
    report.self_intersecting = report.self_intersection_pairs > 0;
  } else if (!soup.empty()) {
    report.findings.push_back("self-intersection not checked (the mesh could not be repaired)");
  }

  if (report.closed && misoriented_edges == 0) {
    // is_outward_oriented needs a closed mesh; the CGAL copy lacks the degenerate triangles, so
    // it may have holes where they were, and then the sign of the volume decides.
    const bool cgal_closed = as_given && CGAL::is_closed(cgal);
    report.outward = report.volume_mm3 > 0.0 && (!cgal_closed || pmp::is_outward_oriented(cgal));
  }

  if (soup.empty()) report.findings.push_back("no triangles with a non-zero area");
  if (report.degenerate_triangles > 0) {
    report.findings.push_back(
        plural(report.degenerate_triangles, "degenerate triangle", "degenerate triangles") +
        " (zero area or repeated vertex)");
  }
  if (report.border_edges > 0) {
    report.findings.push_back(plural(report.border_edges, "border edge", "border edges") +
                              " (mesh is open)");
  }
  if (report.non_manifold_edges > 0) {
    report.findings.push_back(
        plural(report.non_manifold_edges, "non-manifold edge", "non-manifold edges") +
        " (shared by more than two triangles)");
  }
  if (misoriented_edges > 0) {
    report.findings.push_back(
        plural(misoriented_edges, "edge joins", "edges join") +
        " triangles of opposite orientation (inconsistently oriented; flipped triangles?)");
  }
  if (report.self_intersecting) {
    report.findings.push_back(
        "self-intersecting (" +
        plural(report.self_intersection_pairs, "triangle pair", "triangle pairs") + ")");
  }
  if (report.closed && misoriented_edges == 0 && !report.outward) {
    report.findings.push_back("inward oriented (normals point into the solid)");
  }
  return report;
}

}  // namespace glovebake
