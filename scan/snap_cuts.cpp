#include "scan/snap_cuts.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <set>

#include "scan/mesh_edges.h"

namespace glovebake {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Neighbour {
  std::uint32_t triangle;
  double cost;  // of cutting the shared edge
};

// Dinic's maximum flow, then the source side of the minimum cut.
class MinCut {
 public:
  explicit MinCut(int nodes) : head_(std::size_t(nodes), -1) {}
  void add(int a, int b, double forward, double backward) {
    edges_.push_back({b, head_[std::size_t(a)], forward});
    head_[std::size_t(a)] = int(edges_.size()) - 1;
    edges_.push_back({a, head_[std::size_t(b)], backward});
    head_[std::size_t(b)] = int(edges_.size()) - 1;
  }
  std::vector<bool> source_side(int s, int t) {
    for (;;) {
      if (!levels(s, t)) break;
      next_ = head_;
      while (push(s, t, kInf) > 0.0) {
      }
    }
    std::vector<bool> side(head_.size(), false);
    for (std::size_t n = 0; n < head_.size(); ++n) side[n] = level_[n] >= 0;
    return side;
  }

 private:
  struct Edge {
    int to, next;
    double capacity;
  };
  bool levels(int s, int t) {
    level_.assign(head_.size(), -1);
    std::queue<int> q;
    level_[std::size_t(s)] = 0;
    q.push(s);
    while (!q.empty()) {
      const int a = q.front();
      q.pop();
      for (int e = head_[std::size_t(a)]; e >= 0; e = edges_[std::size_t(e)].next) {
        const Edge& edge = edges_[std::size_t(e)];
        if (edge.capacity > 1e-12 && level_[std::size_t(edge.to)] < 0) {
          level_[std::size_t(edge.to)] = level_[std::size_t(a)] + 1;
          q.push(edge.to);
        }
      }
    }
    return level_[std::size_t(t)] >= 0;
  }
  double push(int a, int t, double flow) {
    if (a == t) return flow;
    for (int& e = next_[std::size_t(a)]; e >= 0; e = edges_[std::size_t(e)].next) {
      Edge& edge = edges_[std::size_t(e)];
      if (edge.capacity <= 1e-12 || level_[std::size_t(edge.to)] != level_[std::size_t(a)] + 1)
        continue;
      const double pushed = push(edge.to, t, std::min(flow, edge.capacity));
      if (pushed > 0.0) {
        edge.capacity -= pushed;
        edges_[std::size_t(e ^ 1)].capacity += pushed;
        return pushed;
      }
    }
    return 0.0;
  }
  std::vector<int> head_, next_, level_;
  std::vector<Edge> edges_;
};

Eigen::Vector3d at(const TriangleMesh& mesh, std::uint32_t v) {
  return mesh.positions_mm[v].cast<double>();
}

}  // namespace

std::size_t snap_cuts_to_creases(const TriangleMesh& mesh, std::vector<int>& labels,
                                 const SnapOptions& options) {
  const std::size_t triangles = mesh.triangles.size();
  // Smoothed vertex normals: area-weighted face normals, averaged twice over the one-ring, so
  // the facets of a grid-made scan do not read as creases.
  std::vector<Eigen::Vector3d> normal(mesh.vertex_count(), Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> centroid(triangles);
  std::vector<double> area(triangles);
  std::vector<std::vector<std::uint32_t>> ring(mesh.vertex_count());
  for (std::size_t t = 0; t < triangles; ++t) {
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d n =
        (at(mesh, tri[1]) - at(mesh, tri[0])).cross(at(mesh, tri[2]) - at(mesh, tri[0]));
    centroid[t] = (at(mesh, tri[0]) + at(mesh, tri[1]) + at(mesh, tri[2])) / 3.0;
    area[t] = 0.5 * n.norm();
    for (int c = 0; c < 3; ++c) {
      normal[tri[std::size_t(c)]] += n;
      ring[tri[std::size_t(c)]].push_back(tri[std::size_t((c + 1) % 3)]);
    }
  }
  for (int round = 0; round < 2; ++round) {
    std::vector<Eigen::Vector3d> smoothed = normal;
    for (std::size_t v = 0; v < normal.size(); ++v)
      for (std::uint32_t u : ring[v]) smoothed[v] += normal[u].normalized();
    for (Eigen::Vector3d& n : smoothed)
      if (n.norm() > 0.0) n.normalize();
    normal = std::move(smoothed);
  }
  std::vector<Eigen::Vector3d> face_normal(triangles);
  for (std::size_t t = 0; t < triangles; ++t) {
    const auto& tri = mesh.triangles[t];
    face_normal[t] = (normal[tri[0]] + normal[tri[1]] + normal[tri[2]]).normalized();
  }

  // Neighbours across manifold edges, with the cost of cutting there.
  std::vector<std::vector<Neighbour>> neighbours(triangles);
  for (const auto& [edge, ts] : triangles_by_edge(mesh)) {
    if (ts.size() != 2) continue;
    const std::uint32_t a = ts[0], b = ts[1];
    const auto [u, v] = edge_vertices(edge);
    const Eigen::Vector3d p = at(mesh, u), q = at(mesh, v);
    const Eigen::Vector3d step = centroid[b] - centroid[a];
    const double step2 = std::max(step.squaredNorm(), 1e-12);
    const double curvature = (face_normal[b] - face_normal[a]).dot(step) / step2;  // < 0 concave
    const double concave = std::max(0.0, -curvature);
    const double cost = (p - q).norm() * std::exp(-concave / options.crease_curvature_per_mm);
    neighbours[a].push_back({b, cost});
    neighbours[b].push_back({a, cost});
  }

  // Every pair of labels that meet, once.
  std::set<std::pair<int, int>> pairs;
  for (std::uint32_t t = 0; t < triangles; ++t)
    for (const Neighbour& n : neighbours[t])
      if (labels[n.triangle] != labels[t])
        pairs.insert(
            {std::min(labels[t], labels[n.triangle]), std::max(labels[t], labels[n.triangle])});

  std::size_t changed = 0;
  std::vector<double> distance(triangles, kInf);
  std::vector<int> node(triangles, -1);
  for (const auto& [a, b] : pairs) {
    // The band: triangles of a or b within band_mm (along the surface) of their boundary.
    std::vector<std::uint32_t> band;
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    for (std::uint32_t t = 0; t < triangles; ++t) {
      if (labels[t] != a && labels[t] != b) continue;
      for (const Neighbour& n : neighbours[t]) {
        const int other = labels[n.triangle];
        if ((other == a || other == b) && other != labels[t]) {
          distance[t] = 0.0;
          queue.push({0.0, t});
          break;
        }
      }
    }
    if (queue.empty()) continue;
    while (!queue.empty()) {
      const auto [d, t] = queue.top();
      queue.pop();
      if (d > distance[t]) continue;
      band.push_back(t);
      for (const Neighbour& n : neighbours[t]) {
        const int l = labels[n.triangle];
        if (l != a && l != b) continue;
        const double next = d + (centroid[n.triangle] - centroid[t]).norm();
        if (next < distance[n.triangle] && next <= options.band_mm) {
          distance[n.triangle] = next;
          queue.push({next, n.triangle});
        }
      }
    }
    std::sort(band.begin(), band.end());
    band.erase(std::unique(band.begin(), band.end()), band.end());
    for (std::size_t i = 0; i < band.size(); ++i) node[band[i]] = int(i);
    const int source = int(band.size()), sink = source + 1;
    MinCut cut(sink + 1);
    bool has_source = false, has_sink = false;
    for (std::uint32_t t : band) {
      // Staying costs nothing, changing sides its area times stay_per_mm: a cut moves only to a
      // crease, not to wherever the surface is thinnest.
      const double stay = options.stay_per_mm * area[t];
      if (labels[t] == a) {
        cut.add(source, node[t], stay, 0.0);
      } else {
        cut.add(node[t], sink, stay, 0.0);
      }
      for (const Neighbour& n : neighbours[t]) {
        const int l = labels[n.triangle];
        if (node[n.triangle] >= 0) {
          if (t < n.triangle) cut.add(node[t], node[n.triangle], n.cost, n.cost);
        } else if (l == a) {
          cut.add(source, node[t], kInf, 0.0);  // beside the band's a side: stays a
          has_source = true;
        } else if (l == b) {
          cut.add(node[t], sink, kInf, 0.0);
          has_sink = true;
        }
      }
    }
    // A segment lying wholly inside the band has nothing to anchor it: leave the pair as it is.
    const std::vector<bool> side =
        has_source && has_sink ? cut.source_side(source, sink) : std::vector<bool>();
    for (std::uint32_t t : band) {
      const int now = side.empty() ? labels[t] : side[std::size_t(node[t])] ? a : b;
      if (now != labels[t]) labels[t] = now, ++changed;
      node[t] = -1;
      distance[t] = kInf;
    }
  }
  return changed;
}

}  // namespace glovebake
