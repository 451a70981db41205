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
/// evenly spaced frames, linearly interpolated between them. The spread moves slowly, and at
/// every frame it cost a one-hour take (432 000 frames) about 1 s more of its ~2 s bake here;
/// at 4096 frames it is under 0.2 s.
inline constexpr std::size_t kSpreadFrames = 4096;

/// "glovebake_sensors" (counts, one column per rig sensor: `uniform`'s rows as posed) and
/// "glovebake_spread" (mm, one column per rig segment: completion_spread_mm). `uniform` holds
/// the rig's sensors in rig order. `threads` ≥ 1.
std::vector<FrameTable> frame_tables(const HandModel& model, const SpreadModel& spread,
                                     const GloveTake& uniform, unsigned threads);

/// "take: completion spread median 1.2 mm, 95 % 2.9 mm, largest 6.1 mm (index_dist, frame
/// 233)": the spread table summed up over its frames (each frame's largest segment).
std::string spread_note(const std::string& take, const FrameTable& spread);

}  // namespace glovebake
