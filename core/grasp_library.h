#pragma once
// The reference-object grasps a posture session chooses from (docs/your-own-hand.md, step 5):
// each grasp's object and the typical angles of the joints the glove's flexion sensors measure,
// so `glovebake plan` can say where on each sensor a grasp not yet recorded would land. Plain
// data.

#include <array>
#include <cstddef>
#include <span>
#include <string_view>

namespace glovebake {

/// The joints a grasp's angles are given for, by the template segment that turns at each
/// (core/hand_template.h): palm (wrist flexion), palm_ulnar (palm arch), thumb_meta (thumb
/// roll, opposition), thumb_prox (thumb MCP), thumb_dist (thumb IP), and per finger <finger>_prox
/// (MCP) and <finger>_mid (PIP). Each is the first segment its sensor drives.
inline constexpr std::size_t kGraspJointCount = 13;
std::span<const std::string_view, kGraspJointCount> grasp_joints();

struct ReferenceGrasp {
  std::string_view name;    // as the session's files are named: <name>.glove.csv, <name>.trc
  std::string_view object;  // what is held, and how
  /// Degrees from the open reference hand, in grasp_joints() order: flexion toward the palm
  /// positive (hyperextension negative), thumb_meta's positive swings the thumb across the palm.
  /// Typical adult values; a performer's own differ by a few degrees to a few tens.
  std::array<double, kGraspJointCount> angles_deg;
};

/// The library: the 16 grasps of the sample session (samples/grasps.cpp) and more objects
/// that reach further toward the joints' ends.
std::span<const ReferenceGrasp> reference_grasps();

}  // namespace glovebake
