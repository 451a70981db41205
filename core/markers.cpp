#include "core/markers.h"

#include <algorithm>

namespace glovebake {

int MarkerData::find(std::string_view label) const {
  auto it = std::find(labels.begin(), labels.end(), label);
  return it == labels.end() ? -1 : static_cast<int>(it - labels.begin());
}

std::vector<Eigen::Vector3d> mean_positions(const MarkerData& data) {
  std::vector<Eigen::Vector3d> mean(data.marker_count(), Eigen::Vector3d::Zero());
  std::vector<std::size_t> count(data.marker_count(), 0);
  for (std::size_t f = 0; f < data.frame_count(); ++f) {
    for (std::size_t m = 0; m < data.marker_count(); ++m) {
      const Eigen::Vector3d& p = data.at(f, m);
      if (is_missing(p)) continue;
      mean[m] += p;
      ++count[m];
    }
  }
  for (std::size_t m = 0; m < mean.size(); ++m) {
    mean[m] = count[m] ? Eigen::Vector3d(mean[m] / double(count[m]))
                       : Eigen::Vector3d::Constant(kMissing);
  }
  return mean;
}

}  // namespace glovebake
