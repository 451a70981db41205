#pragma once
// A tracked root (the forearm, in the root file's own times and rate) sampled at a take's key
// times: the time offset between the two recordings, gaps, and the span they share.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "core/motion.h"
#include "core/root_track.h"

namespace glovebake {

struct RootTiming {
  double offset_s = 0.0;   // root-file time = take time + offset_s (the mocap usually starts first)
  double max_gap_s = 0.1;  // longest run without a tracked root that is interpolated over
  bool hold = false;       // a longer gap keeps the last tracked pose instead of failing
};

/// A run of the root file without a tracked pose that key times fell into.
struct RootGap {
  double t0_s = 0.0, t1_s = 0.0;    // the tracked poses on either side (root-file time)
  std::size_t first = 0, last = 0;  // the untracked frames (0-based); first > last: rows missing
  std::size_t keys = 0;             // key times inside it
  bool held = false;                // longer than max_gap_s: the pose before it was kept
};

struct RootSamples {
  std::vector<RigidMotion> motions;  // one per key time
  std::vector<RootGap> gaps;
};

/// The root at every `take_times_s` (the take's own time stamps of its key frames, increasing):
/// at root-file time τ = t + offset_s, between the tracked poses around τ, rotation by slerp and
/// the pivot linearly (blend_about). A gap is a run of untracked frames, or a step longer than
/// 2.5 median steps (missing rows). Throws InputError(track.source, ...) naming the take
/// (`take`), the times and what to do when a key time lies outside the tracked span or in a gap
/// longer than timing.max_gap_s without timing.hold.
RootSamples sample_root(const RootTrack& track, std::span<const double> take_times_s,
                        const RootTiming& timing, const std::string& take);

}  // namespace glovebake
