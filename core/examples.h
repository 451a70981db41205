#pragma once
// Posture examples: a glove vector and the marker positions of the same grasp.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace glovebake {

struct PostureExample {
  std::string name;
  std::vector<double> phi;                  // one per HandRig::sensors (paper's Φ_k)
  std::vector<Eigen::Vector3d> markers_mm;  // one per HandRig::marker_names (p_k,j); NaN = missing
  std::string markers_file;  // the marker capture it was read from, for messages; may be empty
};

}  // namespace glovebake
