#pragma once
// Keyframe reduction with a guaranteed bound: which keys (frames and stored values) the
// exporter has to write so that, interpolated the way glTF does (LINEAR: slerp / lerp), every
// segment's points stay within a tolerance of the full animation at every frame.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "core/hand.h"
#include "core/mesh.h"
#include "core/motion.h"
#include "core/take_stream.h"

namespace glovebake {

struct KeyReduction {
  std::vector<KeySelection> segments;  // one per rig segment
  /// Keys of the unreduced channels, counted as the exporter writes them today: every frame,
  /// or 1 for a channel constant to the exporter's test (1e-6 mm, 1e-9 quaternion units).
  std::size_t keys_before = 0;
  std::size_t keys_after = 0;  // sum of all rotation_frames and translation_frames sizes
  /// Composed error of the selection: max over frames, segments and points of the distance
  /// between the reduced and the full animation (evaluate_reduction), mm. <= tolerance_mm.
  double max_error_mm = 0.0;
  int refinement_passes = 0;  // verification passes that had to insert keys (most of any window)
  /// How much the full animation jitters from frame to frame: the median over frames of the
  /// largest distance of a checked point between the animation and its 5-frame centred mean
  /// (mm; 0 when not reduced). A tolerance below it has to follow the noise, so most keys stay;
  /// smoothing the take (--smooth) first is what makes such a take small.
  double jitter_mm = 0.0;
};

/// Where a selection is worst.
struct ReductionError {
  double max_error_mm = 0.0;
  std::size_t frame = 0;
  std::size_t segment = 0;
};

/// Keys are selected in independent windows of this many frames: window i covers frames
/// [i·W, min((i + 1)·W, n − 1)], neighbours share their end frame, and every channel that moves
/// has a key there. So a window's selection and its checks need only its own frames (memory
/// does not grow with the take) and windows run on any number of threads with one result.
inline constexpr std::size_t kReduceWindowFrames = 2048;

/// Selects the keys to write for `take` (read through its stream, each window's frames once
/// for the statistics below and once for the selection; a reader per thread).
///
/// Channels are the node-local TRS of the glTF node tree (write_gltf), computed in the rig
/// frame in mm (the exporter's rig→glTF map C is a fixed rotation and scale, which slerp and
/// lerp commute with, so the selection holds there as well):
///   W_n(k) = M_n(k) · Translation(pivot_n),   L_n(k) = W_parent(k)⁻¹ · W_n(k)  (root: W_0).
/// Key values are the kept frames' own, rounded to their storage: translations float metres,
/// rotations normalised shorts where their rounding moves the segment's subtree points by at
/// most 5 % of the tolerance, else floats (KeySelection); rotation signs are continuous from key
/// to key (kept neighbours always have a positive dot product, so the long way round never
/// arises). Interpolation between kept keys: slerp for the stored rotations renormalised (the
/// glTF / shortest-arc form), lerp for translations, the parameter linear in the key times as
/// the file stores them (float(k / fps) seconds, the frame index when fps is not positive),
/// which is what a viewer interpolates with. The reduced world motions are recomposed root to
/// leaf.
///
/// What needs the whole take is decided first, from per-channel maxima gathered window by
/// window: a channel constant over the take (the exporter's test: 1e-6 mm, 1e-9 quaternion
/// units) or one whose holding frame 0's value costs at most a small share of the tolerance
/// (half of it, split over the channels of its longest chain) holds one key {0} over the whole
/// take; a single key at the rest value (identity rotation; translation pivot − parent pivot)
/// is an omitted channel. Every other channel is selected per window: a Douglas–Peucker pass on
/// an estimate of its own error (slerp stepped frame by frame, points weighted by their
/// distance from the node), then passes that compose every segment exactly and add keys to the
/// channel that contributes most where a point is off.
///
/// Points checked per segment: its finite reference markers (rig.reference_mm) and, when
/// `meshes` is given (empty, or one per segment), the 8 corners of each non-empty mesh's
/// bounding box. The error of a rigid-motion difference is convex in the point, so the box
/// corners bound every mesh vertex (and every marker inside the box, which is then not checked).
///
/// Guarantee: the returned selection, as stored, has evaluate_reduction(...) <= tolerance_mm,
/// checked over every frame by a final pass from scratch (window by window; each window is a
/// complete interpolation of its frames). Should it fail (errors at rounding level) in a window,
/// that window keeps every frame; should that fail too, the take keeps every frame as floats.
/// tolerance_mm <= 0 keeps every frame of every non-constant channel (float values of the
/// frames). Preconditions: the stream's rows have rig.segments.size() motions per frame,
/// pivots_mm one finite point per segment (rig frame, pose 0, mm: GltfSummary::pivots_mm or
/// estimate_pivots_mm), tolerance_mm either <= 0 or >= 1e-6.
/// Throws InputError("take '<name>'", "frame <f>") for the take's first motion that is not
/// bakeable (core/motion.h: the exporter's check and text), and passes on what the reader throws.
/// `progress` (may be empty; called from the calling thread) is told the steps done of the
/// steps there are (each window twice: its statistics, its selection), for a progress bar.
/// `threads` (≥ 1) windows are reduced at once; the result does not depend on it.
KeyReduction reduce_keys(
    const TakeStream& take, const HandRig& rig, std::span<const Eigen::Vector3d> pivots_mm,
    double tolerance_mm, std::span<const TriangleMesh> meshes = {},
    const std::function<void(std::size_t done, std::size_t total)>& progress = {},
    unsigned threads = 1);

/// The same for a whole track (read in place: stream_of(track)).
KeyReduction reduce_keys(
    const PoseTrack& track, const HandRig& rig, std::span<const Eigen::Vector3d> pivots_mm,
    double tolerance_mm, std::span<const TriangleMesh> meshes = {},
    const std::function<void(std::size_t done, std::size_t total)>& progress = {},
    unsigned threads = 1);

/// The composed error of `selection` (one per segment; each channel: ascending frames, either
/// one key or first and last included; its values as stored, or none: then the frames' own
/// values as the exporter writes them, float), computed from scratch over every frame as
/// described for reduce_keys, with the same points. Preconditions as reduce_keys.
ReductionError evaluate_reduction(const PoseTrack& track, const HandRig& rig,
                                  std::span<const Eigen::Vector3d> pivots_mm,
                                  std::span<const KeySelection> selection,
                                  std::span<const TriangleMesh> meshes = {});

}  // namespace glovebake
