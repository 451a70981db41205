#include "scan/segment_scan.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <unordered_map>

#include "core/errors.h"
#include "importers/check_mesh.h"
#include "posing/example_transforms.h"
#include "posing/register_points.h"
#include "scan/mesh_edges.h"
#include "scan/snap_cuts.h"

namespace glovebake {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using CgalMesh = CGAL::Surface_mesh<Point>;
namespace pmp = CGAL::Polygon_mesh_processing;

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::Vector3d marker_centroid(const HandRig& rig, int segment) {
  const std::vector<Eigen::Vector3d> p = present_reference_mm(rig, segment);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& x : p) sum += x;
  return p.empty() ? Eigen::Vector3d::Constant(std::nan(""))
                   : Eigen::Vector3d(sum / double(p.size()));
}

// The unit normal of a segment's marker plane (its first three present markers).
Eigen::Vector3d marker_normal(const HandRig& rig, int segment) {
  const std::vector<Eigen::Vector3d> p = present_reference_mm(rig, segment);
  if (p.size() < 3) return Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d n = (p[1] - p[0]).cross(p[2] - p[0]);
  return n.norm() > 0.0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::UnitZ();
}

Eigen::Vector3d position(const TriangleMesh& mesh, std::uint32_t v) {
  return mesh.positions_mm[v].cast<double>();
}

// Where the line p + s·d meets the scan's triangles (Möller–Trumbore), every s.
std::vector<double> line_hits(const TriangleMesh& mesh, const Eigen::Vector3d& p,
                              const Eigen::Vector3d& d) {
  std::vector<double> hits;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = position(mesh, t[0]), e1 = position(mesh, t[1]) - a,
                          e2 = position(mesh, t[2]) - a;
    const Eigen::Vector3d h = d.cross(e2);
    const double det = e1.dot(h);
    if (std::abs(det) < 1e-12) continue;
    const Eigen::Vector3d s = p - a;
    const double u = s.dot(h) / det;
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = d.dot(q) / det;
    if (v < 0.0 || u + v > 1.0) continue;
    hits.push_back(e2.dot(q) / det);
  }
  std::sort(hits.begin(), hits.end());
  return hits;
}

// The middle of the scan's thickness through p along d: the consecutive pair of hits (an entry
// and an exit) nearest p. p itself when the line misses the scan.
Eigen::Vector3d mid_thickness(const TriangleMesh& mesh, const Eigen::Vector3d& p,
                              const Eigen::Vector3d& d) {
  const std::vector<double> hits = line_hits(mesh, p, d);
  double best = kInf, middle = 0.0;
  for (std::size_t i = 0; i + 1 < hits.size(); i += 2) {
    const double a = hits[i], b = hits[i + 1];
    const double distance = a <= 0.0 && b >= 0.0 ? 0.0 : std::min(std::abs(a), std::abs(b));
    if (distance < best) best = distance, middle = 0.5 * (a + b);
  }
  return std::isfinite(best) ? Eigen::Vector3d(p + middle * d) : p;
}

struct Bone {
  Eigen::Vector3d a, b;  // from a to b; a ray when `ray`
  bool ray = false;
  int segment = -1;
};

double distance_to(const Bone& bone, const Eigen::Vector3d& p) {
  const Eigen::Vector3d ab = bone.b - bone.a;
  const double length2 = ab.squaredNorm();
  double t = length2 > 0.0 ? (p - bone.a).dot(ab) / length2 : 0.0;
  t = bone.ray ? std::max(t, 0.0) : std::clamp(t, 0.0, 1.0);
  return (bone.a + t * ab - p).norm();
}

std::vector<Bone> bones_of(const HandRig& rig, std::span<const Eigen::Vector3d> joint,
                           const std::vector<bool>& beside) {
  std::vector<Bone> bones;
  std::vector<std::vector<int>> children(rig.segments.size());
  for (std::size_t n = 1; n < rig.segments.size(); ++n)
    children[std::size_t(rig.segments[n].parent)].push_back(int(n));
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    const int parent = rig.segments[n].parent;
    if (parent < 0) {
      // The root (the forearm) runs from its children's joints back through its markers.
      for (int c : children[n]) {
        const Eigen::Vector3d back = marker_centroid(rig, int(n)) - joint[std::size_t(c)];
        bones.push_back({joint[std::size_t(c)], joint[std::size_t(c)] + back, true, int(n)});
      }
      continue;
    }
    if (children[n].empty()) {
      Eigen::Vector3d along = joint[n] - joint[std::size_t(parent)];
      if (rig.segments[std::size_t(parent)].parent < 0 || along.norm() < 1e-6)
        along = marker_centroid(rig, int(n)) - joint[n];
      bones.push_back({joint[n], joint[n] + along, true, int(n)});
      continue;
    }
    bool any = false;
    for (int c : children[n]) {
      if (beside[std::size_t(c)]) continue;  // its own bones start beside the parent's
      bones.push_back({joint[n], joint[std::size_t(c)], false, int(n)});
      any = true;
    }
    if (!any) bones.push_back({joint[n], marker_centroid(rig, int(n)), false, int(n)});
  }
  return bones;
}

// Triangles sharing an edge, per triangle (up to 3; more on a non-manifold edge).
std::vector<std::vector<std::uint32_t>> triangle_neighbours(const TriangleMesh& mesh) {
  std::vector<std::vector<std::uint32_t>> out(mesh.triangles.size());
  for (const auto& [edge, ts] : triangles_by_edge(mesh))
    for (std::uint32_t a : ts)
      for (std::uint32_t b : ts)
        if (a != b) out[a].push_back(b);
  return out;
}

// Every segment keeps only its largest connected part; smaller parts go to the segment most of
// their border touches. Returns how many triangles moved.
std::size_t join_stray_parts(std::vector<int>& labels,
                             const std::vector<std::vector<std::uint32_t>>& neighbours,
                             const std::vector<double>& area, int segments) {
  std::size_t moved = 0;
  for (int round = 0; round < 8; ++round) {
    std::vector<int> part(labels.size(), -1);
    std::vector<double> part_area;
    std::vector<int> part_label;
    for (std::uint32_t seed = 0; seed < labels.size(); ++seed) {
      if (part[seed] >= 0) continue;
      const int id = int(part_area.size());
      part_area.push_back(0.0);
      part_label.push_back(labels[seed]);
      std::vector<std::uint32_t> stack = {seed};
      part[seed] = id;
      while (!stack.empty()) {
        const std::uint32_t t = stack.back();
        stack.pop_back();
        part_area[std::size_t(id)] += area[t];
        for (std::uint32_t u : neighbours[t])
          if (part[u] < 0 && labels[u] == labels[t]) part[u] = id, stack.push_back(u);
      }
    }
    std::vector<int> largest(std::size_t(segments), -1);
    for (int p = 0; p < int(part_area.size()); ++p) {
      int& l = largest[std::size_t(part_label[std::size_t(p)])];
      if (l < 0 || part_area[std::size_t(p)] > part_area[std::size_t(l)]) l = p;
    }
    std::vector<std::map<int, int>> border(part_area.size());
    for (std::uint32_t t = 0; t < labels.size(); ++t)
      for (std::uint32_t u : neighbours[t])
        if (labels[u] != labels[t]) ++border[std::size_t(part[t])][labels[u]];
    bool changed = false;
    std::vector<int> to(part_area.size(), -1);
    for (int p = 0; p < int(part_area.size()); ++p) {
      if (largest[std::size_t(part_label[std::size_t(p)])] == p || border[std::size_t(p)].empty())
        continue;
      to[std::size_t(p)] =
          std::max_element(border[std::size_t(p)].begin(), border[std::size_t(p)].end(),
                           [](const auto& a, const auto& b) { return a.second < b.second; })
              ->first;
      changed = true;
    }
    if (!changed) break;
    for (std::uint32_t t = 0; t < labels.size(); ++t)
      if (to[std::size_t(part[t])] >= 0) labels[t] = to[std::size_t(part[t])], ++moved;
  }
  return moved;
}

// A cut along triangle edges zigzags; a triangle held by one edge or none to its own segment
// (a tooth of the zigzag) goes to the segment most of its neighbours are in, until none is left,
// so the caps close smooth loops. Returns how many changed.
std::size_t smooth_cuts(std::vector<int>& labels,
                        const std::vector<std::vector<std::uint32_t>>& neighbours) {
  std::size_t changed = 0;
  for (int round = 0; round < 20; ++round) {
    std::size_t now = 0;
    for (std::uint32_t t = 0; t < labels.size(); ++t) {
      std::map<int, int> count;
      for (std::uint32_t u : neighbours[t]) ++count[labels[u]];
      if (count[labels[t]] >= 2) continue;
      const auto most =
          std::max_element(count.begin(), count.end(),
                           [](const auto& a, const auto& b) { return a.second < b.second; });
      if (most->first != labels[t] && most->second >= 2) labels[t] = most->first, ++now;
    }
    changed += now;
    if (now == 0) break;
  }
  return changed;
}

// A segment whose triangles meet at a vertex in two separate fans would come out pinched there
// (not manifold): the smaller fans go to the segment around them. Returns how many changed.
std::size_t unpinch(const TriangleMesh& mesh, std::vector<int>& labels) {
  std::vector<std::vector<std::uint32_t>> around(mesh.vertex_count());
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t v : mesh.triangles[t]) around[v].push_back(t);
  std::size_t changed = 0;
  for (std::uint32_t v = 0; v < around.size(); ++v) {
    const std::vector<std::uint32_t>& ts = around[v];
    // Fans: triangles of one label joined across an edge at v.
    std::vector<int> fan(ts.size(), -1);
    int fans = 0;
    for (std::size_t i = 0; i < ts.size(); ++i) {
      if (fan[i] >= 0) continue;
      fan[i] = fans;
      std::vector<std::size_t> stack = {i};
      while (!stack.empty()) {
        const std::size_t a = stack.back();
        stack.pop_back();
        for (std::size_t b = 0; b < ts.size(); ++b) {
          if (fan[b] >= 0 || labels[ts[b]] != labels[ts[a]]) continue;
          int shared = 0;
          for (std::uint32_t x : mesh.triangles[ts[a]])
            for (std::uint32_t y : mesh.triangles[ts[b]]) shared += x == y;
          if (shared >= 2) fan[b] = fan[a], stack.push_back(b);
        }
      }
      ++fans;
    }
    std::map<int, std::vector<int>> fans_of;  // label → its fans at v
    std::vector<int> size(std::size_t(fans), 0);
    std::vector<int> label_of(std::size_t(fans), 0);
    for (std::size_t i = 0; i < ts.size(); ++i) {
      ++size[std::size_t(fan[i])];
      label_of[std::size_t(fan[i])] = labels[ts[i]];
    }
    for (int f = 0; f < fans; ++f) fans_of[label_of[std::size_t(f)]].push_back(f);
    for (const auto& [label, list] : fans_of) {
      if (list.size() < 2) continue;
      const int keep = *std::max_element(list.begin(), list.end(), [&](int a, int b) {
        return size[std::size_t(a)] < size[std::size_t(b)];
      });
      for (int f : list) {
        if (f == keep) continue;
        // The fan's triangles take the label of the fan before them around v (any other).
        int other = label;
        for (std::size_t i = 0; i < ts.size(); ++i)
          if (labels[ts[i]] != label) other = labels[ts[i]];
        for (std::size_t i = 0; i < ts.size(); ++i)
          if (fan[i] == f) labels[ts[i]] = other, ++changed;
      }
    }
  }
  return changed;
}

double triangle_area(const TriangleMesh& mesh, const std::array<std::uint32_t, 3>& t) {
  return 0.5 * (position(mesh, t[1]) - position(mesh, t[0]))
                   .cross(position(mesh, t[2]) - position(mesh, t[0]))
                   .norm();
}

// One segment's scan triangles closed by a cap over every hole (CGAL: oriented as a soup, so
// triangles that meet at a vertex only are split apart, then each border cycle triangulated and
// refined).
ScanPiece close_piece(const TriangleMesh& scan, std::span<const std::uint32_t> triangles) {
  ScanPiece piece;
  std::unordered_map<std::uint32_t, std::uint32_t> local;
  for (std::uint32_t t : triangles) {
    std::array<std::uint32_t, 3> tri;
    for (int c = 0; c < 3; ++c) {
      const auto [it, inserted] =
          local.emplace(scan.triangles[t][c], std::uint32_t(piece.scan_part.positions_mm.size()));
      if (inserted) piece.scan_part.positions_mm.push_back(scan.positions_mm[scan.triangles[t][c]]);
      tri[c] = it->second;
    }
    piece.scan_part.triangles.push_back(tri);
    piece.scan_area_mm2 += triangle_area(scan, scan.triangles[t]);
  }
  piece.scan_triangles = triangles.size();

  std::vector<Point> points;
  for (const Eigen::Vector3f& p : piece.scan_part.positions_mm)
    points.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::vector<std::size_t>> polygons;
  for (const auto& t : piece.scan_part.triangles) polygons.push_back({t[0], t[1], t[2]});
  pmp::orient_polygon_soup(points, polygons);
  CgalMesh open;
  pmp::polygon_soup_to_polygon_mesh(points, polygons, open);

  // Caps: each border cycle triangulated (refined to the scan's triangle size, or not), then
  // CGAL's repair where a cap over a loop far from flat folds through the scan beside it. The
  // first way whose result passes check_mesh is kept (else the one with the fewest crossings).
  // Points are rounded to float before every check: the file holds floats.
  bool first = true;
  std::size_t best_pairs = 0;
  for (int way = 0; way < 3; ++way) {
    CgalMesh mesh = open;
    std::vector<CgalMesh::Halfedge_index> cycles;
    pmp::extract_boundary_cycles(mesh, std::back_inserter(cycles));
    for (CgalMesh::Halfedge_index h : cycles) {
      std::vector<CgalMesh::Face_index> faces;
      std::vector<CgalMesh::Vertex_index> vertices;
      if (way == 1) {
        pmp::triangulate_hole(mesh, h, std::back_inserter(faces));
      } else {
        pmp::triangulate_and_refine_hole(mesh, h, std::back_inserter(faces),
                                         std::back_inserter(vertices));
      }
    }
    const auto to_float = [&] {
      for (CgalMesh::Vertex_index v : mesh.vertices()) {
        const Point& p = mesh.point(v);
        mesh.point(v) = Point(float(p.x()), float(p.y()), float(p.z()));
      }
    };
    to_float();
    for (int attempt = 0; way < 2 && attempt < 3 && pmp::does_self_intersect(mesh); ++attempt) {
      pmp::experimental::remove_self_intersections(
          mesh, CGAL::parameters::preserve_genus(false).apply_per_connected_component(true));
      to_float();
    }
    TriangleMesh closed;
    std::unordered_map<CgalMesh::Vertex_index, std::uint32_t> index;
    for (CgalMesh::Vertex_index v : mesh.vertices()) {
      index[v] = std::uint32_t(closed.positions_mm.size());
      const Point& p = mesh.point(v);
      closed.positions_mm.emplace_back(float(p.x()), float(p.y()), float(p.z()));
    }
    for (CgalMesh::Face_index f : mesh.faces()) {
      std::array<std::uint32_t, 3> tri{};
      int c = 0;
      for (CgalMesh::Vertex_index v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
        if (c < 3) tri[std::size_t(c++)] = index[v];
      closed.triangles.push_back(tri);
    }
    const MeshReport report = check_mesh(closed);
    const bool sound = report.closed && report.outward && !report.self_intersecting;
    if (first || sound || (report.closed && report.self_intersection_pairs < best_pairs)) {
      best_pairs = report.self_intersection_pairs;
      piece.mesh = std::move(closed);
      piece.cuts = int(cycles.size());
      piece.closed = report.closed;
      piece.outward = report.outward;
      piece.self_intersecting = report.self_intersecting;
      piece.volume_mm3 = report.volume_mm3;
      piece.findings = report.findings;
      piece.cut_area_mm2 = report.area_mm2 - piece.scan_area_mm2;
      first = false;
    }
    if (sound) break;
  }
  return piece;
}

}  // namespace

double template_joint_fraction(const std::string& segment) {
  // The sample hand's functional joints (joint_centres over its examples), its markers
  // mid-segment on the back: a digit's joints lie about three quarters of the way, the palm's
  // halfway from the forearm's markers, the ulnar palm's near the carpus.
  const auto ends = [&](std::string_view suffix) {
    return segment.size() >= suffix.size() &&
           segment.compare(segment.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (segment == "palm") return 0.5;
  if (segment == "palm_ulnar") return 0.25;
  if (segment == "thumb_meta") return 0.55;
  if (segment == "thumb_prox" || segment == "thumb_dist") return 0.73;
  if (ends("_prox")) return 0.8;
  return 0.76;  // _mid, _dist
}

Eigen::Vector3f segment_colour(int segment) {
  // Golden-ratio hues, so neighbours in rig order differ.
  const float h = std::fmod(0.13f + 0.618034f * float(segment), 1.0f) * 6.0f;
  const float x = 1.0f - std::abs(std::fmod(h, 2.0f) - 1.0f);
  const float s = 0.65f, v = 0.9f, c = s * v, m = v - c;
  Eigen::Vector3f rgb;
  switch (int(h)) {
    case 0:
      rgb = {c, x * c, 0};
      break;
    case 1:
      rgb = {x * c, c, 0};
      break;
    case 2:
      rgb = {0, c, x * c};
      break;
    case 3:
      rgb = {0, x * c, c};
      break;
    case 4:
      rgb = {x * c, 0, c};
      break;
    default:
      rgb = {c, 0, x * c};
      break;
  }
  return rgb + Eigen::Vector3f::Constant(m);
}

ScanPlacement place_scan(const TriangleMesh& scan, std::span<const Eigen::Vector3d> picked_mm,
                         const HandRig& rig, const std::string& source) {
  std::vector<Eigen::Vector3d> from, to;
  for (std::size_t m = 0; m < picked_mm.size() && m < rig.reference_mm.size(); ++m) {
    if (!picked_mm[m].allFinite() || !rig.reference_mm[m].allFinite()) continue;
    from.push_back(picked_mm[m]);
    to.push_back(rig.reference_mm[m]);
  }
  if (from.size() < 3)
    throw InputError(source, "",
                     "only " + std::to_string(from.size()) +
                         " of the rig's markers are picked on the scan; at least 3 "
                         "are needed to place it");
  ScanPlacement out;
  // The scan's unit: the one that puts the picked markers on its surface (median distance to
  // the nearest vertex).
  out.on_surface_mm = kInf;
  for (const auto& [unit, mm] :
       {std::pair<const char*, double>{"mm", 1.0}, {"cm", 10.0}, {"in", 25.4}, {"m", 1000.0}}) {
    std::vector<double> distance;
    for (const Eigen::Vector3d& p : from) {
      double best = kInf;
      for (const Eigen::Vector3f& v : scan.positions_mm)
        best = std::min(best, (mm * v.cast<double>() - p).squaredNorm());
      distance.push_back(std::sqrt(best));
    }
    std::nth_element(distance.begin(), distance.begin() + distance.size() / 2, distance.end());
    if (distance[distance.size() / 2] < out.on_surface_mm) {
      out.on_surface_mm = distance[distance.size() / 2];
      out.scale = mm;
      out.units = unit;
    }
  }
  if (!(out.on_surface_mm <= kMaxPickedDistanceMm))
    throw InputError(source, "",
                     "the picked markers are not on the scan in any unit (mm, cm, in, m): the "
                     "nearest is " +
                         std::to_string(int(std::lround(out.on_surface_mm))) +
                         " mm away at the median; were they picked on this scan?");
  const RigidFit fit = register_points(from, to, {source, rig.name, "the picked markers"});
  out.rotation = fit.motion.rotation.toRotationMatrix();
  out.translation_mm = fit.motion.translation_mm;
  out.rms_mm = fit.rms_mm;
  out.markers = fit.point_count;
  return out;
}

TriangleMesh placed(TriangleMesh scan, const ScanPlacement& placement) {
  for (Eigen::Vector3f& p : scan.positions_mm)
    p = (placement.rotation * (placement.scale * p.cast<double>()) + placement.translation_mm)
            .cast<float>();
  for (Eigen::Vector3f& n : scan.normals) n = (placement.rotation.cast<float>() * n).normalized();
  return scan;
}

SegmentedScan segment_scan(const TriangleMesh& scan, const HandRig& rig,
                           std::span<const PostureExample> examples, const std::string& source,
                           const SegmentScanOptions& options) {
  if (scan.triangles.empty()) throw InputError(source, "", "the scan has no triangles");
  SegmentedScan out;
  const std::size_t segments = rig.segments.size();

  // Priors: the template's proportion along the way from the parent's prior to the segment's
  // marker centroid, moved to the middle of the scan's thickness there.
  out.priors_mm.resize(segments);
  for (std::size_t n = 0; n < segments; ++n) {
    const int parent = rig.segments[n].parent;
    const Eigen::Vector3d own = marker_centroid(rig, int(n));
    if (parent < 0) {
      out.priors_mm[n] = own;
      continue;
    }
    const Eigen::Vector3d& from = out.priors_mm[std::size_t(parent)];  // parents come first
    const Eigen::Vector3d guess =
        from + template_joint_fraction(rig.segments[n].name) * (own - from);
    out.priors_mm[n] = mid_thickness(scan, guess, marker_normal(rig, int(n)));
  }
  if (examples.empty()) {
    out.joints.resize(segments);
    for (std::size_t n = 0; n < segments; ++n) out.joints[n].centre_mm = out.priors_mm[n];
  } else {
    const std::vector<SegmentExamples> tables = example_transforms(rig, examples);
    out.joints = joint_centres(rig, tables, out.priors_mm, options.prior_weight);
  }
  std::vector<Eigen::Vector3d> joint(segments);
  for (std::size_t n = 0; n < segments; ++n) joint[n] = out.joints[n].centre_mm;

  // Every triangle down the tree from the root: into a child only past the child's joint plane
  // (through its joint, facing along its bone), and there to the nearest bone among the
  // segment's own and its children's subtrees; a segment's own bone nearest keeps it. So a cut
  // between a segment and its child lies at the joint, and siblings side by side (the palm's
  // two halves, the fingers) part where their bones are equally near.
  std::vector<std::vector<int>> children(segments);
  for (std::size_t n = 1; n < segments; ++n)
    children[std::size_t(rig.segments[n].parent)].push_back(int(n));
  // A segment beside its parent rather than beyond it (the ulnar palm, hinged along its own
  // length) has no joint plane to pass and takes no bone of its parent's: only the nearest bone
  // tells them apart.
  std::vector<bool> beside(segments, false);
  for (std::size_t n = 1; n < segments; ++n) {
    Eigen::Vector3d along = Eigen::Vector3d::Zero();
    for (int c : children[n]) along += joint[std::size_t(c)] - joint[n];
    if (along.norm() == 0.0) along = joint[n] - joint[std::size_t(rig.segments[n].parent)];
    beside[n] =
        along.norm() > 0.0 && std::abs(out.joints[n].hinge_axis.dot(along.normalized())) > 0.7;
  }
  const std::vector<Bone> bones = bones_of(rig, joint, beside);
  std::vector<Eigen::Vector3d> facing(segments, Eigen::Vector3d::Zero());
  std::vector<std::vector<int>> subtree_bones(segments);
  for (std::size_t b = 0; b < bones.size(); ++b) {
    const int n = bones[b].segment;
    facing[std::size_t(n)] += (bones[b].b - bones[b].a).normalized();
    for (int a = n; a >= 0; a = rig.segments[std::size_t(a)].parent)
      subtree_bones[std::size_t(a)].push_back(int(b));
  }
  for (Eigen::Vector3d& f : facing)
    if (f.norm() > 0.0) f.normalize();
  std::vector<double> area(scan.triangles.size());
  std::vector<Eigen::Vector3d> centroid(scan.triangles.size());
  for (std::size_t t = 0; t < scan.triangles.size(); ++t) {
    const auto& tri = scan.triangles[t];
    centroid[t] = (position(scan, tri[0]) + position(scan, tri[1]) + position(scan, tri[2])) / 3.0;
    area[t] = triangle_area(scan, tri);
  }
  out.labels.assign(scan.triangles.size(), 0);
  for (std::size_t t = 0; t < scan.triangles.size(); ++t) {
    const Eigen::Vector3d& c = centroid[t];
    int at = 0;
    for (;;) {
      double best = kInf;
      for (const Bone& b : bones)
        if (b.segment == at) best = std::min(best, distance_to(b, c));
      int next = at;
      for (int child : children[std::size_t(at)]) {
        if (!beside[std::size_t(child)] &&
            (c - joint[std::size_t(child)]).dot(facing[std::size_t(child)]) <= 0.0)
          continue;
        for (int b : subtree_bones[std::size_t(child)]) {
          const double d = distance_to(bones[std::size_t(b)], c);
          if (d < best) best = d, next = child;
        }
      }
      if (next == at) break;
      at = next;
    }
    out.labels[t] = at;
  }
  out.snapped = snap_cuts_to_creases(scan, out.labels);
  const std::vector<std::vector<std::uint32_t>> neighbours = triangle_neighbours(scan);
  out.relabelled = join_stray_parts(out.labels, neighbours, area, int(segments));
  for (int round = 0; round < 4; ++round) {
    const std::size_t moved = smooth_cuts(out.labels, neighbours) + unpinch(scan, out.labels);
    out.relabelled += moved;
    if (moved == 0) break;
  }

  std::vector<std::vector<std::uint32_t>> members(segments);
  for (std::uint32_t t = 0; t < out.labels.size(); ++t)
    members[std::size_t(out.labels[t])].push_back(t);
  for (std::size_t n = 0; n < segments; ++n) {
    if (members[n].empty())
      throw InputError(source, "segment " + rig.segments[n].name,
                       "no part of the scan is nearest this segment's bone: is the scan of the "
                       "whole hand, in the reference pose, and placed on the rig's markers?");
    out.pieces.push_back(close_piece(scan, members[n]));
  }
  return out;
}

}  // namespace glovebake
