#include "core/camera.h"

#include <algorithm>
#include <iterator>
#include <sstream>

#include "core/errors.h"

namespace glovebake {

std::optional<RigidMotion> camera_pose_at(const StudioCamera& camera, double t_s) {
  if (!camera.track) return camera.world_to_camera;
  const CameraTrack& track = *camera.track;
  const std::vector<double>& times = track.times_s;
  // Within a nanosecond of an end counts as the end: frame times are k / fps in doubles.
  constexpr double kSlack = 1e-9;
  if (times.empty() || !(t_s >= times.front() - kSlack) || !(t_s <= times.back() + kSlack))
    return std::nullopt;
  const auto after = std::upper_bound(times.begin(), times.end(), t_s);
  if (after == times.begin()) return track.world_to_camera.front();
  if (after == times.end()) return track.world_to_camera.back();
  const std::size_t k = std::size_t(std::distance(times.begin(), after)) - 1;
  const double a = (t_s - times[k]) / (times[k + 1] - times[k]);
  const RigidMotion& m0 = track.world_to_camera[k];
  const RigidMotion& m1 = track.world_to_camera[k + 1];
  // The camera's centre moves in a straight line between rows (not x ↦ R x + t's t, which
  // would swing it about the world origin as it turns).
  const Eigen::Vector3d c0 = m0.inverse().translation_mm, c1 = m1.inverse().translation_mm;
  RigidMotion out;
  out.rotation = m0.rotation.slerp(a, m1.rotation).normalized();
  out.translation_mm = -(out.rotation * ((1 - a) * c0 + a * c1));
  return out;
}

RigidMotion camera_pose_for_frame(const StudioCamera& camera, double t_s, long frame) {
  if (const auto pose = camera_pose_at(camera, t_s)) return *pose;
  const CameraTrack& track = *camera.track;
  std::ostringstream why;
  why << "frame " << frame << " is at take time " << t_s << " s, outside the camera track "
      << track.source << " (" << track.times_s.front() << " to " << track.times_s.back()
      << " s on the take's clock)";
  throw SettingsError(why.str());
}

}  // namespace glovebake
