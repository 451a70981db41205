#include "core/hand.h"

#include <algorithm>

namespace glovebake {
namespace {

template <class Range, class Key>
int index_of(const Range& range, std::string_view name, Key key) {
  auto it = std::find_if(range.begin(), range.end(), [&](const auto& x) { return key(x) == name; });
  return it == range.end() ? -1 : static_cast<int>(it - range.begin());
}

}  // namespace

int HandRig::find_segment(std::string_view name) const {
  return index_of(segments, name, [](const Segment& s) -> const std::string& { return s.name; });
}
int HandRig::find_sensor(std::string_view name) const {
  return index_of(sensors, name, [](const std::string& s) -> const std::string& { return s; });
}
int HandRig::find_marker(std::string_view name) const {
  return index_of(marker_names, name, [](const std::string& s) -> const std::string& { return s; });
}

std::vector<Eigen::Vector3d> present_reference_mm(const HandRig& rig, int segment) {
  std::vector<Eigen::Vector3d> out;
  for (int m : rig.segments[std::size_t(segment)].markers)
    if (rig.reference_mm[std::size_t(m)].allFinite())
      out.push_back(rig.reference_mm[std::size_t(m)]);
  return out;
}

}  // namespace glovebake
