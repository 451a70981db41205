#pragma once
// What the kinematic and coupled fits first take from a segment's examples of weight > 0.

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "posing/example_transforms.h"

namespace glovebake {

struct UsedPhi {
  double lo = INFINITY, hi = -INFINITY;  // range of the driving sensor's φ
  double weight_sum = 0.0;
  std::vector<double> distinct;  // the distinct φ values, in example order
};

inline UsedPhi used_phi(std::span<const ExampleTransform> examples, std::span<const double> weights) {
  UsedPhi out;
  for (std::size_t k = 0; k < examples.size(); ++k) {
    if (!(weights[k] > 0.0)) continue;
    out.lo = std::min(out.lo, examples[k].phi);
    out.hi = std::max(out.hi, examples[k].phi);
    out.weight_sum += weights[k];
    if (std::find(out.distinct.begin(), out.distinct.end(), examples[k].phi) == out.distinct.end()) {
      out.distinct.push_back(examples[k].phi);
    }
  }
  return out;
}

}  // namespace glovebake
