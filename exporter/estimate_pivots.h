#pragma once
// Joint-ish origins for the segment nodes of a glTF export.

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <vector>

#include "core/hand.h"
#include "core/motion.h"
#include "core/take_stream.h"

namespace glovebake {

/// At most this many frames of a take enter the pivot estimate: a long take is sampled evenly
/// (a few thousand varied poses fix a joint centre as well as 400 000 do, at a fraction of the
/// cost, and a streamed bake poses only these frames before it writes).
inline constexpr std::size_t kPivotSampleFrames = 4096;

/// The frames of a take of `frame_count` frames that estimate_pivots_mm uses: every frame up
/// to kPivotSampleFrames, else kPivotSampleFrames frames evenly spaced, first and last included.
std::vector<std::size_t> pivot_sample_frames(std::size_t frame_count);

/// One point per segment, rig frame, millimetres, in reference pose 0.
/// Root (and any segment whose markers are all non-finite: the origin): the centroid of its
/// reference markers. Other segments: the functional joint centre with the parent — the x that
/// minimises Σ_f |M_child(f)·x − M_parent(f)·x|² over the pivot_sample_frames of every take —
/// regularised towards the marker centroid c with weight 1e-4 per frame (|x − c|²), so a hinge gets
/// the point of its axis nearest c and a segment that hardly moves relative to its parent gets c.
/// A result farther than `max_offset_mm` from c is replaced by c.
std::vector<Eigen::Vector3d> estimate_pivots_mm(const HandRig& rig,
                                                std::span<const PoseTrack> takes,
                                                double max_offset_mm = 60.0);

/// The same over takes read through their streams: each take's pivot_sample_frames are read
/// (posed, for a bake's streams) first, so a plain bake knows its node origins before it
/// writes. For streams of PoseTracks (stream_of) the result equals the overload above.
std::vector<Eigen::Vector3d> estimate_pivots_mm(const HandRig& rig,
                                                std::span<const TakeStream> takes,
                                                double max_offset_mm = 60.0);

}  // namespace glovebake
