#pragma once
// A take's world motions read a block of frames at a time: how posing hands a take to the
// exporter without holding it whole in memory (a plain bake poses each block as it is written).

#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/motion.h"

namespace glovebake {

class MotionReader {
 public:
  virtual ~MotionReader() = default;
  /// The motions of frames begin .. begin + n − 1 for some n ≥ 1 (begin + n ≤ the take's
  /// frames), frame-major as PoseTrack::motions, valid until the next call. May throw
  /// InputError (e.g. a dropout), which the reader's user passes on.
  virtual std::span<const RigidMotion> read(std::size_t begin) = 0;
};

/// Per-frame values a baked file carries beside its animation (docs/formats.md, "glovebake's
/// extras"): one float per frame and column, frame-major, written as one accessor that the
/// animation's extras name under `key`.
struct FrameTable {
  std::string key;                   // the extras member, "glovebake_sensors", ...
  std::string unit;                  // "counts", "mm"
  std::vector<std::string> columns;  // sensor or segment names
  std::vector<float> values;         // frames × columns.size()
};

/// A take as the exporter reads it. Frame f is at time f / fps.
struct TakeStream {
  std::string name;  // the animation's name
  double fps = 0.0;
  std::size_t frames = 0;
  /// A new reader over the take: a user may open one per thread (concurrently) and use each
  /// from that thread only, in ascending frames.
  std::function<std::unique_ptr<MotionReader>()> open;
  /// The keys to write, one selection per rig segment (a keyframe reduction's result, see
  /// KeySelection); empty = every frame.
  std::vector<KeySelection> keys;
  std::vector<FrameTable> tables;  // each with frames × columns values
  /// A moving studio camera's world→camera at every frame (rig frame, mm): the camera node's
  /// keys in this take's animation. Empty: the camera (if any) stays where it is.
  std::vector<RigidMotion> camera_poses;
};

/// Whether the take's keys carry their values for every segment (a reduction's result): then
/// writing it reads no motion.
bool keys_hold_values(const TakeStream& take);

/// `track` as a TakeStream reading its rows in place (no copy): valid while `track` is.
TakeStream stream_of(const PoseTrack& track);

}  // namespace glovebake
