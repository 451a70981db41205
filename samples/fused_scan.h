#pragma once
// The sample hand as a scanner gives it (`glovebake sample --scan`): one closed surface, the
// union of the 18 segment meshes in pose 0 re-meshed on a grid, with each triangle's segment
// kept for the tests of `glovebake segment`.

#include <cstdint>
#include <vector>

#include "core/markers.h"
#include "core/mesh.h"
#include "samples/sample_hand.h"

namespace glovebake {

struct FusedScan {
  TriangleMesh mesh;                 // rig frame, mm; closed, manifold, outward
  std::vector<std::uint8_t> labels;  // per triangle: the rig segment whose surface it is on
};

/// The zero set of min over segments of each mesh's signed distance, sampled on a grid of
/// `cell_mm` and triangulated by marching tetrahedra (six per cube, sharing the cube's
/// diagonal, so neighbouring cubes agree and the surface is closed). A triangle's label is the
/// segment nearest its centroid. Deterministic.
FusedScan fused_scan(const SampleHand& hand, double cell_mm = 1.5);

/// The scan as a scanner writes it, and the rig's markers picked on it: what `sample --scan`
/// writes (scan/hand_scan.ply, scan/picked_markers.trc).
struct ScannerFiles {
  TriangleMesh scan_m;  // the fused scan in the scanner's frame, metres
  MarkerData picked;    // one frame: the reference markers in the scanner's frame, mm, each
                        // with 0.3 mm of picking error (sd per coordinate)
};
ScannerFiles scanner_files(const SampleHand& hand, const FusedScan& scan);

}  // namespace glovebake
