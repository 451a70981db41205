#pragma once
// Posing: compose the completed relative motions root to leaf into world motions from pose 0.

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "core/glove_take.h"
#include "core/hand.h"
#include "core/motion.h"
#include "posing/block_motion.h"
#include "posing/complete.h"

namespace glovebake {

/// world_n = world_parent ∘ (x ↦ q_n (x − O_n) + t_n + O_n), root: world_0 = root ∘ local_0 (the
/// root's local motion is the identity). `root` places the hand (e.g. a wrist tracker, or the
/// registration of the root markers); the glove itself does not see it. world[n] maps segment
/// n's reference-pose points (mm, rig frame) to posed points. Sizes: local and world =
/// model.segments. No allocation.
void pose(const CompletionModel& model, std::span<const LocalMotion> local,
          std::span<RigidMotion> world, const RigidMotion& root = {});

/// complete() and pose() in one pass, without temporaries: the per-frame hot path.
/// phi: glove vector, size model.sensor_count, finite. No allocation.
void pose_frame(const CompletionModel& model, std::span<const double> phi,
                std::span<RigidMotion> world, const RigidMotion& root = {});

/// Posed markers: world[n](p_0,j) for every marker j of segment n, one per
/// HandRig::marker_names entry; NaN for a marker in no segment or missing in pose 0.
std::vector<Eigen::Vector3d> posed_markers(const HandRig& rig, std::span<const RigidMotion> world);

/// A PoseTrack for a whole take: frame f of the track is frame f of the take (the animation
/// stage resamples to a uniform rate first; `fps` is that rate, > 0). Precondition: the take's
/// columns are in rig sensor order (take.sensors == rig.sensors). root_motions: empty for the
/// identity, else one per frame. Throws InputError(take.name, "frame <f>") when a sensor that
/// drives a segment is not finite (a dropout the caller has to fill first).
/// TakePoser over the whole take; equal to pose_frame frame by frame up to rounding, and the
/// same for any `threads` (≥ 1: the take is split into that many runs of whole blocks, each
/// posed on its own thread; a dropout error names the first bad frame either way).
PoseTrack pose_take(const HandRig& rig, const CompletionModel& model, const GloveTake& take,
                    double fps, std::span<const RigidMotion> root_motions = {},
                    unsigned threads = 1);

/// Poses a take a block of frames at a time into the caller's buffer, for consumers that stream
/// (and pose_take). Works on kBlockFrames frames in structure-of-arrays form, vectorised across
/// frames: the paper's methods (idw1, idw2, linear with `extend`) in vector code of the CPU's
/// width (pose_kernel_name), every other segment (kinematic, coupled, markley, clamped) frame by
/// frame with complete_segment. pose() does no allocation.
class TakePoser {
 public:
  static constexpr std::size_t kBlockFrames = kPoseBlockFrames;

  /// rig and model must outlive the poser. Preconditions as pose_take.
  TakePoser(const HandRig& rig, const CompletionModel& model);
  ~TakePoser();
  TakePoser(const TakePoser&) = delete;
  TakePoser& operator=(const TakePoser&) = delete;

  /// Frames [begin, begin + n) of `take`, n = min(kBlockFrames, frame_count − begin), into
  /// world[f * segments + s] (size ≥ n · segments); returns n. root_motions as pose_take (indexed
  /// by take frame). Throws as pose_take.
  std::size_t pose(const GloveTake& take, std::size_t begin, std::span<RigidMotion> world,
                   std::span<const RigidMotion> root_motions = {});

  /// The same frames into the poser's own structure-of-arrays block, one BlockMotion per
  /// segment (valid until the next call; lanes ≥ n repeat frame n − 1): for consumers that
  /// convert anyway (the exporter writes floats), without the RigidMotion rows. Returns n.
  std::size_t pose_block(const GloveTake& take, std::size_t begin,
                         std::span<const RigidMotion> root_motions = {});
  std::span<const BlockMotion> block() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// The vector code TakePoser runs: "avx512", "avx2" (x86-64, chosen by the CPU at start-up) or
/// "generic" (the build's baseline target).
std::string_view pose_kernel_name();

/// The kernels this build and CPU can run, widest first (the first is the default).
std::vector<std::string_view> pose_kernel_names();

/// Makes TakePosers created from now on run the named kernel, to compare kernels (tests,
/// benchmarks); false (and no change) if this build or CPU lacks it. Not for use while other
/// threads create TakePosers.
bool use_pose_kernel(std::string_view name);

}  // namespace glovebake
