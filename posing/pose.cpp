#include "posing/pose.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>

#include "core/errors.h"
#include "core/markers.h"
#include "posing/fit_coupled.h"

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
    compose(world[segment.parent], complete_segment(segment, phi), segment.origin_mm, world[n]);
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

namespace {

// pose_take works on blocks of kBlock frames in structure-of-arrays form: every loop below
// runs over the frames of a block with a fixed trip count, so the compiler vectorises across
// frames (the glove columns are already SoA), instead of the short per-segment dependency
// chains of pose_frame.
constexpr std::size_t kBlock = 16;
constexpr double kMinSquaredNorm = 1e-24;  // the same limit as complete.cpp
using Lanes = double[kBlock];

struct BlockMotion {  // one segment, one block: world rotation (w, x, y, z) and translation
  Lanes q[4];
  Lanes t[3];
};

// Completed components (q.w q.x q.y q.z t.x t.y t.z, q normalised) for a block of φ.
// coupled: for a coupled segment, the block's columns of its coupled sensors (else unused).
template <CompletionMethod kMethod>
void complete_block(const SegmentModel& m, const double* phi, const double* const* coupled,
                    Lanes (&c)[7]) {
  constexpr int kRow = SegmentModel::kRow;
  if constexpr (kMethod == CompletionMethod::automatic) {
    // Beyond the paper (kinematic, coupled, per-segment choice, clamping): frame by frame, each
    // segment with its own method; complete_segment already returns a unit q.
    const bool is_coupled = m.method == CompletionMethod::coupled;
    for (std::size_t f = 0; f < kBlock; ++f) {
      LocalMotion local;
      if (is_coupled) {
        double psi[CoupledModel::kMaxInputs] = {NAN, NAN};
        for (int j = 0; j < m.coupled.inputs; ++j) psi[j] = coupled[j][f];
        const double p = m.extrapolation == Extrapolation::clamp ? std::clamp(phi[f], m.phi_min, m.phi_max) : phi[f];
        local = complete_coupled(m.coupled, p, psi, m.extrapolation);
      } else {
        local = complete_segment(m, phi[f]);
      }
      c[0][f] = local.q.w();
      c[1][f] = local.q.x();
      c[2][f] = local.q.y();
      c[3][f] = local.q.z();
      for (int i = 0; i < 3; ++i) c[4 + i][f] = local.t_mm[i];
    }
    return;
  } else if constexpr (kMethod == CompletionMethod::linear) {
    for (int i = 0; i < 7; ++i) {
      const double a = m.slope[i], b = m.intercept[i];
      for (std::size_t f = 0; f < kBlock; ++f) c[i][f] = a * phi[f] + b;
    }
  } else {
    constexpr bool kSquared = kMethod == CompletionMethod::idw2;
    const std::size_t k_count = m.phi.size();
    Lanes d_min, w, sum;
    for (std::size_t f = 0; f < kBlock; ++f) d_min[f] = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < k_count; ++k) {
      const double pk = m.phi[k];
      for (std::size_t f = 0; f < kBlock; ++f) {
        const double d = std::fabs(phi[f] - pk);
        d_min[f] = d < d_min[f] ? d : d_min[f];
      }
    }
    for (int i = 0; i < 7; ++i) {
      for (std::size_t f = 0; f < kBlock; ++f) c[i][f] = 0.0;
    }
    for (std::size_t f = 0; f < kBlock; ++f) sum[f] = 0.0;
    for (std::size_t k = 0; k < k_count; ++k) {
      const double pk = m.phi[k], count = m.count[k];
      const double* row = m.rows.data() + k * kRow;
      for (std::size_t f = 0; f < kBlock; ++f) {
        const double r = d_min[f] / std::fabs(phi[f] - pk);  // as complete_segment
        w[f] = count * (kSquared ? r * r : r);
        sum[f] += w[f];
      }
      for (int i = 0; i < 7; ++i) {
        const double v = row[i];
        for (std::size_t f = 0; f < kBlock; ++f) c[i][f] += w[f] * v;
      }
    }
    for (int i = 4; i < 7; ++i) {
      for (std::size_t f = 0; f < kBlock; ++f) c[i][f] /= sum[f];
    }
    for (std::size_t f = 0; f < kBlock; ++f) {
      if (d_min[f] != 0.0) [[likely]] continue;
      std::size_t k = 0;  // exact hit (0/0 above): that example, the mean of its ties
      while (m.phi[k] != phi[f]) ++k;
      for (int i = 0; i < 7; ++i) c[i][f] = m.rows[k * kRow + i];
    }
  }
  Lanes n2;
  for (std::size_t f = 0; f < kBlock; ++f) {
    n2[f] = c[0][f] * c[0][f] + c[1][f] * c[1][f] + c[2][f] * c[2][f] + c[3][f] * c[3][f];
  }
  for (int i = 0; i < 4; ++i) {
    for (std::size_t f = 0; f < kBlock; ++f) c[i][f] /= std::sqrt(n2[f]);
  }
  bool degenerate = false;
  for (std::size_t f = 0; f < kBlock; ++f) degenerate |= !(n2[f] > kMinSquaredNorm);
  if (degenerate) [[unlikely]] {  // as complete_segment: the examples' mean rotation
    for (std::size_t f = 0; f < kBlock; ++f) {
      if (n2[f] > kMinSquaredNorm) continue;
      c[0][f] = m.fallback_q.w();
      c[1][f] = m.fallback_q.x();
      c[2][f] = m.fallback_q.y();
      c[3][f] = m.fallback_q.z();
    }
  }
}

// world = parent ∘ (x ↦ q(x − O) + t + O), lane by lane (same formulas as compose()).
void compose_block(const BlockMotion& parent, const Lanes (&c)[7], const Eigen::Vector3d& origin,
                   BlockMotion& out) {
  const double ox = origin.x(), oy = origin.y(), oz = origin.z();
  for (std::size_t f = 0; f < kBlock; ++f) {
    const double bw = c[0][f], bx = c[1][f], by = c[2][f], bz = c[3][f];
    double sx = 2.0 * (by * oz - bz * oy), sy = 2.0 * (bz * ox - bx * oz), sz = 2.0 * (bx * oy - by * ox);
    const double qox = ox + bw * sx + (by * sz - bz * sy);
    const double qoy = oy + bw * sy + (bz * sx - bx * sz);
    const double qoz = oz + bw * sz + (bx * sy - by * sx);
    const double vx = c[4][f] + ox - qox, vy = c[5][f] + oy - qoy, vz = c[6][f] + oz - qoz;
    const double aw = parent.q[0][f], ax = parent.q[1][f], ay = parent.q[2][f], az = parent.q[3][f];
    sx = 2.0 * (ay * vz - az * vy);
    sy = 2.0 * (az * vx - ax * vz);
    sz = 2.0 * (ax * vy - ay * vx);
    out.t[0][f] = vx + aw * sx + (ay * sz - az * sy) + parent.t[0][f];
    out.t[1][f] = vy + aw * sy + (az * sx - ax * sz) + parent.t[1][f];
    out.t[2][f] = vz + aw * sz + (ax * sy - ay * sx) + parent.t[2][f];
    out.q[0][f] = aw * bw - ax * bx - ay * by - az * bz;
    out.q[1][f] = aw * bx + ax * bw + ay * bz - az * by;
    out.q[2][f] = aw * by - ax * bz + ay * bw + az * bx;
    out.q[3][f] = aw * bz + ax * by - ay * bx + az * bw;
  }
}

template <CompletionMethod kMethod>
void pose_blocks(const HandRig& rig, const CompletionModel& model, const GloveTake& take,
                 std::span<const RigidMotion> root_motions, PoseTrack& track) {
  const std::size_t frames = take.frame_count(), segments = model.segments.size();
  std::vector<char> used(model.sensor_count, 0);     // driving: must be finite
  std::vector<char> copied(model.sensor_count, 0);   // also coupled (a NaN poses the centre)
  for (const SegmentModel& s : model.segments) {
    if (s.sensor >= 0) used[s.sensor] = copied[s.sensor] = 1;
    if (s.method != CompletionMethod::coupled) continue;
    for (int j = 0; j < s.coupled.inputs; ++j) copied[std::size_t(s.coupled.sensor[j])] = 1;
  }
  // Workspace, allocated once: world motions of every segment for one block, and a padded
  // copy of the glove columns for the last, partial block.
  std::vector<BlockMotion> world(segments);
  std::vector<double> tail(model.sensor_count * kBlock, 0.0);
  Lanes c[7];
  for (std::size_t begin = 0; begin < frames; begin += kBlock) {
    const std::size_t n = std::min(kBlock, frames - begin);
    for (std::size_t s = 0; s < model.sensor_count; ++s) {
      if (!copied[s]) continue;
      const double* column = take.values.data() + s * frames + begin;
      for (std::size_t f = 0; f < n && used[s]; ++f) {
        if (!std::isfinite(column[f])) [[unlikely]] {
          throw InputError(take.name, "frame " + std::to_string(begin + f),
                           "sensor " + rig.sensors[s] + " has no value (dropout); fill gaps first");
        }
      }
      if (n < kBlock) {
        for (std::size_t f = 0; f < kBlock; ++f) tail[s * kBlock + f] = column[std::min(f, n - 1)];
      }
    }
    for (std::size_t si = 0; si < segments; ++si) {
      const SegmentModel& segment = model.segments[si];
      BlockMotion& out = world[si];
      if (segment.parent < 0) {
        for (std::size_t f = 0; f < kBlock; ++f) {
          const RigidMotion& r = root_motions.empty() ? RigidMotion{} : root_motions[begin + std::min(f, n - 1)];
          out.q[0][f] = r.rotation.w();
          out.q[1][f] = r.rotation.x();
          out.q[2][f] = r.rotation.y();
          out.q[3][f] = r.rotation.z();
          for (int i = 0; i < 3; ++i) out.t[i][f] = r.translation_mm[i];
        }
        continue;
      }
      const auto column = [&](int sensor) {
        return n < kBlock ? tail.data() + std::size_t(sensor) * kBlock
                          : take.values.data() + std::size_t(sensor) * frames + begin;
      };
      const double* phi = column(segment.sensor);
      const double* coupled[CoupledModel::kMaxInputs] = {nullptr, nullptr};
      if (segment.method == CompletionMethod::coupled) {
        for (int j = 0; j < segment.coupled.inputs; ++j) coupled[j] = column(segment.coupled.sensor[j]);
      }
      complete_block<kMethod>(segment, phi, coupled, c);
      compose_block(world[segment.parent], c, segment.origin_mm, out);
    }
    for (std::size_t f = 0; f < n; ++f) {
      RigidMotion* row = track.motions.data() + (begin + f) * segments;
      for (std::size_t si = 0; si < segments; ++si) {
        const BlockMotion& m = world[si];
        row[si].rotation = Eigen::Quaterniond(m.q[0][f], m.q[1][f], m.q[2][f], m.q[3][f]);
        row[si].translation_mm = Eigen::Vector3d(m.t[0][f], m.t[1][f], m.t[2][f]);
      }
    }
  }
}

}  // namespace

PoseTrack pose_take(const HandRig& rig, const CompletionModel& model, const GloveTake& take,
                    double fps, std::span<const RigidMotion> root_motions) {
  assert(fps > 0.0);
  assert(take.sensors == rig.sensors && model.sensor_count == rig.sensors.size());
  assert(take.values.size() == take.sensor_count() * take.frame_count());
  assert(root_motions.empty() || root_motions.size() == take.frame_count());
  PoseTrack track;
  track.name = take.name;
  track.fps = fps;
  track.segment_count = model.segments.size();
  track.motions.resize(take.frame_count() * model.segments.size());
  const CompletionMethod method =
      model.extrapolation == Extrapolation::extend ? model.method : CompletionMethod::automatic;
  switch (method) {
    case CompletionMethod::kinematic:
    case CompletionMethod::coupled:
    case CompletionMethod::markley1:
    case CompletionMethod::markley2:
    case CompletionMethod::automatic:
      pose_blocks<CompletionMethod::automatic>(rig, model, take, root_motions, track);
      break;
    case CompletionMethod::idw1:
      pose_blocks<CompletionMethod::idw1>(rig, model, take, root_motions, track);
      break;
    case CompletionMethod::idw2:
      pose_blocks<CompletionMethod::idw2>(rig, model, take, root_motions, track);
      break;
    case CompletionMethod::linear:
      pose_blocks<CompletionMethod::linear>(rig, model, take, root_motions, track);
      break;
  }
  return track;
}

}  // namespace glovebake
