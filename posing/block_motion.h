#pragma once
// Posed world motions of one segment for a block of frames, structure of arrays (plain data:
// shared by TakePoser, posing/pose.h, and its vector kernels, posing/pose_kernel.h).

#include <cstddef>

namespace glovebake {

inline constexpr std::size_t kPoseBlockFrames = 16;

/// Frame f < kPoseBlockFrames: rotation (w, x, y, z) = q[0..3][f], translation = t[0..2][f]
/// (mm, rig frame); the segment's motion from pose 0, as RigidMotion.
struct BlockMotion {
  double q[4][kPoseBlockFrames];
  double t[3][kPoseBlockFrames];
};

}  // namespace glovebake
