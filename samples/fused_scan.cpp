#include "samples/fused_scan.h"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <unordered_map>

#include "samples/sample_random.h"

namespace glovebake {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
using Side = CGAL::Side_of_triangle_mesh<Mesh, Kernel>;

// One segment's signed distance (negative inside), mm. Not movable: the tree points into the mesh.
class SignedDistance {
 public:
  SignedDistance(const SignedDistance&) = delete;
  SignedDistance& operator=(const SignedDistance&) = delete;
  explicit SignedDistance(const TriangleMesh& m) {
    std::vector<Mesh::Vertex_index> v;
    for (const Eigen::Vector3f& p : m.positions_mm)
      v.push_back(mesh_.add_vertex(Point(p.x(), p.y(), p.z())));
    for (const auto& t : m.triangles) mesh_.add_face(v[t[0]], v[t[1]], v[t[2]]);
    tree_ = std::make_unique<Tree>(faces(mesh_).first, faces(mesh_).second, mesh_);
    tree_->accelerate_distance_queries();
    side_ = std::make_unique<Side>(*tree_);
    for (const Eigen::Vector3f& p : m.positions_mm) {
      lo_ = lo_.cwiseMin(p.cast<double>());
      hi_ = hi_.cwiseMax(p.cast<double>());
    }
  }
  const Eigen::Vector3d& lo() const { return lo_; }
  const Eigen::Vector3d& hi() const { return hi_; }
  double operator()(const Eigen::Vector3d& p) const {
    const Point q(p.x(), p.y(), p.z());
    const double d = std::sqrt(tree_->squared_distance(q));
    return (*side_)(q) == CGAL::ON_BOUNDED_SIDE ? -d : d;
  }

 private:
  Mesh mesh_;
  std::unique_ptr<Tree> tree_;
  std::unique_ptr<Side> side_;
  Eigen::Vector3d lo_ = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi_ = -lo_;
};

// The picking error's random stream, after sample_hand.cpp's own (1..8, 100+).
constexpr std::uint64_t kScanStream = 9;

// Kuhn's six tetrahedra of a cube around its diagonal 0-7 (corner bits: x 1, y 2, z 4).
constexpr std::array<std::array<int, 4>, 6> kTets = {
    {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7}, {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}}};

}  // namespace

FusedScan fused_scan(const SampleHand& hand, double cell_mm) {
  std::vector<std::unique_ptr<SignedDistance>> segments;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const TriangleMesh& m : hand.meshes()) {
    segments.push_back(std::make_unique<SignedDistance>(m));
    lo = lo.cwiseMin(segments.back()->lo());
    hi = hi.cwiseMax(segments.back()->hi());
  }
  const double margin = 2.0 * cell_mm;
  lo -= Eigen::Vector3d::Constant(margin);
  hi += Eigen::Vector3d::Constant(margin);
  const Eigen::Array3i n = ((hi - lo) / cell_mm).array().ceil().cast<int>() + 1;
  const auto index = [&](int i, int j, int k) {
    return (std::size_t(k) * std::size_t(n.y()) + std::size_t(j)) * std::size_t(n.x()) +
           std::size_t(i);
  };
  const auto position = [&](int i, int j, int k) {
    return Eigen::Vector3d(lo + cell_mm * Eigen::Vector3d(i, j, k));
  };

  // min over the segments; far from a segment's box its distance does not matter (another's is
  // smaller, or the point is outside all of them).
  const double far = 1e6;
  std::vector<double> field(std::size_t(n.prod()), far);
  for (const auto& segment : segments) {
    const SignedDistance& s = *segment;
    const Eigen::Array3i a = ((s.lo() - lo).array() / cell_mm - 2.0).floor().cast<int>().max(0);
    const Eigen::Array3i b = ((s.hi() - lo).array() / cell_mm + 2.0).ceil().cast<int>().min(n - 1);
    for (int k = a.z(); k <= b.z(); ++k)
      for (int j = a.y(); j <= b.y(); ++j)
        for (int i = a.x(); i <= b.x(); ++i) {
          double& f = field[index(i, j, k)];
          f = std::min(f, s(position(i, j, k)));
        }
  }
  // No sample on or next to the surface: the crossings on the edges around it would fall on one
  // point and make triangles without area.
  const double least = 1e-3 * cell_mm;
  for (double& f : field)
    if (std::abs(f) < least) f = f < 0.0 ? -least : least;

  FusedScan scan;
  std::unordered_map<std::uint64_t, std::uint32_t> on_edge;
  const auto crossing = [&](std::size_t a, std::size_t b, const Eigen::Vector3d& pa,
                            const Eigen::Vector3d& pb) -> std::uint32_t {
    const std::uint64_t key =
        a < b ? std::uint64_t(a) * field.size() + b : std::uint64_t(b) * field.size() + a;
    const auto found = on_edge.find(key);
    if (found != on_edge.end()) return found->second;
    const double fa = field[a], fb = field[b];
    const Eigen::Vector3d p = pa + fa / (fa - fb) * (pb - pa);
    const auto id = std::uint32_t(scan.mesh.positions_mm.size());
    scan.mesh.positions_mm.push_back(p.cast<float>());
    on_edge.emplace(key, id);
    return id;
  };
  const auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c,
                       const Eigen::Vector3d& outward) {
    const Eigen::Vector3f& pa = scan.mesh.positions_mm[a];
    const Eigen::Vector3f& pb = scan.mesh.positions_mm[b];
    const Eigen::Vector3f& pc = scan.mesh.positions_mm[c];
    const Eigen::Vector3d normal = (pb - pa).cross(pc - pa).cast<double>();
    if (normal.dot(outward) < 0.0) std::swap(b, c);
    scan.mesh.triangles.push_back({a, b, c});
  };

  for (int k = 0; k + 1 < n.z(); ++k)
    for (int j = 0; j + 1 < n.y(); ++j)
      for (int i = 0; i + 1 < n.x(); ++i) {
        std::array<std::size_t, 8> id;
        std::array<Eigen::Vector3d, 8> p;
        bool any_in = false, any_out = false;
        for (int c = 0; c < 8; ++c) {
          const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
          id[c] = index(i + di, j + dj, k + dk);
          p[c] = position(i + di, j + dj, k + dk);
          (field[id[c]] < 0.0 ? any_in : any_out) = true;
        }
        if (!any_in || !any_out) continue;
        for (const auto& tet : kTets) {
          std::array<int, 4> in{}, out{};
          int ni = 0, no = 0;
          for (int c : tet) (field[id[c]] < 0.0 ? in[ni++] : out[no++]) = c;
          if (ni == 0 || no == 0) continue;
          Eigen::Vector3d from = Eigen::Vector3d::Zero(), to = Eigen::Vector3d::Zero();
          for (int x = 0; x < ni; ++x) from += p[in[x]] / ni;
          for (int x = 0; x < no; ++x) to += p[out[x]] / no;
          const Eigen::Vector3d outward = to - from;
          const auto e = [&](int a, int b) { return crossing(id[a], id[b], p[a], p[b]); };
          if (ni == 1) {
            add(e(in[0], out[0]), e(in[0], out[1]), e(in[0], out[2]), outward);
          } else if (no == 1) {
            add(e(in[0], out[0]), e(in[1], out[0]), e(in[2], out[0]), outward);
          } else {
            const std::uint32_t a = e(in[0], out[0]), b = e(in[0], out[1]), c = e(in[1], out[1]),
                                d = e(in[1], out[0]);
            add(a, b, c, outward);
            add(a, c, d, outward);
          }
        }
      }

  scan.labels.reserve(scan.mesh.triangles.size());
  for (const auto& t : scan.mesh.triangles) {
    const Eigen::Vector3d c =
        (scan.mesh.positions_mm[t[0]] + scan.mesh.positions_mm[t[1]] + scan.mesh.positions_mm[t[2]])
            .cast<double>() /
        3.0;
    std::size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t s = 0; s < segments.size(); ++s) {
      if (((c - segments[s]->lo()).array() < -margin).any() ||
          ((c - segments[s]->hi()).array() > margin).any())
        continue;
      const double d = std::abs((*segments[s])(c));
      if (d < best_d) best_d = d, best = s;
    }
    scan.labels.push_back(std::uint8_t(best));
  }
  return scan;
}

ScannerFiles scanner_files(const SampleHand& hand, const FusedScan& scan) {
  // The scanner's frame: turned and moved against the rig's, as a turntable scanner leaves it.
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(35.0 * M_PI / 180.0, Eigen::Vector3d(1.0, -2.0, 0.5).normalized())
          .toRotationMatrix();
  const Eigen::Vector3d shift_mm(310.0, 120.0, 850.0);
  ScannerFiles out;
  out.scan_m = scan.mesh;
  for (Eigen::Vector3f& p : out.scan_m.positions_mm)
    p = ((turn * p.cast<double>() + shift_mm) / 1000.0).cast<float>();
  const HandRig& rig = hand.rig();
  auto rng = sample_random::stream(hand.options().seed, kScanStream);
  out.picked.labels = rig.marker_names;
  out.picked.rate_hz = 100.0;  // one frame; TRC states a rate
  out.picked.times_s = {0.0};
  for (const Eigen::Vector3d& p : rig.reference_mm) {
    const Eigen::Vector3d error(0.3 * sample_random::normal(rng), 0.3 * sample_random::normal(rng),
                                0.3 * sample_random::normal(rng));
    out.picked.positions_mm.push_back(turn * (p + error) + shift_mm);
  }
  return out;
}

}  // namespace glovebake
