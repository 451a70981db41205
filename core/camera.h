#pragma once
// The studio camera that filmed the plate: what renders and the glTF camera node are seen
// through (glovebake-camera/1, docs/formats.md).

#include <optional>
#include <string>
#include <vector>

#include "core/motion.h"

namespace glovebake {

/// OpenCV's pinhole camera: x_cam = world_to_camera(x_world) (rig frame, mm; camera axes x right,
/// y down, z forward), pixel u = fx · x'' + cx, v = fy · y'' + cy with x'', y'' the distorted
/// normalised coordinates (k1, k2, k3 radial; p1, p2 tangential).
/// A moving camera's world→camera per time (seconds on the glove take's own clock, ascending;
/// rig frame, mm), from a camera track file.
struct CameraTrack {
  std::string source;  // the file, for messages
  std::vector<double> times_s;
  std::vector<RigidMotion> world_to_camera;
};

struct StudioCamera {
  std::string source;         // the file, for messages
  int width = 0, height = 0;  // pixels
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;
  RigidMotion world_to_camera;       // millimetres; a moving camera's: its first pose
  std::optional<CameraTrack> track;  // a moving camera; absent: it stays at world_to_camera

  bool has_distortion() const { return k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0 || k3 != 0; }
};

/// The camera's world→camera at take time `t_s` (the glove take's clock): world_to_camera for a
/// still camera, else the track's, interpolated between its two nearest rows (slerp, lerp);
/// absent outside the track's times.
std::optional<RigidMotion> camera_pose_at(const StudioCamera& camera, double t_s);

/// The same for output frame `frame` at `t_s`; SettingsError naming the camera track, the
/// frame, its time and the track's span when it lies outside.
RigidMotion camera_pose_for_frame(const StudioCamera& camera, double t_s, long frame);

}  // namespace glovebake
