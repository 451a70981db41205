// glovebake segment's split (scan/segment_scan.h) on the sample's fused scans, whose triangles
// remember the segment they came from: the share of the area put on the right segment, every
// piece closed, outward and free of self-intersections, the pieces' volumes adding up to the
// scan's; and placing a scan from markers picked on it.

#include "scan/segment_scan.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "core/errors.h"
#include "importers/check_mesh.h"
#include "samples/fused_scan.h"
#include "samples/sample_hand.h"

namespace glovebake {
namespace {

std::vector<PostureExample> examples_of(const SampleHand& hand) {
  std::vector<PostureExample> out;
  for (const SampleExample& e : hand.examples()) out.push_back(e.example);
  return out;
}

// The share of the scan's area given to the segment it is the surface of.
double right_share(const FusedScan& scan, const SegmentedScan& result) {
  double total = 0.0, hit = 0.0;
  const auto& p = scan.mesh.positions_mm;
  for (std::size_t t = 0; t < scan.mesh.triangles.size(); ++t) {
    const auto& tri = scan.mesh.triangles[t];
    const double a = 0.5 * (p[tri[1]] - p[tri[0]]).cross(p[tri[2]] - p[tri[0]]).norm();
    total += a;
    if (result.labels[t] == scan.labels[t]) hit += a;
  }
  return hit / total;
}

void expect_sound_pieces(const SampleHand& hand, const FusedScan& scan,
                         const SegmentedScan& result) {
  ASSERT_EQ(result.pieces.size(), hand.rig().segments.size());
  double volume = 0.0;
  std::size_t triangles = 0;
  for (std::size_t n = 0; n < result.pieces.size(); ++n) {
    SCOPED_TRACE(hand.rig().segments[n].name);
    const ScanPiece& piece = result.pieces[n];
    EXPECT_TRUE(piece.closed);
    EXPECT_TRUE(piece.outward);
    EXPECT_FALSE(piece.self_intersecting);
    for (const std::string& f : piece.findings) ADD_FAILURE() << f;
    EXPECT_GE(piece.cuts, 1);
    EXPECT_GT(piece.cut_area_mm2, 0.0);
    // What check_mesh says of the mesh as it will be written.
    const MeshReport report = check_mesh(piece.mesh);
    EXPECT_TRUE(report.closed && report.outward && !report.self_intersecting);
    EXPECT_NEAR(report.volume_mm3, piece.volume_mm3, 1e-6 * piece.volume_mm3);
    volume += piece.volume_mm3;
    triangles += piece.scan_triangles;
  }
  // The caps part the scan's inside between the pieces: their volumes add up to the scan's.
  EXPECT_EQ(triangles, scan.mesh.triangles.size());
  const double scan_volume = check_mesh(scan.mesh).volume_mm3;
  EXPECT_NEAR(volume, scan_volume, 0.02 * scan_volume);
}

TEST(SegmentScan, PutsTheSampleScanOnItsSegmentsAndClosesEveryPiece) {
  const SampleHand hand{SampleOptions{}};
  const FusedScan scan = fused_scan(hand);
  const SegmentedScan result = segment_scan(scan.mesh, hand.rig(), examples_of(hand), "scan");
  const double share = right_share(scan, result);
  std::printf("the sample's scan: %.2f %% of the area on its segment\n", 100.0 * share);
  EXPECT_GE(share, 0.98);
  expect_sound_pieces(hand, scan, result);
  // The joints came from the examples.
  for (std::size_t n = 1; n < result.joints.size(); ++n)
    EXPECT_GE(result.joints[n].examples, 5) << hand.rig().segments[n].name;

  // Without examples the template's proportions place the joints: nearly as good here, where
  // they were measured.
  const SegmentedScan plain = segment_scan(scan.mesh, hand.rig(), {}, "scan");
  std::printf("without examples: %.2f %%\n", 100.0 * right_share(scan, plain));
  EXPECT_GE(right_share(scan, plain), 0.97);
  expect_sound_pieces(hand, scan, plain);
}

TEST(SegmentScan, HandsOfOtherDesignsToo) {
  // A smaller left hand and a larger one with plain hinges, each with its own seed.
  for (int which = 0; which < 2; ++which) {
    SCOPED_TRACE(which == 0 ? "left, size 0.9" : "hinges, size 1.1");
    SampleOptions options;
    options.seed = 7 + std::uint64_t(which);
    options.design.size_scale = which == 0 ? 0.9 : 1.1;
    options.design.left = which == 0;
    if (which == 1) options.design.joints = JointDesign::hinge;
    const SampleHand hand(options);
    const FusedScan scan = fused_scan(hand);
    const SegmentedScan result = segment_scan(scan.mesh, hand.rig(), examples_of(hand), "scan");
    std::printf("%s: %.2f %%\n", which == 0 ? "left, size 0.9" : "hinges, size 1.1",
                100.0 * right_share(scan, result));
    EXPECT_GE(right_share(scan, result), 0.98);
    expect_sound_pieces(hand, scan, result);
  }
}

TEST(SegmentScan, ASegmentTheScanLacksIsNamed) {
  // Only the forearm's and the palm's surfaces: the fingers get nothing.
  const SampleHand hand{SampleOptions{}};
  TriangleMesh part = hand.meshes()[0];
  try {
    segment_scan(part, hand.rig(), {}, "arm.ply");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("arm.ply"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("segment palm"), std::string::npos) << e.what();
  }
  EXPECT_THROW(segment_scan(TriangleMesh{}, hand.rig(), {}, "empty.ply"), InputError);
}

TEST(PlaceScan, FindsTheUnitAndTheScannersFrame) {
  const SampleHand hand{SampleOptions{}};
  const HandRig& rig = hand.rig();
  const FusedScan scan = fused_scan(hand, 3.0);
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d shift_mm(400.0, -120.0, 90.0);
  for (const auto& [unit, mm] :
       {std::pair<std::string, double>{"m", 1000.0}, {"cm", 10.0}, {"mm", 1.0}}) {
    SCOPED_TRACE(unit);
    // The scan as the scanner wrote it (its frame, its unit), and the markers picked on it
    // (millimetres, the scanner's frame, 0.3 mm picking error).
    TriangleMesh raw = scan.mesh;
    for (Eigen::Vector3f& p : raw.positions_mm)
      p = ((turn.transpose() * p.cast<double>() + shift_mm) / mm).cast<float>();
    std::vector<Eigen::Vector3d> picked;
    for (std::size_t m = 0; m < rig.reference_mm.size(); ++m) {
      const Eigen::Vector3d jitter(0.3 * std::sin(3.0 * m), 0.3 * std::cos(5.0 * m),
                                   0.3 * std::sin(7.0 * m));
      picked.push_back(turn.transpose() * (rig.reference_mm[m] + jitter) + shift_mm);
    }
    picked[4] = Eigen::Vector3d::Constant(std::nan(""));  // not picked
    const ScanPlacement placement = place_scan(raw, picked, rig, "picked.trc");
    EXPECT_EQ(placement.units, unit);
    EXPECT_EQ(placement.scale, mm);
    EXPECT_EQ(placement.markers, int(rig.reference_mm.size()) - 1);
    EXPECT_LT(placement.rms_mm, 0.6);
    EXPECT_LT(placement.on_surface_mm, 8.0);
    EXPECT_LT((placement.rotation - turn).norm(), 1e-2);
    const TriangleMesh back = placed(raw, placement);
    for (std::size_t v = 0; v < back.vertex_count(); v += 997)
      EXPECT_LT((back.positions_mm[v] - scan.mesh.positions_mm[v]).norm(), 0.5f);
  }
  std::vector<Eigen::Vector3d> two(rig.reference_mm.size(),
                                   Eigen::Vector3d::Constant(std::nan("")));
  two[0] = rig.reference_mm[0];
  two[1] = rig.reference_mm[1];
  EXPECT_THROW(place_scan(scan.mesh, two, rig, "picked.trc"), InputError);
  std::vector<Eigen::Vector3d> far = rig.reference_mm;
  for (Eigen::Vector3d& p : far) p += Eigen::Vector3d(500.0, 0.0, 0.0);
  EXPECT_THROW(place_scan(scan.mesh, far, rig, "picked.trc"), InputError);
}

TEST(SegmentScan, OverlappingShellsStayWhole) {
  // The sample's 18 segment meshes as they are, overlapping at the joints: a scanner that gives
  // a shell per part. Each shell goes whole to its own segment and needs no cap.
  const SampleHand hand{SampleOptions{}};
  FusedScan shells;
  for (std::size_t n = 0; n < hand.meshes().size(); ++n) {
    const TriangleMesh& m = hand.meshes()[n];
    const auto base = std::uint32_t(shells.mesh.positions_mm.size());
    shells.mesh.positions_mm.insert(shells.mesh.positions_mm.end(), m.positions_mm.begin(),
                                    m.positions_mm.end());
    for (const auto& t : m.triangles) {
      shells.mesh.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
      shells.labels.push_back(std::uint8_t(n));
    }
  }
  const SegmentedScan result = segment_scan(shells.mesh, hand.rig(), examples_of(hand), "shells");
  EXPECT_GE(right_share(shells, result), 0.999);
  for (std::size_t n = 0; n < result.pieces.size(); ++n) {
    SCOPED_TRACE(hand.rig().segments[n].name);
    EXPECT_TRUE(result.pieces[n].closed && result.pieces[n].outward &&
                !result.pieces[n].self_intersecting);
  }
}

TEST(SegmentScan, AnOpenScanCutAtTheForearm) {
  // A scanner's view ends partway up the forearm: the forearm piece gets one cap more.
  const SampleHand hand{SampleOptions{}};
  const FusedScan fused = fused_scan(hand);
  FusedScan open;
  open.mesh.positions_mm = fused.mesh.positions_mm;
  for (std::size_t t = 0; t < fused.mesh.triangles.size(); ++t) {
    const auto& tri = fused.mesh.triangles[t];
    if (fused.mesh.positions_mm[tri[0]].y() < -70.0f) continue;
    open.mesh.triangles.push_back(tri);
    open.labels.push_back(fused.labels[t]);
  }
  ASSERT_FALSE(check_mesh(open.mesh).closed);
  const SegmentedScan result = segment_scan(open.mesh, hand.rig(), examples_of(hand), "open");
  std::printf("open at the forearm: %.2f %%\n", 100.0 * right_share(open, result));
  EXPECT_GE(right_share(open, result), 0.97);
  for (std::size_t n = 0; n < result.pieces.size(); ++n) {
    SCOPED_TRACE(hand.rig().segments[n].name);
    EXPECT_TRUE(result.pieces[n].closed && result.pieces[n].outward &&
                !result.pieces[n].self_intersecting);
  }
}

}  // namespace
}  // namespace glovebake
