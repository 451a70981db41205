#include "samples/fused_scan.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <vector>

#include "importers/check_mesh.h"

namespace glovebake {
namespace {

// The fused scan is one closed, outward, self-intersection-free surface whose labels name every
// segment, covering the segments' outer surface: its area is below their total (the overlaps at
// the joints are inside) and its volume close to their union's.
TEST(FusedScan, IsOneClosedSurfaceLabelledBySegment) {
  const SampleHand hand{SampleOptions{}};
  const auto start = std::chrono::steady_clock::now();
  const FusedScan scan = fused_scan(hand);
  std::printf("fused scan: %zu vertices, %zu triangles in %.2f s\n", scan.mesh.vertex_count(),
              scan.mesh.triangles.size(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  ASSERT_EQ(scan.labels.size(), scan.mesh.triangles.size());
  const MeshReport report = check_mesh(scan.mesh);
  for (const std::string& f : report.findings) ADD_FAILURE() << f;
  EXPECT_TRUE(report.closed);
  EXPECT_TRUE(report.outward);
  EXPECT_FALSE(report.self_intersecting);

  std::vector<double> area(hand.meshes().size(), 0.0);
  for (std::size_t t = 0; t < scan.mesh.triangles.size(); ++t) {
    const auto& tri = scan.mesh.triangles[t];
    const auto& p = scan.mesh.positions_mm;
    area[scan.labels[t]] += 0.5 * (p[tri[1]] - p[tri[0]]).cross(p[tri[2]] - p[tri[0]]).norm();
  }
  double segments_area = 0.0, segments_volume = 0.0;
  for (std::size_t s = 0; s < hand.meshes().size(); ++s) {
    const MeshReport r = check_mesh(hand.meshes()[s]);
    segments_area += r.area_mm2;
    segments_volume += r.volume_mm3;
    EXPECT_GT(area[s], 0.1 * r.area_mm2) << hand.rig().segments[s].name;
    EXPECT_LT(area[s], 1.05 * r.area_mm2) << hand.rig().segments[s].name;
  }
  EXPECT_LT(report.area_mm2, segments_area);
  EXPECT_LT(report.volume_mm3, segments_volume);
  EXPECT_GT(report.volume_mm3, 0.8 * segments_volume);
}

}  // namespace
}  // namespace glovebake
