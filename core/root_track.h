#pragma once
// The root segment (forearm) tracked through the studio: where world placement starts.

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "core/motion.h"

namespace glovebake {

/// The root segment's motion from its reference pose, at the times of the file it came from
/// (a marker file registered frame by frame, or a rigid body's poses made relative to a rest
/// moment). Millimetres, rig frame.
struct RootTrack {
  std::string source;                // the file, for errors and reports
  std::vector<double> times_s;       // the file's own times, increasing
  std::vector<RigidMotion> motions;  // one per time; meaningless where !tracked
  std::vector<char> tracked;         // per time: 0 = not enough markers / body not seen (a gap)
  /// Per time, the registration's RMS residual (mm) for a marker track; empty for a rigid body.
  std::vector<double> residual_mm;
  /// The point rotations are interpolated about (the root's reference marker centroid), so a
  /// forearm that moves in a straight line is interpolated along it.
  Eigen::Vector3d pivot_mm = Eigen::Vector3d::Zero();

  std::size_t size() const { return times_s.size(); }

  /// A track over `times` with nothing tracked yet (identity motions), for a reader to fill.
  static RootTrack untracked(std::string source, std::vector<double> times,
                             const Eigen::Vector3d& pivot) {
    RootTrack track;
    track.source = std::move(source);
    track.pivot_mm = pivot;
    track.motions.resize(times.size());
    track.tracked.assign(times.size(), 0);
    track.times_s = std::move(times);
    return track;
  }
};

}  // namespace glovebake
