#pragma once
// The reference-object grasps of the sample data set (internal to samples/).

#include <string>
#include <vector>

#include "samples/sample_hand.h"

namespace glovebake::sample_grasps {

/// A grasp as taught with its reference object. DIP angles that are NaN follow the PIP
/// loosely: the generator sets them to 2/3 PIP plus a per-posture variation.
struct Grasp {
  std::string name;
  HandPosture posture;
};

/// The 16 grasps recorded as posture examples (8 objects held two ways, plus the flat hand).
const std::vector<Grasp>& example_grasps();

/// The 17th posture, held out for evaluation.
const Grasp& evaluation_grasp();

/// The closed fist the "fist_to_open" take starts from.
HandPosture fist_posture();

}  // namespace glovebake::sample_grasps
