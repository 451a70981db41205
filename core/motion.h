#pragma once
// Rigid motions of segments: what posing produces and the exporter bakes.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace glovebake {

/// x ↦ rotation · x + translation_mm, millimetres, rig frame. For a posed segment: its motion
/// from reference pose 0 to the pose, in world coordinates (markers_posed = motion(p_0)).
struct RigidMotion {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();

  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return rotation * x + translation_mm; }
};

/// A baked take: per frame, per segment world motion from pose 0. Frame f is at time f / fps.
struct PoseTrack {
  std::string name;
  double fps = 0.0;
  std::size_t segment_count = 0;
  std::vector<RigidMotion> motions;  // frame-major: [frame * segment_count + segment]

  std::size_t frame_count() const { return segment_count ? motions.size() / segment_count : 0; }
  const RigidMotion& at(std::size_t frame, std::size_t segment) const {
    return motions[frame * segment_count + segment];
  }
};

/// The kept key frames of one segment (node): ascending frame indices into the track. A channel
/// with several keys always has the first and the last frame; a channel that the tolerance lets
/// hold one value has the single key {0} (the value of frame 0, held over the whole take).
struct KeySelection {
  std::vector<std::uint32_t> rotation_frames;
  std::vector<std::uint32_t> translation_frames;
};

}  // namespace glovebake
