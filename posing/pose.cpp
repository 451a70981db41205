#include "posing/pose.h"

#include <cassert>
#include <cmath>
#include <string>

#include "core/errors.h"
#include "core/markers.h"

namespace glovebake {
namespace {

// Hand-written rotation and product: Eigen's generic quaternion code is not inlined at -O2 and
// was half the frame time.
// v' = v + w·s + u × s with s = 2 u × v  (unit q = (w, u)).
inline void rotate(const Eigen::Quaterniond& q, const double v[3], double out[3]) {
  const double qw = q.w(), qx = q.x(), qy = q.y(), qz = q.z();
  const double sx = 2.0 * (qy * v[2] - qz * v[1]);
  const double sy = 2.0 * (qz * v[0] - qx * v[2]);
  const double sz = 2.0 * (qx * v[1] - qy * v[0]);
  out[0] = v[0] + qw * sx + (qy * sz - qz * sy);
  out[1] = v[1] + qw * sy + (qz * sx - qx * sz);
  out[2] = v[2] + qw * sz + (qx * sy - qy * sx);
}

// world_parent ∘ (x ↦ q(x − O) + t + O) = (R_p q, R_p (t + O − q O) + t_p).
inline void compose(const RigidMotion& parent, const LocalMotion& local,
                    const Eigen::Vector3d& origin, RigidMotion& out) {
  const double o[3] = {origin.x(), origin.y(), origin.z()};
  double qo[3];
  rotate(local.q, o, qo);
  const double offset[3] = {local.t_mm.x() + o[0] - qo[0], local.t_mm.y() + o[1] - qo[1],
                            local.t_mm.z() + o[2] - qo[2]};
  double moved[3];
  rotate(parent.rotation, offset, moved);
  const Eigen::Quaterniond& a = parent.rotation;
  const Eigen::Quaterniond& b = local.q;
  const Eigen::Quaterniond product(a.w() * b.w() - a.x() * b.x() - a.y() * b.y() - a.z() * b.z(),
                                    a.w() * b.x() + a.x() * b.w() + a.y() * b.z() - a.z() * b.y(),
                                    a.w() * b.y() - a.x() * b.z() + a.y() * b.w() + a.z() * b.x(),
                                    a.w() * b.z() + a.x() * b.y() - a.y() * b.x() + a.z() * b.w());
  out.translation_mm = Eigen::Vector3d(moved[0] + parent.translation_mm.x(),
                                       moved[1] + parent.translation_mm.y(),
                                       moved[2] + parent.translation_mm.z());
  out.rotation = product;  // written last: `out` may alias `parent`
}

}  // namespace

void pose(const CompletionModel& model, std::span<const LocalMotion> local,
          std::span<RigidMotion> world, const RigidMotion& root) {
  assert(local.size() == model.segments.size() && world.size() == model.segments.size());
  for (std::size_t n = 0; n < model.segments.size(); ++n) {
    const SegmentModel& segment = model.segments[n];
    const RigidMotion& parent = segment.parent < 0 ? root : world[segment.parent];
    compose(parent, local[n], segment.origin_mm, world[n]);
  }
}

void pose_frame(const CompletionModel& model, std::span<const double> phi,
                std::span<RigidMotion> world, const RigidMotion& root) {
  assert(phi.size() == model.sensor_count && world.size() == model.segments.size());
  for (std::size_t n = 0; n < model.segments.size(); ++n) {
    const SegmentModel& segment = model.segments[n];
    if (segment.parent < 0) {
      world[n] = root;  // the root's local motion is the identity
      continue;
    }
    compose(world[segment.parent], complete_segment(segment, phi[segment.sensor]),
            segment.origin_mm, world[n]);
  }
}

std::vector<Eigen::Vector3d> posed_markers(const HandRig& rig, std::span<const RigidMotion> world) {
  assert(world.size() == rig.segments.size());
  std::vector<Eigen::Vector3d> out(rig.marker_names.size(), Eigen::Vector3d::Constant(kMissing));
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    for (int m : rig.segments[n].markers) out[m] = world[n].apply(rig.reference_mm[m]);
  }
  return out;
}

PoseTrack pose_take(const HandRig& rig, const CompletionModel& model, const GloveTake& take,
                    double fps, std::span<const RigidMotion> root_motions) {
  assert(fps > 0.0);
  assert(take.sensors == rig.sensors && model.sensor_count == rig.sensors.size());
  assert(take.values.size() == take.sensor_count() * take.frame_count());
  assert(root_motions.empty() || root_motions.size() == take.frame_count());
  const std::size_t frames = take.frame_count(), segments = model.segments.size();
  const std::size_t sensors = model.sensor_count;

  std::vector<char> used(sensors, 0);
  for (const SegmentModel& s : model.segments) {
    if (s.sensor >= 0) used[s.sensor] = 1;
  }
  PoseTrack track;
  track.name = take.name;
  track.fps = fps;
  track.segment_count = segments;
  track.motions.resize(frames * segments);
  std::vector<double> phi(sensors, 0.0);  // workspace, reused across frames
  const RigidMotion identity;
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t s = 0; s < sensors; ++s) {
      const double value = take.values[s * frames + f];
      if (used[s] && !std::isfinite(value)) {
        throw InputError(take.name, "frame " + std::to_string(f),
                         "sensor " + rig.sensors[s] + " has no value (dropout); fill gaps first");
      }
      phi[s] = value;
    }
    pose_frame(model, phi, std::span<RigidMotion>(track.motions.data() + f * segments, segments),
               root_motions.empty() ? identity : root_motions[f]);
  }
  return track;
}

}  // namespace glovebake
