#pragma once
// The time offset between a root file and a glove take from a signal both really share: the
// forearm's angular speed, seen by the root track and by the glove's own IMU.

#include <span>
#include <string>

#include "core/root_track.h"

namespace glovebake {

struct RootSync {
  double offset_s = 0.0;     // root-file time = take time + offset_s
  double correlation = 0.0;  // Pearson r of the angular speeds at offset_s
  double runner_up = 0.0;    // the best r at least kSeparationS away from offset_s
  double runner_up_offset_s = 0.0;
};

/// Both tracks' angular speed |ω| (from consecutive tracked orientations) correlated over every
/// offset that keeps the take (imu: its times are take times) inside the root file's span,
/// coarse to fine (to a quarter of the take's sample step). Throws InputError(root.source,
/// "time", ...) when the answer is not trustworthy: the IMU hardly turns (nothing to sync on),
/// the best correlation is below kMinCorrelation, or another offset correlates nearly as well
/// (within kMinMargin): then --root-offset must be given.
RootSync sync_root(const RootTrack& root, const RootTrack& imu, const std::string& take);

inline constexpr double kMinCorrelation = 0.8;
inline constexpr double kMinMargin = 0.1;
inline constexpr double kSeparationS = 0.5;

}  // namespace glovebake
