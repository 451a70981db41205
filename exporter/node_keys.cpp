#include "exporter/node_keys.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <exception>
#include <string>
#include <thread>

#include "core/errors.h"

namespace glovebake::detail {
namespace {

constexpr double kMmToM = 0.001;
// Runs start at multiples of this many frames (whole pose blocks, and no two threads writing
// the same cache line).
constexpr std::size_t kRunAlignFrames = 1024;

// What a run of frames found per node, for joining the runs: the first and last rotation (the
// hemisphere rule across runs) and the componentwise range of every key (the constant test).
struct RunEnds {
  Eigen::Vector4d first_q, last_q, min_q, max_q;  // x y z w, the run's own signs
  Eigen::Vector3d first_t, min_t, max_t;
};

// q v q⁻¹ for a unit q, Eigen's formula, inline: the loop below does it twice per key.
inline Eigen::Vector3d rotate(const Eigen::Quaterniond& q, const Eigen::Vector3d& v) {
  Eigen::Vector3d uv = q.vec().cross(v);
  uv += uv;
  return v + q.w() * uv + q.vec().cross(uv);
}

class RunConverter {
 public:
  RunConverter(const HandRig& rig, const TakeStream& take, const Eigen::Matrix3d& axes,
               std::span<const Eigen::Vector3d> pivots_m, double unit_tolerance, TakeKeys& keys)
      : rig_(rig), take_(take), axes_(axes), pivots_m_(pivots_m), unit_tolerance_(unit_tolerance),
        keys_(keys), world_q_(rig.segments.size()), world_t_(rig.segments.size()) {}

  // Frames [begin, end) into keys_.storage; ends: one per segment.
  void convert(std::size_t begin, std::size_t end, std::vector<RunEnds>& ends) {
    const std::size_t segments = rig_.segments.size();
    ends.resize(segments);
    const std::unique_ptr<MotionReader> reader = take_.open();
    for (std::size_t f = begin; f < end;) {
      const std::span<const RigidMotion> rows = reader->read(f);
      assert(!rows.empty() && rows.size() % segments == 0);
      const std::size_t n = std::min(rows.size() / segments, end - f);
      for (std::size_t i = 0; i < n; ++i, ++f) frame(f, rows.subspan(i * segments, segments), f == begin, ends);
    }
  }

 private:
  void frame(std::size_t f, std::span<const RigidMotion> motions, bool first, std::vector<RunEnds>& ends) {
    const std::size_t segments = motions.size();
    const std::size_t frames = keys_.frames;
    for (std::size_t s = 0; s < segments; ++s) {
      const RigidMotion& m = motions[s];
      if (!m.rotation.coeffs().allFinite() || !m.translation_mm.allFinite()) {
        throw InputError(source(), "frame " + std::to_string(f), "segment " + std::to_string(s) + " has a non-finite motion");
      }
      const double norm = m.rotation.norm();
      if (std::abs(norm - 1.0) > unit_tolerance_) {
        throw InputError(source(), "frame " + std::to_string(f),
                         "segment " + std::to_string(s) + " rotation is not a unit quaternion (norm " +
                             std::to_string(norm) + ")");
      }
      // C R C⁻¹ for a signed permutation C: the vector part moves exactly, w stays.
      const Eigen::Vector4d unit = m.rotation.coeffs() * (1.0 / norm);
      Eigen::Quaterniond world_q(unit[3], 0, 0, 0);
      world_q.vec() = axes_ * unit.head<3>();
      world_q_[s] = world_q;
      world_t_[s] = rotate(world_q, pivots_m_[s]) + kMmToM * (axes_ * m.translation_mm);
      Eigen::Quaterniond local_q = world_q;
      Eigen::Vector3d local_t = world_t_[s];
      const int parent = rig_.segments[s].parent;
      if (parent >= 0) {
        const auto p = static_cast<std::size_t>(parent);
        const Eigen::Quaterniond up = world_q_[p].conjugate();
        local_q = up * world_q;  // unit to rounding (both factors are): not normalised again
        local_t = rotate(up, world_t_[s] - world_t_[p]);
      }
      Eigen::Vector4d q = local_q.coeffs();
      RunEnds& e = ends[s];
      if (first) {
        e.first_q = e.min_q = e.max_q = q;
        e.first_t = e.min_t = e.max_t = local_t;
      } else {
        if (e.last_q.dot(q) < 0.0) q = -q;  // stay in the previous key's hemisphere
        e.min_q = e.min_q.cwiseMin(q);
        e.max_q = e.max_q.cwiseMax(q);
        e.min_t = e.min_t.cwiseMin(local_t);
        e.max_t = e.max_t.cwiseMax(local_t);
      }
      e.last_q = q;
      float* t_out = keys_.storage.get() + s * 7 * frames + 3 * f;
      float* q_out = keys_.storage.get() + s * 7 * frames + 3 * frames + 4 * f;
      for (int c = 0; c < 3; ++c) t_out[c] = static_cast<float>(local_t[c]);
      for (int c = 0; c < 4; ++c) q_out[c] = static_cast<float>(q[c]);  // unit to float rounding
    }
  }

  std::string source() const { return "take '" + take_.name + "'"; }

  const HandRig& rig_;
  const TakeStream& take_;
  const Eigen::Matrix3d& axes_;
  std::span<const Eigen::Vector3d> pivots_m_;
  double unit_tolerance_;
  TakeKeys& keys_;
  std::vector<Eigen::Quaterniond> world_q_;
  std::vector<Eigen::Vector3d> world_t_;
};

// Every key of a range [lo, hi] (componentwise) within kConstantTolerance of `first`.
template <typename Vec>
bool within(const Vec& lo, const Vec& first, const Vec& hi) {
  return (hi - first).maxCoeff() <= kConstantTolerance && (first - lo).maxCoeff() <= kConstantTolerance;
}

}  // namespace

TakeKeys node_keys(const HandRig& rig, const TakeStream& take, const Eigen::Matrix3d& axes,
                   std::span<const Eigen::Vector3d> pivots_m, double unit_tolerance, unsigned threads) {
  const std::size_t segments = rig.segments.size();
  const std::size_t frames = take.frames;
  assert(frames > 0 && pivots_m.size() == segments);
  TakeKeys keys;
  keys.frames = frames;
  keys.storage = std::make_unique_for_overwrite<float[]>(7 * segments * frames);

  // Runs of whole kRunAlignFrames blocks, one per thread.
  const std::size_t blocks = (frames + kRunAlignFrames - 1) / kRunAlignFrames;
  const std::size_t runs = std::clamp<std::size_t>(threads, 1, blocks);
  std::vector<std::size_t> bounds(runs + 1);
  for (std::size_t r = 0; r <= runs; ++r) bounds[r] = std::min(frames, blocks * r / runs * kRunAlignFrames);
  std::vector<std::vector<RunEnds>> ends(runs);
  std::vector<std::exception_ptr> errors(runs);
  auto run = [&](std::size_t r) {
    try {
      RunConverter(rig, take, axes, pivots_m, unit_tolerance, keys).convert(bounds[r], bounds[r + 1], ends[r]);
    } catch (...) {
      errors[r] = std::current_exception();
    }
  };
  {
    std::vector<std::jthread> workers;
    for (std::size_t r = 1; r < runs; ++r) workers.emplace_back(run, r);
    run(0);
  }
  for (const std::exception_ptr& error : errors) {
    if (error) std::rethrow_exception(error);
  }

  // Join the runs: a run whose first key is in the other hemisphere from the previous run's
  // last is negated as a whole (each key's sign only depends on its predecessor's).
  keys.nodes.resize(segments);
  for (std::size_t s = 0; s < segments; ++s) {
    NodeKeys& node = keys.nodes[s];
    float* translation = keys.storage.get() + s * 7 * frames;
    float* rotation = translation + 3 * frames;
    node.translation = translation;
    node.rotation = rotation;
    const RunEnds& head = ends[0][s];
    node.first_translation = head.first_t;
    node.first_rotation.coeffs() = head.first_q;
    Eigen::Vector4d last = head.last_q;
    bool rotation_constant = within(head.min_q, head.first_q, head.max_q);
    bool translation_constant = within(head.min_t, head.first_t, head.max_t);
    for (std::size_t r = 1; r < runs; ++r) {
      RunEnds e = ends[r][s];
      if (last.dot(e.first_q) < 0.0) {
        std::transform(rotation + 4 * bounds[r], rotation + 4 * bounds[r + 1], rotation + 4 * bounds[r],
                       [](float c) { return -c; });
        e.first_q = -e.first_q;
        e.last_q = -e.last_q;
        const Eigen::Vector4d lo = -e.max_q;
        e.max_q = -e.min_q;
        e.min_q = lo;
      }
      last = e.last_q;
      rotation_constant = rotation_constant && within(e.min_q, head.first_q, e.max_q);
      translation_constant = translation_constant && within(e.min_t, head.first_t, e.max_t);
    }
    node.rotation_constant = rotation_constant;
    node.translation_constant = translation_constant;
  }
  return keys;
}

}  // namespace glovebake::detail
