#pragma once
// The standard 18-segment hand: the tree, each segment's driving sensor and the glove's 18
// sensors, as the sample hand has them (samples/README.md) and `glovebake rig` builds a
// performer's rig from. Plain data.

#include <span>
#include <string_view>

namespace glovebake {

struct TemplateSegment {
  std::string_view name;
  std::string_view parent;  // empty for the root (the forearm)
  std::string_view sensor;  // empty for the root
};

/// forearm; palm (wrist_flex); palm_ulnar (palm_arch); thumb_meta, thumb_prox, thumb_dist
/// (thumb_roll, thumb_mcp, thumb_ip); per finger <finger>_prox (<finger>_mcp), <finger>_mid and
/// <finger>_dist (both <finger>_pip: the glove has no DIP sensor); index and middle hang from
/// palm, ring and little from palm_ulnar. Parents come before their children.
std::span<const TemplateSegment> template_segments();

/// The glove's 18 sensors in its channel order: the 11 flexion sensors, the 4 abduction sensors
/// between neighbouring fingers (thumb_index_abd ... ring_little_abd, which drive no segment),
/// palm_arch, wrist_flex, wrist_abd (also driving none).
std::span<const std::string_view> template_sensors();

/// Marker labels of the template: `<segment>_<k>`, k = 1, 2, 3 (more are allowed).
inline constexpr int kTemplateMarkersPerSegment = 3;

}  // namespace glovebake
