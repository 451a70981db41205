#pragma once
// What every marker reader promises (core/markers.h, importers/read_markers.h), for the targets.

#include <cmath>

#include "core/markers.h"
#include "tests/fuzz/fuzz_support.h"

namespace glovebake::fuzz {

inline void check_markers(const MarkerData& data) {
  GLOVEBAKE_FUZZ_CHECK(data.positions_mm.size() == data.frame_count() * data.marker_count());
  GLOVEBAKE_FUZZ_CHECK(std::isfinite(data.rate_hz) && data.rate_hz >= 0.0);
  for (double t : data.times_s) GLOVEBAKE_FUZZ_CHECK(std::isfinite(t));
  for (const Eigen::Vector3d& p : data.positions_mm) {
    // Present (finite in mm) or missing (all three NaN), never half of each or infinite.
    GLOVEBAKE_FUZZ_CHECK(p.allFinite() || p.array().isNaN().all());
  }
}

}  // namespace glovebake::fuzz
