#pragma once
// Cutting a take to a time window.

#include <cstddef>

#include "core/glove_take.h"

namespace glovebake {

/// The frames with t0_s <= time <= t1_s as [first, first + count): the run trim keeps, and the
/// window rezero measures. Throws InputError(take.name, "time") when no frame lies in it, naming
/// `window_name` ("trim window", "re-zero window") and the take's time span.
struct FrameRange {
  std::size_t first = 0;
  std::size_t count = 0;
};
FrameRange frames_in_window(const GloveTake& take, double t0_s, double t1_s,
                            const char* window_name);

/// The frames with t0_s <= time <= t1_s (the take's own time stamps, kept as they are;
/// resample restarts the times at 0). Precondition: t0_s <= t1_s (the CLI checks its --trim).
/// Throws InputError(take.name, "time") when no frame lies in the window, naming the take's
/// time span.
GloveTake trim(const GloveTake& take, double t0_s, double t1_s);

}  // namespace glovebake
