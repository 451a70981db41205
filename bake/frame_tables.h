#pragma once
// The per-frame tables a bake writes beside each animation (docs/formats.md, "glovebake's
// extras"): the glove stream its keys were posed from, and the completion spread.

#include <string>
#include <vector>

#include "core/glove_take.h"
#include "core/take_stream.h"
#include "posing/calibrate.h"
#include "posing/coverage.h"

namespace glovebake {

/// Frames up to which the spread is computed at every frame; a longer take gets it at this many
/// evenly spaced frames, linearly interpolated between them (a one-hour take at 120 Hz would
/// otherwise spend longer on it than on its keys).
inline constexpr std::size_t kSpreadFrames = 36000;

/// "glovebake_sensors" (counts, one column per rig sensor: `uniform`'s rows as posed) and
/// "glovebake_spread" (mm, one column per rig segment: completion_spread_mm). `uniform` holds
/// the rig's sensors in rig order. `threads` ≥ 1.
std::vector<FrameTable> frame_tables(const HandModel& model, const SpreadModel& spread,
                                     const GloveTake& uniform, unsigned threads);

/// "take: completion spread median 1.2 mm, 95 % 2.9 mm, largest 6.1 mm (index_dist, frame
/// 233)": the spread table summed up over its frames (each frame's largest segment).
std::string spread_note(const std::string& take, const FrameTable& spread);

}  // namespace glovebake
