// Segment surfaces: every segment is swept along its distal axis through convex sections in
// parallel planes at strictly increasing heights, closed by two poles, so each mesh is closed,
// a topological sphere and free of self-intersections by construction.

#include <cmath>
#include <numbers>

#include "samples/hand_model.h"

namespace glovebake::sample_model {
namespace {

struct Ring {
  double y;  // along the distal axis, mm from the origin
  CrossSection section;
  double scale;  // of the section about its centre (domes shrink it toward the poles)
};

std::vector<Ring> rings_of(const SegmentShape& shape) {
  std::vector<Ring> rings;
  const CrossSection start = section_at(shape, 0.0), end = section_at(shape, 1.0);
  for (int k = shape.cap_rings; k >= 1; --k) {
    const double alpha = k * (std::numbers::pi / 2.0) / (shape.cap_rings + 1);
    rings.push_back({shape.y0 - shape.cap0 * std::sin(alpha), start, std::cos(alpha)});
  }
  for (int i = 0; i < shape.body_rings; ++i) {
    const double t = static_cast<double>(i) / (shape.body_rings - 1);
    rings.push_back({shape.y0 + t * (shape.y1 - shape.y0), section_at(shape, t), 1.0});
  }
  for (int k = 1; k <= shape.cap_rings; ++k) {
    const double alpha = k * (std::numbers::pi / 2.0) / (shape.cap_rings + 1);
    rings.push_back({shape.y1 + shape.cap1 * std::sin(alpha), end, std::cos(alpha)});
  }
  return rings;
}

}  // namespace

TriangleMesh build_mesh(const SegmentShape& shape) {
  const std::vector<Ring> rings = rings_of(shape);
  const int around = shape.around;
  const double p = 2.0 / shape.exponent;
  auto world = [&](double x, double y, double z) {
    const Eigen::Vector3d w =
        shape.origin + x * shape.lateral + y * shape.distal + z * shape.dorsal;
    return Eigen::Vector3f(w.cast<float>());
  };

  TriangleMesh mesh;
  const CrossSection start = section_at(shape, 0.0), end = section_at(shape, 1.0);
  mesh.positions_mm.push_back(
      world(start.lateral_centre, shape.y0 - shape.cap0, start.dorsal_centre));
  for (const Ring& ring : rings) {
    const CrossSection& c = ring.section;
    for (int j = 0; j < around; ++j) {
      const double phi = 2.0 * std::numbers::pi * j / around;
      mesh.positions_mm.push_back(
          world(c.lateral_centre + ring.scale * c.half_width * spow(std::cos(phi), p), ring.y,
                c.dorsal_centre + ring.scale * c.half_thickness * spow(std::sin(phi), p)));
    }
  }
  mesh.positions_mm.push_back(world(end.lateral_centre, shape.y1 + shape.cap1, end.dorsal_centre));

  // Rings run counter-clockwise seen from the proximal pole (lateral -> dorsal), so these
  // windings face outward: fan (pole, j, j+1), bands (a, d, c) + (a, c, b), fan (pole, j+1, j).
  using Index = std::uint32_t;
  const Index pole0 = 0;
  const Index pole1 = static_cast<Index>(mesh.positions_mm.size() - 1);
  auto vertex = [&](std::size_t ring, int j) {
    return static_cast<Index>(1 + ring * around + (j % around));
  };
  for (int j = 0; j < around; ++j)
    mesh.triangles.push_back({pole0, vertex(0, j), vertex(0, j + 1)});
  for (std::size_t r = 0; r + 1 < rings.size(); ++r) {
    for (int j = 0; j < around; ++j) {
      const Index a = vertex(r, j), b = vertex(r, j + 1), c = vertex(r + 1, j + 1),
                  d = vertex(r + 1, j);
      mesh.triangles.push_back({a, d, c});
      mesh.triangles.push_back({a, c, b});
    }
  }
  const std::size_t last = rings.size() - 1;
  for (int j = 0; j < around; ++j)
    mesh.triangles.push_back({pole1, vertex(last, j + 1), vertex(last, j)});

  // Area-weighted vertex normals for smooth shading.
  std::vector<Eigen::Vector3d> normals(mesh.positions_mm.size(), Eigen::Vector3d::Zero());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.positions_mm[t[0]].cast<double>();
    const Eigen::Vector3d n = (mesh.positions_mm[t[1]].cast<double>() - a)
                                  .cross(mesh.positions_mm[t[2]].cast<double>() - a);
    for (Index i : t) normals[i] += n;
  }
  mesh.normals.reserve(normals.size());
  for (const Eigen::Vector3d& n : normals) mesh.normals.push_back(n.normalized().cast<float>());
  return mesh;
}

}  // namespace glovebake::sample_model
