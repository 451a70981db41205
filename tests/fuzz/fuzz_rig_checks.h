#pragma once
// The HandRig invariants (core/hand.h) that read_hand and read_model establish, for the targets.

#include <cstddef>
#include <set>
#include <string>

#include "core/hand.h"
#include "tests/fuzz/fuzz_support.h"

namespace glovebake::fuzz {

inline void check_rig(const HandRig& rig) {
  GLOVEBAKE_FUZZ_CHECK(!rig.segments.empty() && rig.segments[0].parent == -1);
  GLOVEBAKE_FUZZ_CHECK(rig.reference_mm.size() == rig.marker_names.size());
  std::set<std::string> names;
  for (std::size_t i = 0; i < rig.segments.size(); ++i) {
    const Segment& s = rig.segments[i];
    GLOVEBAKE_FUZZ_CHECK(names.insert(s.name).second);
    GLOVEBAKE_FUZZ_CHECK(i == 0 ? s.parent == -1 : (s.parent >= 0 && s.parent < int(i)));
    GLOVEBAKE_FUZZ_CHECK(i == 0 ? s.sensor == -1 : s.sensor >= 0);
    GLOVEBAKE_FUZZ_CHECK(s.sensor < int(rig.sensors.size()));
    GLOVEBAKE_FUZZ_CHECK(s.markers.size() >= 3);
    for (int m : s.markers) GLOVEBAKE_FUZZ_CHECK(m >= 0 && m < int(rig.marker_names.size()));
  }
}

}  // namespace glovebake::fuzz
