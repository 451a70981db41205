#include "bake/place_root.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "animation/sync_root.h"
#include "animation/take_rate.h"
#include "core/errors.h"
#include "importers/read_glove_csv.h"
#include "importers/read_markers.h"
#include "importers/read_root.h"
#include "posing/track_root.h"

namespace glovebake {
namespace {

// Up to four frame numbers and ", …".
std::string frame_list(const std::vector<std::size_t>& frames) {
  std::ostringstream s;
  for (std::size_t i = 0; i < frames.size() && i < 4; ++i) s << (i ? ", " : "") << frames[i];
  if (frames.size() > 4) s << ", … (" << frames.size() << " frames)";
  return s.str();
}

// The registration residuals of the tracked frames at root-file times t0_s .. t1_s (a hair of
// slack for the two files' rounding): median, max, and the frames over the warning limit.
struct Residuals {
  std::size_t frames = 0;
  double median_mm = 0.0, max_mm = 0.0, limit_mm = 0.0;
  std::vector<std::size_t> bad;  // residual over limit_mm = max(kRootResidualWarnMm, 4 × median)
};

Residuals residuals_between(const RootTrack& track, double t0_s, double t1_s) {
  Residuals r;
  if (track.residual_mm.empty()) return r;
  const auto inside = [&](std::size_t i) {
    return track.tracked[i] && track.times_s[i] >= t0_s - 1e-9 && track.times_s[i] <= t1_s + 1e-9;
  };
  std::vector<double> used;
  for (std::size_t i = 0; i < track.size(); ++i) {
    if (inside(i)) used.push_back(track.residual_mm[i]);
  }
  r.frames = used.size();
  if (used.empty()) return r;
  r.max_mm = *std::max_element(used.begin(), used.end());
  std::nth_element(used.begin(), used.begin() + used.size() / 2, used.end());
  r.median_mm = used[used.size() / 2];
  r.limit_mm = std::max(kRootResidualWarnMm, 4 * r.median_mm);
  for (std::size_t i = 0; i < track.size(); ++i) {
    if (inside(i) && track.residual_mm[i] > r.limit_mm) r.bad.push_back(i);
  }
  return r;
}

}  // namespace

RootTrack read_root_track(const HandRig& rig, const std::string& path, const RootSettings& settings,
                          std::vector<std::string>& warnings) {
  const std::filesystem::path file(path);
  if (is_rigid_body_csv(file)) {
    if (!settings.marker_labels.empty())
      throw SettingsError("--root-markers: " + path + " is a rigid body, not markers");
    if (!settings.rest_s) {
      throw SettingsError("--root-rest S is needed with the rigid body " + path +
                          ": the root-file time when the hand was held in the reference pose");
    }
    RootTrack poses = read_rigid_body_csv(file, settings.units);
    if (settings.transform) {
      for (std::size_t i = 0; i < poses.size(); ++i)
        poses.motions[i] = *settings.transform * poses.motions[i];
    }
    return relative_to_rest(std::move(poses), *settings.rest_s, root_pivot_mm(rig));
  }
  if (!settings.units.empty())
    throw SettingsError("--root-units is for a rigid-body CSV; " + path + " is markers");
  if (settings.rest_s)
    throw SettingsError("--root-rest is for a rigid-body CSV; " + path + " is markers");
  MarkerData markers = read_markers(file);
  warnings.insert(warnings.end(), markers.warnings.begin(), markers.warnings.end());
  if (settings.transform) {
    for (Eigen::Vector3d& p : markers.positions_mm) {
      if (p.allFinite()) p = settings.transform->apply(p);
    }
  }
  return track_root_markers(rig, markers, settings.marker_labels, path);
}

RootTrack read_imu_root(const HandRig& rig, const std::string& take_path,
                        const RootSettings& settings, std::optional<double> rest_s) {
  const GloveTake glove = read_glove_csv(take_path);
  std::vector<std::size_t> columns;
  std::string missing;
  if (settings.imu_columns.size() != 4)
    throw SettingsError("--root-columns expects four columns: qw,qx,qy,qz");
  for (const std::string& name : settings.imu_columns) {
    const auto it = std::find(glove.sensors.begin(), glove.sensors.end(), name);
    if (it == glove.sensors.end()) missing += (missing.empty() ? "" : ", ") + name;
    columns.push_back(std::size_t(it - glove.sensors.begin()));
  }
  if (!missing.empty())
    throw InputError(take_path, "header", "no column " + missing + " (--root-columns)");
  RootTrack track = RootTrack::untracked(take_path, glove.times_s, root_pivot_mm(rig));
  for (std::size_t f = 0; f < glove.frame_count(); ++f) {
    const Eigen::Quaterniond q(glove.at(f, columns[0]), glove.at(f, columns[1]),
                               glove.at(f, columns[2]), glove.at(f, columns[3]));
    if (!q.coeffs().allFinite() || q.norm() < 1e-6) continue;
    track.motions[f].rotation = q.normalized();
    track.tracked[f] = 1;
  }
  if (!rest_s) return track;
  // Rest: the IMU's orientation Q(S) is the forearm at its reference pose. Root rotation
  // B · Q(S)⁻¹ Q(t) · B⁻¹ (B: the IMU's axes in the rig frame), about the forearm centroid.
  // rel: Q(t) Q(S)⁻¹ (relative_to_rest interpolates Q(S) and checks S is tracked), so
  // Q(S) = rel⁻¹ Q(t) at any tracked t.
  RootTrack at_rest = relative_to_rest(track, *rest_s, Eigen::Vector3d::Zero());
  const std::size_t f0 =
      std::size_t(std::find(track.tracked.begin(), track.tracked.end(), 1) - track.tracked.begin());
  const Eigen::Quaterniond q_rest =
      (at_rest.motions[f0].rotation.conjugate() * track.motions[f0].rotation).normalized();
  const Eigen::Quaterniond mount =
      settings.transform ? settings.transform->rotation : Eigen::Quaterniond::Identity();
  for (std::size_t f = 0; f < track.size(); ++f) {
    if (!track.tracked[f]) continue;
    const Eigen::Quaterniond r =
        (mount * q_rest.conjugate() * track.motions[f].rotation * mount.conjugate()).normalized();
    at_rest.motions[f].rotation = r;
    at_rest.motions[f].translation_mm = track.pivot_mm - r * track.pivot_mm;
  }
  at_rest.pivot_mm = track.pivot_mm;
  return at_rest;
}

void place_take(const HandRig& rig, const std::string& take_path, const std::string& root_path,
                const RootSettings& settings, PreparedTake& take) {
  if (root_path.empty()) {
    if (settings.imu_columns.empty()) return;
    if (!settings.rest_s) {
      throw SettingsError(
          "--root-rest S is needed with --root-columns: the take time when the forearm was "
          "held as in the reference pose");
    }
    RootSettings own = settings;
    own.timing.offset_s = 0.0;  // the IMU is in the take itself
    place_root(read_imu_root(rig, take_path, settings, settings.rest_s), own, take);
    return;
  }
  RootSettings own = settings;
  const RootTrack track = read_root_track(rig, root_path, settings, take.warnings);
  if (settings.sync_auto) {
    if (settings.imu_columns.empty())
      throw SettingsError("--root-sync auto correlates the glove's IMU: give --root-columns");
    const RootSync sync =
        sync_root(track, read_imu_root(rig, take_path, settings, std::nullopt), take.name);
    own.timing.offset_s = sync.offset_s;
    std::ostringstream note;
    note << std::setprecision(4) << take.name << ": --root-sync auto: root-file time = take time + "
         << sync.offset_s << " s (angular speed correlation " << std::setprecision(3)
         << sync.correlation << "; next best " << sync.runner_up << " at "
         << sync.runner_up_offset_s << " s)";
    take.notes.push_back(note.str());
  }
  place_root(track, own, take);
}

void place_root(const RootTrack& track, const RootSettings& settings, PreparedTake& take) {
  const GloveTake& uniform = take.take.uniform;
  std::vector<double> times(uniform.frame_count());
  for (std::size_t k = 0; k < times.size(); ++k) times[k] = take.take.start_s + uniform.times_s[k];
  RootSamples samples = sample_root(track, times, settings.timing, take.name);
  take.root_motions = std::move(samples.motions);

  std::ostringstream note;
  note << std::setprecision(3) << take.name << ": root from " << track.source;
  if (!times.empty()) {  // the residuals of the root frames the take spans
    const Residuals r = residuals_between(track, times.front() + settings.timing.offset_s,
                                          times.back() + settings.timing.offset_s);
    if (r.frames) {
      note << ", marker fit residual median " << r.median_mm << " mm, max " << r.max_mm
           << " mm over " << r.frames << " frames";
    }
    if (!r.bad.empty()) {
      std::ostringstream w;
      w << std::setprecision(3) << track.source << ": the root markers fit the reference "
        << "markers badly (residual over " << r.limit_mm << " mm) at frames " << frame_list(r.bad)
        << ": markers on the forearm slid, or labels are swapped";
      take.warnings.push_back(w.str());
    }
  }
  std::size_t interpolated = 0;
  for (const RootGap& gap : samples.gaps) {
    if (gap.held) {
      std::ostringstream w;
      w << std::setprecision(3) << track.source << ": the root is not tracked from " << gap.t0_s
        << " to " << gap.t1_s << " s; take '" << take.name << "' holds the last tracked pose for "
        << gap.keys << " frames (--root-hold)";
      take.warnings.push_back(w.str());
    } else {
      interpolated += gap.keys;
    }
  }
  if (interpolated) {
    const auto gaps = std::count_if(samples.gaps.begin(), samples.gaps.end(),
                                    [](const RootGap& g) { return !g.held; });
    note << "; " << interpolated << (interpolated == 1 ? " frame" : " frames")
         << " interpolated over " << gaps << (gaps == 1 ? " gap" : " gaps") << " of the root track";
  }
  take.notes.push_back(note.str());
}

RootReport describe_root(const RootTrack& track, bool markers) {
  RootReport r;
  r.kind = markers ? "root markers" : "rigid body";
  r.frames = track.size();
  if (track.size() == 0) return r;
  r.first_s = track.times_s.front();
  r.last_s = track.times_s.back();
  r.rate_hz = measure_rate(track.times_s).median_hz;
  std::size_t last_tracked = track.size();
  for (std::size_t i = 0; i < track.size(); ++i) {
    if (!track.tracked[i]) continue;
    ++r.tracked;
    if (last_tracked != track.size() && i > last_tracked + 1)
      r.gaps.push_back({last_tracked + 1, i - 1, track.times_s[last_tracked], track.times_s[i]});
    last_tracked = i;
  }
  const Residuals residuals = residuals_between(track, r.first_s, r.last_s);
  r.residual_median_mm = residuals.median_mm;
  r.residual_max_mm = residuals.max_mm;
  r.bad_fit_frames = residuals.bad;
  return r;
}

}  // namespace glovebake
