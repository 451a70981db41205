#pragma once
// World placement of a take: its root file read and sampled at the take's key times, with what
// that found (gaps, registration residuals) said in words a user can act on.

#include <optional>
#include <string>
#include <vector>

#include "animation/sample_root.h"
#include "bake/prepare_take.h"
#include "core/hand.h"
#include "core/motion.h"
#include "core/root_track.h"

namespace glovebake {

/// How a root file is read and synchronised (the --root-* options).
struct RootSettings {
  std::vector<std::string> marker_labels;  // the file's labels of the root markers; empty: rig's
  std::string units;                       // a rigid-body CSV without a "# units:" line
  std::optional<double> rest_s;            // rigid body: root-file time of the reference pose
  std::optional<RigidMotion> transform;    // root-file frame → rig frame; absent: the same
  RootTiming timing;
  /// The take's IMU columns (qw, qx, qy, qz): the root itself when there is no root file
  /// (orientation only, aligned at rest_s), else the signal --root-sync auto correlates.
  std::vector<std::string> imu_columns;
  bool sync_auto = false;  // timing.offset_s from sync_root (needs a root file and imu_columns)
};

/// A root file as root motions in the rig frame: a rigid-body CSV (is_rigid_body_csv; needs
/// settings.rest_s) or markers (TRC, CSV, C3D in any unit they state) registered frame by frame.
/// The marker readers' warnings are appended to `warnings`. Throws InputError naming the file,
/// SettingsError for a rigid body without --root-rest.
RootTrack read_root_track(const HandRig& rig, const std::string& path, const RootSettings& settings,
                          std::vector<std::string>& warnings);

/// The root of `take` at each of its key frames, into take.root_motions; a note with the
/// registration residual and the gaps, and warnings for frames that fit badly (markers slid or
/// swapped) and gaps held. Throws as sample_root.
void place_root(const RootTrack& track, const RootSettings& settings, PreparedTake& take);

/// The take's own IMU as a RootTrack at the take's raw times: rotation only, about the forearm's
/// marker centroid; with `rest_s`, aligned to the rig frame at that take time (the IMU's axes
/// are the rig's there, or settings.transform's rotation maps them), else the orientations as
/// recorded (for sync_root). A row with a non-finite cell is untracked. InputError naming the
/// take and the missing columns.
RootTrack read_imu_root(const HandRig& rig, const std::string& take_path,
                        const RootSettings& settings, std::optional<double> rest_s);

/// World placement of a prepared take as `settings` say: its root file (`root_path`, may be
/// empty), synchronised by --root-sync auto when asked, or the glove's IMU as the root; nothing
/// when neither is given. `take_path`: the glove CSV (for its IMU columns).
void place_take(const HandRig& rig, const std::string& take_path, const std::string& root_path,
                const RootSettings& settings, PreparedTake& take);

/// Frames whose registration residual exceeds this (and 4 × the median) are warned about.
inline constexpr double kRootResidualWarnMm = 2.0;

/// What `inspect` says about a root file for a rig: its rate and span, how much of it is
/// tracked, its gaps, and for markers the registration residual.
struct RootReport {
  std::string kind;  // "root markers" or "rigid body"
  std::size_t frames = 0, tracked = 0;
  double rate_hz = 0.0, first_s = 0.0, last_s = 0.0;
  struct Gap {
    std::size_t first = 0, last = 0;  // untracked frames, 0-based
    double t0_s = 0.0, t1_s = 0.0;    // the tracked poses on either side
  };
  std::vector<Gap> gaps;
  double residual_median_mm = 0.0, residual_max_mm = 0.0;  // markers only
  std::vector<std::size_t> bad_fit_frames;  // residual over max(kRootResidualWarnMm, 4 × median)
};
RootReport describe_root(const RootTrack& track, bool markers);

}  // namespace glovebake
