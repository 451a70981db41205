#include "core/take_stream.h"

#include <algorithm>

namespace glovebake {
namespace {

// A PoseTrack read in runs of rows (no copy).
class TrackReader final : public MotionReader {
 public:
  explicit TrackReader(const PoseTrack& track) : track_(track) {}
  std::span<const RigidMotion> read(std::size_t begin) override {
    constexpr std::size_t kFrames = 256;
    const std::size_t n = std::min(kFrames, track_.frame_count() - begin);
    return std::span(track_.motions)
        .subspan(begin * track_.segment_count, n * track_.segment_count);
  }

 private:
  const PoseTrack& track_;
};

}  // namespace

bool keys_hold_values(const TakeStream& take) {
  return !take.keys.empty() &&
         std::all_of(take.keys.begin(), take.keys.end(), [](const KeySelection& k) {
           return !k.rotations.empty() && !k.translations_mm.empty();
         });
}

TakeStream stream_of(const PoseTrack& track) {
  return TakeStream{track.name,
                    track.fps,
                    track.frame_count(),
                    [&track] { return std::make_unique<TrackReader>(track); },
                    {},
                    {},
                    {}};
}

}  // namespace glovebake
