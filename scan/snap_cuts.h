#pragma once
// Moving the cuts between a scan's segments onto its creases: where two segments meet, the skin
// folds (a joint's crease, the valley between the palm's halves), and a scan of separately
// modelled segments shows the seam as a concave edge. Within a band around each boundary, the
// boundary is re-drawn as the cheapest cut between the two segments (a minimum s-t cut), an
// edge costing its length, much less where the surface is concave across it.

#include <cstddef>
#include <vector>

#include "core/mesh.h"

namespace glovebake {

struct SnapOptions {
  // Chosen on the sample's fused scan (docs/your-own-hand.md, "Splitting a scan"): wide enough
  // for the crease between the palm's halves, 10-15 mm from where their bones' bisector lies.
  double band_mm = 16.0;                 // how far from a boundary its cut may move
  double crease_curvature_per_mm = 0.1;  // concavity at which an edge costs 1/e of its length
  double stay_per_mm = 0.05;             // a triangle's cost of changing sides, per mm² of it
};

/// Re-draws every boundary between two labels of `labels` (one per triangle) inside the band;
/// triangles of other labels stay. Returns how many triangles changed label. The mesh should be
/// manifold where it matters: an edge of more than two triangles is not cut across.
std::size_t snap_cuts_to_creases(const TriangleMesh& mesh, std::vector<int>& labels,
                                 const SnapOptions& options = {});

}  // namespace glovebake
