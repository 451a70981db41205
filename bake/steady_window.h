#pragma once
// The steadiest part of a static hold: which glove samples and which marker frames of a
// posture example's two sessions describe the grasp best (`glovebake examples`). No files.

#include <cstddef>
#include <optional>
#include <span>

#include "core/glove_take.h"
#include "core/markers.h"

namespace glovebake {

/// Samples first..last (row indices, inclusive) of a glove hold: the window of `length_s`
/// seconds whose sensors vary least.
struct GloveWindow {
  std::size_t first = 0, last = 0;
  double t0_s = 0.0, t1_s = 0.0;  // times_s[first], times_s[last]: the manifest's glove_window
  double spread = 0.0;            // summed over the sensors: the variance of its samples in the
                                  // window, raw units squared (what is minimised)
  double max_range = 0.0;         // the largest max - min of one sensor within it, raw units
  std::size_t max_range_sensor = 0;
};

/// Among the windows that start at a sample and reach `length_s` (> 0) seconds later (to 1 us)
/// with every sensor sampled at least once, the one whose sensors' variances (dropouts skipped)
/// sum least; the earliest of equals. A variance, not the sum of steps: a noisy glove's steps
/// add up over a still hold faster than a slow reach's. nullopt when the hold is shorter than
/// `length_s` or no window has every sensor. O(frames · sensors).
std::optional<GloveWindow> steadiest_glove_window(const GloveTake& take, double length_s);

/// Frames first..last (0-based rows, inclusive) of a marker capture.
struct MarkerWindow {
  std::size_t first = 0, last = 0;
  double spread_mm2 = 0.0;  // summed over the markers: mean squared distance from the marker's
                            // mean over the window (what is minimised)
};

/// Among the runs of `frames` (>= 1) consecutive frames where every one of `markers` (indices
/// into data.labels) is present, the one with the least summed spread; the earliest of equals.
/// nullopt when there is none. O(frames · markers) for the choice.
std::optional<MarkerWindow> steadiest_marker_window(const MarkerData& data,
                                                    std::span<const std::size_t> markers,
                                                    std::size_t frames);

/// How far the hand moved within rows first..last: the largest distance of one marker's running
/// mean over `smoothing_frames` rows (centred, cut at the window's ends: the optical system's
/// jitter is not motion) from its mean over the window, mm; with the marker and the row.
/// Every one of `markers` must be present in every row of the window.
struct MarkerMotion {
  double mm = 0.0;
  std::size_t marker = 0, frame = 0;  // index into data.labels, row
};
MarkerMotion marker_motion(const MarkerData& data, std::span<const std::size_t> markers,
                           std::size_t first, std::size_t last, std::size_t smoothing_frames);

}  // namespace glovebake
