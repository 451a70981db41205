#include "core/motion.h"

namespace glovebake {

std::string motion_problem(const RigidMotion& m, std::string_view segment) {
  const std::string name = "segment '" + std::string(segment) + "': ";
  if (!m.rotation.coeffs().allFinite() || !m.translation_mm.allFinite())
    return name + "motion is not finite";
  if (!bakeable(m)) {
    return name + "rotation is not a unit quaternion (length " + std::to_string(m.rotation.norm()) +
           ")";
  }
  return {};
}

}  // namespace glovebake
