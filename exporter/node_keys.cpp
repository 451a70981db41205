#include "exporter/node_keys.h"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>

#include "core/errors.h"
#include "core/node_local.h"

namespace glovebake::detail {
namespace {

constexpr double kMmToM = 0.001;
// Runs start at multiples of this many frames (whole pose blocks, and no two threads writing
// the same cache line).
constexpr std::size_t kRunAlignFrames = 1024;
// Progress is counted and reported every this many frames of a run.
constexpr std::size_t kReportFrames = 8192;

// What a run of frames found per node, for joining the runs: the first and last rotation (the
// hemisphere rule across runs) and the componentwise range of every key (the constant test).
struct RunEnds {
  Eigen::Vector4d first_q = Eigen::Vector4d::Zero(),
                  last_q = Eigen::Vector4d::Zero();  // x y z w, the run's own signs
  Eigen::Vector4d min_q = Eigen::Vector4d::Zero(), max_q = Eigen::Vector4d::Zero();
  Eigen::Vector3d first_t = Eigen::Vector3d::Zero(), min_t = Eigen::Vector3d::Zero(),
                  max_t = Eigen::Vector3d::Zero();
};

// Frames are converted kLanes at a time, structure of arrays (component × frame), so that the
// arithmetic runs across frames instead of along one long dependency chain per key.
constexpr std::size_t kLanes = 16;
using Lanes = double[kLanes];

// One segment's node for a block of frames in the rig's axes and mm (core/node_local.h): its
// world rotation q = (x, y, z, w), unit, and origin.
struct BlockWorld {
  Lanes q[4];
  Lanes origin_mm[3];
};

node_local::Node node_at(const BlockWorld& w, std::size_t i) {
  return {{w.q[0][i], w.q[1][i], w.q[2][i], w.q[3][i]},
          {w.origin_mm[0][i], w.origin_mm[1][i], w.origin_mm[2][i]}};
}

void store(const node_local::Node& node, Lanes* q, Lanes* t, std::size_t i) {
  q[0][i] = node.rotation.x, q[1][i] = node.rotation.y, q[2][i] = node.rotation.z;
  q[3][i] = node.rotation.w;
  t[0][i] = node.origin_mm.x, t[1][i] = node.origin_mm.y, t[2][i] = node.origin_mm.z;
}

class RunConverter {
 public:
  RunConverter(const HandRig& rig, const TakeStream& take, const Eigen::Matrix3d& axes,
               std::span<const Eigen::Vector3d> pivots_mm, TakeKeys& keys)
      : rig_(rig), take_(take), pivots_mm_(pivots_mm), keys_(keys), world_(rig.segments.size()) {
    // The axes are a signed permutation: (axes · v)[k] = sign[k] · v[from[k]], exactly.
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) {
        if (axes(k, j) != 0.0) from_[k] = j, sign_[k] = axes(k, j);
      }
      assert(std::abs(sign_[k]) == 1.0);
    }
    for (std::size_t s = 0; s < rig.segments.size(); ++s)
      assert(rig.segments[s].parent < static_cast<int>(s));
  }

  // Frames [begin, end) into keys_.storage; ends: one per segment. Adds the frames done to
  // `done` as it goes and, when `report` is set, reports the total now and then.
  void convert(std::size_t begin, std::size_t end, std::vector<RunEnds>& ends,
               std::atomic<std::size_t>& done, const std::function<void(std::size_t)>* report) {
    const std::size_t segments = rig_.segments.size();
    ends.resize(segments);
    const std::unique_ptr<MotionReader> reader = take_.open();
    std::size_t unreported = 0;
    for (std::size_t f = begin; f < end;) {
      const std::span<const RigidMotion> rows = reader->read(f);
      assert(!rows.empty() && rows.size() % segments == 0);
      const std::size_t n = std::min(rows.size() / segments, end - f);
      for (std::size_t i = 0; i < n; i += kLanes) {
        const std::size_t lanes = std::min(kLanes, n - i);
        block(f + i, lanes, rows.subspan(i * segments, lanes * segments), f + i == begin, ends);
      }
      f += n;
      unreported += n;
      if (unreported >= kReportFrames) {
        const std::size_t total =
            done.fetch_add(unreported, std::memory_order_relaxed) + unreported;
        unreported = 0;
        if (report != nullptr) (*report)(total);
      }
    }
    done.fetch_add(unreported, std::memory_order_relaxed);
  }

 private:
  // The block has a non-finite or non-unit motion: the first, frame by frame, is the error.
  [[noreturn]] void throw_first_bad(std::size_t f0, std::size_t n,
                                    std::span<const RigidMotion> rows) const {
    const std::size_t segments = rig_.segments.size();
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t s = 0; s < segments; ++s) {
        const RigidMotion& m = rows[i * segments + s];
        if (!bakeable(m)) {
          throw InputError(take_source(take_), "frame " + std::to_string(f0 + i),
                           motion_problem(m, rig_.segments[s].name));
        }
      }
    }
    throw std::logic_error("node_keys: a bad motion was seen but not found again");
  }

  void block(std::size_t f0, std::size_t n, std::span<const RigidMotion> rows, bool first,
             std::vector<RunEnds>& ends) {
    const std::size_t segments = rig_.segments.size();
    const std::size_t frames = keys_.frames;
    for (std::size_t s = 0; s < segments; ++s) {
      // Gather (lanes ≥ n repeat the last frame), then the node's world rotation and origin.
      BlockWorld& w = world_[s];
      Lanes t_mm[3];
      bool fine = true;  // every lane bakeable
      for (std::size_t i = 0; i < kLanes; ++i) {
        const RigidMotion& m = rows[std::min(i, n - 1) * segments + s];
        fine = fine && bakeable(m);
        for (int k = 0; k < 4; ++k) w.q[k][i] = m.rotation.coeffs()[k];
        for (int k = 0; k < 3; ++k) t_mm[k][i] = m.translation_mm[k];
      }
      if (!fine) [[unlikely]]
        throw_first_bad(f0, n, rows);
      const node_local::Vector pivot{pivots_mm_[s].x(), pivots_mm_[s].y(), pivots_mm_[s].z()};
      for (std::size_t i = 0; i < kLanes; ++i) {
        const node_local::Node node =
            node_local::world({w.q[0][i], w.q[1][i], w.q[2][i], w.q[3][i]},
                              {t_mm[0][i], t_mm[1][i], t_mm[2][i]}, pivot);
        store(node, w.q, w.origin_mm, i);
      }

      // Local to the parent (a root's is its world), then in glTF's axes and metres: C L C⁻¹
      // with C the signed permutation `axes` moves the rotation's vector part exactly and
      // keeps w.
      Lanes rig_q[4], rig_t[3];
      if (const int parent = rig_.segments[s].parent; parent >= 0) {
        const BlockWorld& up = world_[static_cast<std::size_t>(parent)];
        for (std::size_t i = 0; i < kLanes; ++i)
          store(node_local::local(node_at(up, i), node_at(w, i)), rig_q, rig_t, i);
      } else {
        std::copy_n(&w.q[0][0], 4 * kLanes, &rig_q[0][0]);
        std::copy_n(&w.origin_mm[0][0], 3 * kLanes, &rig_t[0][0]);
      }
      Lanes local_q[4], local_t[3];
      for (int k = 0; k < 3; ++k) {
        const double* q = rig_q[from_[k]];
        const double* t = rig_t[from_[k]];
        for (std::size_t i = 0; i < kLanes; ++i) {
          local_q[k][i] = sign_[k] * q[i];
          local_t[k][i] = kMmToM * (sign_[k] * t[i]);
        }
      }
      std::copy_n(rig_q[3], kLanes, local_q[3]);

      // Hemisphere: each key in the previous key's (the run's first key as it comes).
      RunEnds& e = ends[s];
      Lanes dot;
      for (std::size_t i = 0; i < kLanes; ++i) {
        double previous[4];
        for (int k = 0; k < 4; ++k) previous[k] = i > 0 ? local_q[k][i - 1] : e.last_q[k];
        dot[i] = previous[0] * local_q[0][i] + previous[1] * local_q[1][i] +
                 previous[2] * local_q[2][i] + previous[3] * local_q[3][i];
      }
      double flip = 1.0;  // the sign applied to the previous lane
      for (std::size_t i = 0; i < n; ++i) {
        // Lane 0 is compared with the stored key as written, later lanes with their unflipped
        // predecessor: flip when the dot product with the key as written is negative.
        const double as_written = i == 0 ? dot[0] : flip * dot[i];
        flip = (i == 0 && first) || !(as_written < 0.0) ? 1.0 : -1.0;
        for (int k = 0; k < 4; ++k) local_q[k][i] *= flip;
      }

      // The run's first key and the range of its keys; the keys as floats.
      if (first) {
        for (int k = 0; k < 4; ++k) e.first_q[k] = e.min_q[k] = e.max_q[k] = local_q[k][0];
        for (int k = 0; k < 3; ++k) e.first_t[k] = e.min_t[k] = e.max_t[k] = local_t[k][0];
      }
      for (std::size_t i = 0; i < n; ++i) {
        for (int k = 0; k < 4; ++k) {
          e.min_q[k] = std::min(e.min_q[k], local_q[k][i]);
          e.max_q[k] = std::max(e.max_q[k], local_q[k][i]);
        }
        for (int k = 0; k < 3; ++k) {
          e.min_t[k] = std::min(e.min_t[k], local_t[k][i]);
          e.max_t[k] = std::max(e.max_t[k], local_t[k][i]);
        }
      }
      for (int k = 0; k < 4; ++k) e.last_q[k] = local_q[k][n - 1];
      float* t_out = keys_.storage.get() + s * 7 * frames + 3 * f0;
      float* q_out = keys_.storage.get() + s * 7 * frames + 3 * frames + 4 * f0;
      for (std::size_t i = 0; i < n; ++i) {
        for (int k = 0; k < 3; ++k) t_out[3 * i + k] = static_cast<float>(local_t[k][i]);
        for (int k = 0; k < 4; ++k)
          q_out[4 * i + k] = static_cast<float>(local_q[k][i]);  // unit to float rounding
      }
    }
  }

  const HandRig& rig_;
  const TakeStream& take_;
  std::span<const Eigen::Vector3d> pivots_mm_;
  TakeKeys& keys_;
  int from_[3] = {0, 1, 2};
  double sign_[3] = {1, 1, 1};
  std::vector<BlockWorld> world_;
};

// Every key of a range [lo, hi] (componentwise) within kConstantTolerance of `first`.
template <typename Vec>
bool within(const Vec& lo, const Vec& first, const Vec& hi) {
  return (hi - first).maxCoeff() <= kConstantTolerance &&
         (first - lo).maxCoeff() <= kConstantTolerance;
}

}  // namespace

std::string take_source(const TakeStream& take) { return "take '" + take.name + "'"; }

TakeKeys node_keys(const HandRig& rig, const TakeStream& take, const Eigen::Matrix3d& axes,
                   std::span<const Eigen::Vector3d> pivots_mm, unsigned threads,
                   const std::function<void(std::size_t)>& progress) {
  const std::size_t segments = rig.segments.size();
  const std::size_t frames = take.frames;
  assert(frames > 0 && pivots_mm.size() == segments);
  TakeKeys keys;
  keys.frames = frames;
  keys.storage = std::make_unique_for_overwrite<float[]>(7 * segments * frames);

  // Runs of whole kRunAlignFrames blocks, one per thread.
  const std::size_t blocks = (frames + kRunAlignFrames - 1) / kRunAlignFrames;
  const std::size_t runs = std::clamp<std::size_t>(threads, 1, blocks);
  std::vector<std::size_t> bounds(runs + 1);
  for (std::size_t r = 0; r <= runs; ++r)
    bounds[r] = std::min(frames, blocks * r / runs * kRunAlignFrames);
  std::vector<std::vector<RunEnds>> ends(runs);
  std::vector<std::exception_ptr> errors(runs);
  std::atomic<std::size_t> done{0};
  auto run = [&](std::size_t r) {
    try {
      // The calling thread (run 0) reports for all.
      const std::function<void(std::size_t)>* report = r == 0 && progress ? &progress : nullptr;
      RunConverter(rig, take, axes, pivots_mm, keys)
          .convert(bounds[r], bounds[r + 1], ends[r], done, report);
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
  if (progress) progress(frames);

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
        std::transform(rotation + 4 * bounds[r], rotation + 4 * bounds[r + 1],
                       rotation + 4 * bounds[r], [](float c) { return -c; });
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
