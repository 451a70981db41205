#include "animation/reduce_keys.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/errors.h"
#include "core/node_local.h"

namespace glovebake {
namespace {

constexpr double kConstantMm = 1e-6;  // the exporter's 1e-9 m
constexpr double kConstantQuaternion = 1e-9;
// First-pass budget of one channel: this share of the tolerance over sqrt(channels on the
// longest chain through it). Errors of different channels rarely add up in full, so this is
// optimistic; the verification passes insert keys where it was too optimistic.
constexpr double kInitialShare = 2.0;
// A channel holds one value over the whole take when that costs it at most this share of the
// tolerance over the channels on the longest chain through it. Windows are independent, so a
// held channel cannot take keys later: along any chain the held ones use at most half the
// tolerance, and keys on the others can always bring the rest within it.
constexpr double kHoldShare = 0.5;
// Storing a unit quaternion as normalised shorts moves each component by at most 0.5 / 32767,
// the quaternion by at most 1 / 32767 and so the rotation by at most twice that angle.
constexpr double kShortAngle = 2.0 / 32767.0 * 1.001;
// Short rotation keys are used where their rounding costs at most this share of the tolerance.
constexpr double kShortShare = 0.05;
// The selection aims a little inside the tolerance: its incremental checks and the final one
// from scratch can differ at rounding level (~1e-6 mm).
constexpr double kTargetMargin = 1e-4;
// Jitter: keys hold the mean of their frame and this many neighbours on each side.
constexpr std::size_t kJitterRadius = 2;

// glTF's slerp (shortest arc), with the interval's angle computed once.
class Slerp {
 public:
  Slerp() = default;
  Slerp(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) : a_(a.coeffs()), b_(b.coeffs()) {
    double d = a_.dot(b_);
    if (d < 0) d = -d, b_ = -b_;
    linear_ = d > 1.0 - 1e-12;  // sin θ ≈ 0: nlerp, which differs by O(θ³)
    if (!linear_) {
      theta_ = std::acos(d);
      cos_ = d;
      inv_sin_ = 1.0 / std::sin(theta_);
    }
  }
  // sin((1 − u)θ) = sin θ cos uθ − cos θ sin uθ: one sin and cos of uθ per frame.
  Eigen::Quaterniond operator()(double u) const {
    Eigen::Vector4d c;
    if (linear_) {
      c = ((1.0 - u) * a_ + u * b_).normalized();
    } else {
      const double sin_u = std::sin(u * theta_) * inv_sin_, cos_u = std::cos(u * theta_);
      c = (cos_u - cos_ * sin_u) * a_ + sin_u * b_;
    }
    return Eigen::Quaterniond(c[3], c[0], c[1], c[2]);  // coeffs are x y z w
  }

 private:
  Eigen::Vector4d a_ = Eigen::Vector4d(0, 0, 0, 1), b_ = Eigen::Vector4d(0, 0, 0, 1);
  double theta_ = 0.0, cos_ = 1.0, inv_sin_ = 0.0;
  bool linear_ = true;
};

// Chord length of the rotation between two unit quaternions per unit radius: 2 sin(θ/2).
double chord(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const double d = a.dot(b);
  return 2.0 * std::sqrt(std::max(0.0, 1.0 - d * d));
}

// What every window of a take shares, rig frame, mm.
struct Take {
  std::string name;
  double fps = 0.0;
  std::size_t frames = 0;
  std::size_t segments = 0;
  const HandRig* rig = nullptr;
  std::vector<int> parent;
  std::vector<std::vector<std::size_t>> chain;  // root .. s
  // Points per segment: x (pose 0) in [point_begin[s], point_begin[s + 1]), z = x − pivot_s.
  std::vector<std::size_t> point_begin;
  std::vector<Eigen::Vector3d> x, z;
  // Per segment: the centre of its z's bounding box and the farthest z from it, for a cheap
  // upper bound of its error (compose).
  std::vector<Eigen::Vector3d> centre;
  std::vector<double> reach;
  std::vector<Eigen::Vector3d> pivot;             // per segment
  std::vector<Eigen::Vector3d> rest_translation;  // per segment: pivot − parent pivot
  std::vector<char> has_points;                   // the subtree of s has points
  std::vector<double> budget_mm, hold_budget_mm;  // per channel
  // Decided over the whole take before any window is reduced. Channel c: segment c / 2,
  // rotation when c is even, translation when odd.
  std::vector<char> shorts;   // per segment: rotations stored as normalised shorts
  std::vector<char> at_rest;  // per channel: constant at the rest value (no channel)
  std::vector<char> held;     // per channel: one key over the whole take
  std::vector<Eigen::Quaterniond> held_rotation;       // per segment, as stored
  std::vector<Eigen::Quaterniond> held_unit_rotation;  // renormalised, as a viewer decodes it
  std::vector<Eigen::Vector3d> held_translation;       // per segment, as stored

  // Frame k's time as the file stores it, float(k / fps): a viewer interpolates between keys
  // at these times, so the checks do too (the exact ratio (k − a) / (b − a) differs from it by
  // float rounding, up to 0.1 % of a frame's motion late in a long take).
  double time_s(std::size_t k) const {
    return fps > 0 ? double(static_cast<float>(double(k) / fps)) : double(k);
  }
};

Take make_take(const std::string& name, double fps, std::size_t frames, const HandRig& rig,
               std::span<const Eigen::Vector3d> pivots_mm, std::span<const TriangleMesh> meshes) {
  Take t;
  t.name = name;
  t.fps = fps;
  t.frames = frames;
  t.rig = &rig;
  t.segments = rig.segments.size();
  assert(pivots_mm.size() == t.segments);
  assert(meshes.empty() || meshes.size() == t.segments);
  for (const Segment& segment : rig.segments) t.parent.push_back(segment.parent);
  t.pivot.assign(pivots_mm.begin(), pivots_mm.end());
  t.chain.resize(t.segments);
  for (std::size_t s = 0; s < t.segments; ++s) {
    assert(t.parent[s] < static_cast<int>(s));
    if (const int p = t.parent[s]; p >= 0) t.chain[s] = t.chain[std::size_t(p)];
    t.chain[s].push_back(s);
  }
  t.point_begin.push_back(0);
  for (std::size_t s = 0; s < t.segments; ++s) {
    assert(pivots_mm[s].allFinite());
    // A marker inside the mesh's box is bounded by its corners (the error is convex).
    Eigen::AlignedBox3d box;
    if (!meshes.empty())
      for (const Eigen::Vector3f& v : meshes[s].positions_mm) box.extend(v.cast<double>());
    for (int m : rig.segments[s].markers) {
      const Eigen::Vector3d& p = rig.reference_mm[std::size_t(m)];
      if (p.allFinite() && (box.isEmpty() || !box.contains(p))) t.x.push_back(p);
    }
    if (!box.isEmpty()) {
      for (int corner = 0; corner < 8; ++corner) {
        t.x.push_back(box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)));
      }
    }
    while (t.z.size() < t.x.size()) t.z.push_back(t.x[t.z.size()] - pivots_mm[s]);
    Eigen::AlignedBox3d z_box;
    for (std::size_t i = t.point_begin.back(); i < t.z.size(); ++i) z_box.extend(t.z[i]);
    t.centre.push_back(z_box.isEmpty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(z_box.center()));
    double reach = 0.0;
    for (std::size_t i = t.point_begin.back(); i < t.z.size(); ++i)
      reach = std::max(reach, (t.z[i] - t.centre.back()).norm());
    t.reach.push_back(reach);
    t.point_begin.push_back(t.x.size());
  }
  for (std::size_t s = 0; s < t.segments; ++s) {
    const int p = t.parent[s];
    t.rest_translation.push_back(p >= 0 ? Eigen::Vector3d(t.pivot[s] - t.pivot[std::size_t(p)])
                                        : t.pivot[s]);
  }
  t.has_points.assign(t.segments, 0);
  std::vector<std::size_t> height(t.segments, 1);
  for (std::size_t s = t.segments; s-- > 0;) {
    if (t.point_begin[s] < t.point_begin[s + 1]) {
      for (std::size_t a : t.chain[s]) t.has_points[a] = 1;
    }
    if (const int p = t.parent[s]; p >= 0)
      height[std::size_t(p)] = std::max(height[std::size_t(p)], height[s] + 1);
  }
  // Channels on the longest chain through s: its ancestors' and its descendants', two each.
  for (std::size_t s = 0; s < t.segments; ++s) {
    const double channels = 2.0 * double(t.chain[s].size() + height[s] - 1);
    for (int i = 0; i < 2; ++i) {
      t.budget_mm.push_back(kInitialShare / std::sqrt(channels));  // times the tolerance, later
      t.hold_budget_mm.push_back(kHoldShare / channels);
    }
  }
  t.shorts.assign(t.segments, 0);
  t.at_rest.assign(2 * t.segments, 0);
  t.held.assign(2 * t.segments, 0);
  t.held_rotation.assign(t.segments, Eigen::Quaterniond::Identity());
  t.held_unit_rotation = t.held_rotation;
  t.held_translation = t.rest_translation;
  return t;
}

// One frame of a take in the reducer's terms: per segment its world motion (rotation
// normalised) and its node-local TRS (core/node_local.h, as the exporter computes it), the
// local rotation's sign as computed (callers keep it continuous).
struct FrameValues {
  std::vector<Eigen::Quaterniond> world_rotation, local_rotation;
  std::vector<Eigen::Vector3d> world_translation, local_translation, origin;
  explicit FrameValues(std::size_t segments)
      : world_rotation(segments),
        local_rotation(segments),
        world_translation(segments),
        local_translation(segments),
        origin(segments) {}
};

using node_local::eigen;
using node_local::plain;

// Frame k's values from its rows (one motion per segment). Throws InputError(take, "frame k")
// for a non-finite motion or a rotation that is not a unit quaternion.
void convert_frame(const Take& t, const RigidMotion* rows, std::size_t k, FrameValues& out) {
  for (std::size_t s = 0; s < t.segments; ++s) {
    const RigidMotion& m = rows[s];
    if (!bakeable(m)) [[unlikely]] {
      throw InputError("take '" + t.name + "'", "frame " + std::to_string(k),
                       motion_problem(m, t.rig->segments[s].name));
    }
    out.world_translation[s] = m.translation_mm;
    const node_local::Node node =
        node_local::world(plain(m.rotation), plain(m.translation_mm), plain(t.pivot[s]));
    out.world_rotation[s] = eigen(node.rotation);
    out.origin[s] = eigen(node.origin_mm);
    if (const int p = t.parent[s]; p >= 0) {
      const node_local::Node parent{plain(out.world_rotation[std::size_t(p)]),
                                    plain(out.origin[std::size_t(p)])};
      const node_local::Node local = node_local::local(parent, node);
      out.local_rotation[s] = eigen(local.rotation);
      out.local_translation[s] = eigen(local.origin_mm);
    } else {
      out.local_rotation[s] = out.world_rotation[s];
      out.local_translation[s] = out.origin[s];
    }
  }
}

// Frames [first, first + frames) of a take: the full animation and its local channels.
// Per-segment arrays are [s * frames + k], k relative to `first`.
struct Window {
  const Take* t = nullptr;
  std::size_t first = 0;
  std::size_t frames = 0;
  std::vector<Eigen::Quaterniond> world_rotation;
  std::vector<Eigen::Matrix3d> full_matrix;        // world rotation as a matrix
  std::vector<Eigen::Vector3d> full_origin;        // W_s · 0 of the full animation
  std::vector<Eigen::Quaterniond> local_rotation;  // hemisphere-continuous within the window
  std::vector<Eigen::Vector3d> local_translation;
  // The frames' own values as keys store them (store_keys): rotations rounded to their storage
  // and renormalised as a viewer decodes them, translations float metres.
  std::vector<Eigen::Quaterniond> stored_rotation;
  std::vector<Eigen::Vector3d> stored_translation;
  std::vector<double> time_s;  // per frame, as the file stores it
  // Key values given by a selection (frames relative to `first`), else the frames' own, as
  // stored.
  std::span<const KeySelection> given;

  double weight(std::size_t a, std::size_t b, std::size_t k) const {
    return (time_s[k] - time_s[a]) / (time_s[b] - time_s[a]);
  }
  // The value the key of frame k (key index i) of segment s holds, as a viewer decodes it.
  Eigen::Quaterniond key_rotation_at(std::size_t s, std::size_t i, std::size_t k) const {
    if (!given.empty() && !given[s].rotations.empty()) return given[s].rotations[i].normalized();
    if (t->held[2 * s]) return t->held_unit_rotation[s];
    return stored_rotation[s * frames + k];
  }
  Eigen::Vector3d key_translation_at(std::size_t s, std::size_t i, std::size_t k) const {
    if (!given.empty() && !given[s].translations_mm.empty()) return given[s].translations_mm[i];
    if (t->held[2 * s + 1]) return t->held_translation[s];
    return stored_translation[s * frames + k];
  }
};

// Fills `w` (its storage reused) with frames first .. of `rows`; without `full`, only the local
// channels (all the statistics pass needs).
void fill_window(const Take& t, std::span<const RigidMotion> rows, std::size_t first, Window& w,
                 bool full = true) {
  w.t = &t;
  w.first = first;
  w.frames = rows.size() / t.segments;
  const std::size_t n = w.frames, segments = t.segments;
  const std::size_t full_size = full ? segments * n : 0;
  w.world_rotation.resize(full_size);
  w.full_matrix.resize(full_size);
  w.full_origin.resize(full_size);
  w.local_rotation.resize(segments * n);
  w.local_translation.resize(segments * n);
  w.time_s.resize(n);
  FrameValues v(segments);
  for (std::size_t k = 0; k < n; ++k) {
    w.time_s[k] = t.time_s(first + k);
    convert_frame(t, rows.data() + k * segments, first + k, v);
    for (std::size_t s = 0; s < segments; ++s) {
      const std::size_t i = s * n + k;
      if (full) {
        w.world_rotation[i] = v.world_rotation[s];
        w.full_matrix[i] = v.world_rotation[s].toRotationMatrix();
        w.full_origin[i] = v.origin[s];
      }
      Eigen::Quaterniond local_r = v.local_rotation[s];
      if (k > 0 && w.local_rotation[i - 1].dot(local_r) < 0) local_r.coeffs() = -local_r.coeffs();
      w.local_rotation[i] = local_r;
      w.local_translation[i] = v.local_translation[s];
    }
  }
  w.stored_rotation.clear();
  w.stored_translation.clear();
}

Window make_window(const Take& t, std::span<const RigidMotion> rows, std::size_t first) {
  Window w;
  fill_window(t, rows, first, w);
  return w;
}

// The frames' own values as keys store them, once the storage is decided.
void store_keys(Window& w) {
  const Take& t = *w.t;
  w.stored_rotation.resize(w.local_rotation.size());
  w.stored_translation.resize(w.local_translation.size());
  for (std::size_t s = 0; s < t.segments; ++s) {
    for (std::size_t k = s * w.frames; k < (s + 1) * w.frames; ++k) {
      w.stored_rotation[k] = key_rotation(w.local_rotation[k], t.shorts[s]).normalized();
      w.stored_translation[k] = key_translation_mm(w.local_translation[k]);
    }
  }
}

// Drops the window's frames outside [from, from + count).
void trim(Window& w, std::size_t from, std::size_t count) {
  assert(from + count <= w.frames);
  const std::size_t n = w.frames;
  const auto cut = [&](auto& v) {
    for (std::size_t s = 0; s < w.t->segments; ++s) {
      std::copy_n(v.begin() + std::ptrdiff_t(s * n + from), count,
                  v.begin() + std::ptrdiff_t(s * count));
    }
    v.resize(w.t->segments * count);
  };
  cut(w.world_rotation);
  cut(w.full_matrix);
  cut(w.full_origin);
  cut(w.local_rotation);
  cut(w.local_translation);
  std::copy_n(w.time_s.begin() + std::ptrdiff_t(from), count, w.time_s.begin());
  w.time_s.resize(count);
  w.first += from;
  w.frames = count;
}

// Channel weights: the rotation error of node a moves a point p of its subtree by at most
// 2 sin(θ/2) |p − o_a| (o_a the node's origin), its translation error by |Δl| — and the
// composed error is at most the sum of these along the chain (the other factors of the
// composition are isometries). radius[a * frames + k] bounds |p(k) − o_a(k)| over the subtree
// points by |c_s(k) − o_a(k)| + reach_s (c_s the posed centre of segment s's points): a few
// per cent above the farthest point, at a tenth of the cost of visiting every point.
void subtree_radius(const Window& w, std::vector<double>& radius) {
  const Take& t = *w.t;
  const std::size_t n = w.frames;
  radius.assign(t.segments * n, 0.0);
  for (std::size_t s = 0; s < t.segments; ++s) {
    if (t.point_begin[s] == t.point_begin[s + 1]) continue;
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d c = w.full_matrix[s * n + k] * t.centre[s] + w.full_origin[s * n + k];
      for (std::size_t a : t.chain[s]) {
        double& r = radius[a * n + k];
        r = std::max(r, (c - w.full_origin[a * n + k]).norm() + t.reach[s]);
      }
    }
  }
}

// What the whole take needs to know before its windows are reduced, gathered window by window
// and merged (maxima).
struct Stats {
  std::vector<double> max_radius_mm;  // per segment (an upper bound)
  std::vector<double> constant_dev;   // per channel: max componentwise |v_k − v_0|
  std::vector<double> hold_dev_mm;    // per channel: max point error of holding frame 0
  explicit Stats(std::size_t segments)
      : max_radius_mm(segments, 0.0),
        constant_dev(2 * segments, 0.0),
        hold_dev_mm(2 * segments, 0.0) {}
  void merge(const Stats& o) {
    for (std::size_t i = 0; i < max_radius_mm.size(); ++i)
      max_radius_mm[i] = std::max(max_radius_mm[i], o.max_radius_mm[i]);
    for (std::size_t i = 0; i < constant_dev.size(); ++i) {
      constant_dev[i] = std::max(constant_dev[i], o.constant_dev[i]);
      hold_dev_mm[i] = std::max(hold_dev_mm[i], o.hold_dev_mm[i]);
    }
  }
};

// The window's contribution to Stats; frame0: the take's frame 0.
// An upper bound of subtree_radius from the local translations alone (|o_s − o_a| is at most
// the sum of |l_j| from a down to s), cheap enough for the statistics pass.
void subtree_radius_bound(const Window& w, std::vector<double>& radius) {
  const Take& t = *w.t;
  const std::size_t n = w.frames;
  radius.assign(t.segments * n, 0.0);
  for (std::size_t s = 0; s < t.segments; ++s) {
    double reach = 0.0;
    for (std::size_t i = t.point_begin[s]; i < t.point_begin[s + 1]; ++i)
      reach = std::max(reach, t.z[i].norm());
    std::fill_n(radius.begin() + std::ptrdiff_t(s * n), n, reach);
  }
  for (std::size_t s = t.segments; s-- > 0;) {
    const int p = t.parent[s];
    if (p < 0 || !t.has_points[s]) continue;
    for (std::size_t k = 0; k < n; ++k) {
      double& up = radius[std::size_t(p) * n + k];
      up = std::max(up, radius[s * n + k] + w.local_translation[s * n + k].norm());
    }
  }
}

Stats measure(const Window& w, const FrameValues& frame0, std::vector<double>& radius) {
  const Take& t = *w.t;
  const std::size_t n = w.frames;
  Stats stats(t.segments);
  subtree_radius_bound(w, radius);
  for (std::size_t s = 0; s < t.segments; ++s) {
    const Eigen::Vector4d q0 = frame0.local_rotation[s].coeffs();
    const Eigen::Vector3d& l0 = frame0.local_translation[s];
    double& max_radius = stats.max_radius_mm[s];
    double &rotation_dev = stats.constant_dev[2 * s],
           &translation_dev = stats.constant_dev[2 * s + 1];
    double &rotation_hold = stats.hold_dev_mm[2 * s],
           &translation_hold = stats.hold_dev_mm[2 * s + 1];
    for (std::size_t k = 0; k < n; ++k) {
      const double r = radius[s * n + k];
      max_radius = std::max(max_radius, r);
      const Eigen::Vector4d q = w.local_rotation[s * n + k].coeffs();
      const double d = q.dot(q0);
      rotation_dev = std::max(
          rotation_dev,
          (d < 0 ? Eigen::Vector4d(q + q0) : Eigen::Vector4d(q - q0)).lpNorm<Eigen::Infinity>());
      rotation_hold = std::max(rotation_hold, 2.0 * std::sqrt(std::max(0.0, 1.0 - d * d)) * r);
      const Eigen::Vector3d dl = w.local_translation[s * n + k] - l0;
      translation_dev = std::max(translation_dev, dl.lpNorm<Eigen::Infinity>());
      if (t.has_points[s]) translation_hold = std::max(translation_hold, dl.norm());
    }
  }
  return stats;
}

// Decides per segment and channel how the take's keys are stored: short rotations where their
// rounding is small against the tolerance (it is part of every error computed, so the bound
// includes it), channels at rest, channels that hold one value over the whole take.
void decide_storage(Take& t, const Stats& stats, const FrameValues& frame0, double tolerance_mm,
                    bool every_frame) {
  for (std::size_t s = 0; s < t.segments; ++s) {
    t.shorts[s] = !every_frame && tolerance_mm > 0 &&
                  kShortAngle * stats.max_radius_mm[s] <= kShortShare * tolerance_mm;
    const Eigen::Vector4d q0 = frame0.local_rotation[s].coeffs();
    const bool rotation_constant = stats.constant_dev[2 * s] <= kConstantQuaternion;
    const bool translation_constant = stats.constant_dev[2 * s + 1] <= kConstantMm;
    t.at_rest[2 * s] = rotation_constant &&
                       std::min((q0 - Eigen::Vector4d(0, 0, 0, 1)).lpNorm<Eigen::Infinity>(),
                                (q0 + Eigen::Vector4d(0, 0, 0, 1)).lpNorm<Eigen::Infinity>()) <=
                           kConstantQuaternion;
    t.at_rest[2 * s + 1] =
        translation_constant &&
        (frame0.local_translation[s] - t.rest_translation[s]).lpNorm<Eigen::Infinity>() <=
            kConstantMm;
    t.held_rotation[s] = t.at_rest[2 * s] ? Eigen::Quaterniond::Identity()
                                          : key_rotation(frame0.local_rotation[s], t.shorts[s]);
    t.held_unit_rotation[s] = t.held_rotation[s].normalized();
    t.held_translation[s] = t.at_rest[2 * s + 1] ? t.rest_translation[s]
                                                 : key_translation_mm(frame0.local_translation[s]);
    if (every_frame || tolerance_mm <= 0) {
      t.held[2 * s] = rotation_constant;
      t.held[2 * s + 1] = translation_constant;
      continue;
    }
    // Holding a value v instead of frame 0's costs at most |v − frame 0| more (triangle
    // inequality), the rotation's scaled by the largest radius.
    const double rotation_cost =
        stats.hold_dev_mm[2 * s] +
        chord(t.held_rotation[s].normalized(), frame0.local_rotation[s]) * stats.max_radius_mm[s];
    const double translation_cost =
        t.has_points[s] ? stats.hold_dev_mm[2 * s + 1] +
                              (t.held_translation[s] - frame0.local_translation[s]).norm()
                        : 0.0;
    t.held[2 * s] = rotation_constant || rotation_cost <= t.hold_budget_mm[2 * s] * tolerance_mm;
    t.held[2 * s + 1] =
        translation_constant || translation_cost <= t.hold_budget_mm[2 * s + 1] * tolerance_mm;
  }
}

// keys[c]: ascending kept frames of channel c (relative to the window); one key = hold it.
using Keys = std::vector<std::vector<std::uint32_t>>;

// Walks the frames of a range in order, giving each channel's interpolated value.
class Interpolator {
 public:
  Interpolator(const Window& w, const Keys& keys)
      : w_(w),
        keys_(keys),
        index_(keys.size()),
        slerp_(keys.size() / 2),
        qa_(keys.size() / 2),
        qb_(keys.size() / 2),
        ta_(keys.size() / 2),
        tb_(keys.size() / 2) {}

  void seek(std::size_t k) {
    for (std::size_t ch = 0; ch < keys_.size(); ++ch) {
      const auto& kc = keys_[ch];
      const auto it = std::upper_bound(kc.begin(), kc.end(), std::uint32_t(k));
      index_[ch] = it == kc.begin() ? 0 : std::size_t(it - kc.begin()) - 1;
      update(ch);
    }
  }
  void advance(std::size_t k) {
    for (std::size_t ch = 0; ch < keys_.size(); ++ch) {
      const auto& kc = keys_[ch];
      bool moved = false;
      while (index_[ch] + 1 < kc.size() && kc[index_[ch] + 1] <= k) ++index_[ch], moved = true;
      if (moved) update(ch);
    }
  }
  // The interval of channel ch around the current frame: [a, b], a == b when holding.
  std::pair<std::size_t, std::size_t> interval(std::size_t ch) const {
    const auto& kc = keys_[ch];
    const std::size_t a = kc[index_[ch]];
    return {a, index_[ch] + 1 < kc.size() ? kc[index_[ch] + 1] : a};
  }
  Eigen::Quaterniond rotation(std::size_t s, std::size_t k) const {
    const auto [a, b] = interval(2 * s);
    // Holding, or before the first key: the first key's value; after the interval: its end.
    if (k <= a || a == b) return qa_[s];
    if (k >= b) return qb_[s];
    return slerp_[s](w_.weight(a, b, k));
  }
  Eigen::Vector3d translation(std::size_t s, std::size_t k) const {
    const auto [a, b] = interval(2 * s + 1);
    if (k <= a || a == b) return ta_[s];
    if (k >= b) return tb_[s];
    const double u = w_.weight(a, b, k);
    return ta_[s] + u * (tb_[s] - ta_[s]);
  }

 private:
  // The values of the channel's current interval, as a viewer decodes them.
  void update(std::size_t ch) {
    const auto [a, b] = interval(ch);
    const std::size_t s = ch / 2, i = index_[ch];
    if (ch % 2 == 0) {
      qa_[s] = w_.key_rotation_at(s, i, a);
      if (a != b) {
        qb_[s] = w_.key_rotation_at(s, i + 1, b);
        slerp_[s] = Slerp(qa_[s], qb_[s]);
      }
    } else {
      ta_[s] = w_.key_translation_at(s, i, a);
      if (a != b) tb_[s] = w_.key_translation_at(s, i + 1, b);
    }
  }

  const Window& w_;
  const Keys& keys_;
  std::vector<std::size_t> index_;
  std::vector<Slerp> slerp_;                 // per segment
  std::vector<Eigen::Quaterniond> qa_, qb_;  // per segment
  std::vector<Eigen::Vector3d> ta_, tb_;
};

// Per-frame workspace of a sweep: the reduced local and world values.
struct Frame {
  std::vector<Eigen::Quaterniond> local_rotation, world_rotation;
  std::vector<Eigen::Vector3d> local_translation, world_origin;
  std::vector<double> error_mm;  // per segment
  explicit Frame(std::size_t segments)
      : local_rotation(segments),
        world_rotation(segments),
        local_translation(segments),
        world_origin(segments),
        error_mm(segments) {}
};

// Composes frame k root to leaf from frame.local_*; fills frame.error_mm. A point x of
// segment s is off by (R_reduced − R_full) z + (o_reduced − o_full), z = x − pivot_s.
// A segment whose error is certainly below `below` (≥ 0) reports 0 instead, which is all a
// caller comparing against `below` needs: the error is at most the error at the points' centre
// c plus |R_reduced − R_full| · max |z − c|, the matrix norm being the chord of the rotation
// between them. With `raise`, `below` rises to each exact error found in the frame (for a
// maximum). The skipped exact errors could not have changed any caller's result.
void compose(const Window& w, std::size_t k, Frame& frame, double below = -1.0,
             bool raise = false) {
  const Take& t = *w.t;
  for (std::size_t s = 0; s < t.segments; ++s) {
    const Eigen::Quaterniond& q = frame.local_rotation[s];
    const Eigen::Vector3d& l = frame.local_translation[s];
    if (const int p = t.parent[s]; p >= 0) {
      const Eigen::Quaterniond& rp = frame.world_rotation[std::size_t(p)];
      frame.world_rotation[s] = rp * q;
      frame.world_origin[s] = rp * l + frame.world_origin[std::size_t(p)];
    } else {
      frame.world_rotation[s] = q;
      frame.world_origin[s] = l;
    }
    const std::size_t begin = t.point_begin[s], end = t.point_begin[s + 1];
    if (begin == end) {
      frame.error_mm[s] = 0.0;
      continue;
    }
    const Eigen::Matrix3d& full = w.full_matrix[s * w.frames + k];
    const Eigen::Vector3d b = frame.world_origin[s] - w.full_origin[s * w.frames + k];
    if (below >= 0.0) {
      // The chord as |q − p| |q + p| (= 2 sqrt(1 − (q·p)²) for unit q, p), accurate for small
      // angles; the margin covers rounding between the bound and the exact error.
      const Eigen::Vector4d& q = frame.world_rotation[s].coeffs();
      const Eigen::Vector4d& p = w.world_rotation[s * w.frames + k].coeffs();
      const double chord_mm = std::sqrt((q - p).squaredNorm() * (q + p).squaredNorm()) * t.reach[s];
      const double room = (below - 1e-12) * (1.0 - 1e-9) - chord_mm;
      const Eigen::Vector3d& c = t.centre[s];
      if (room >= 0.0 &&
          (frame.world_rotation[s] * c - full * c + b).squaredNorm() <= room * room) {
        frame.error_mm[s] = 0.0;
        continue;
      }
    }
    const Eigen::Matrix3d a = frame.world_rotation[s].toRotationMatrix() - full;
    double worst = 0.0;
    for (std::size_t i = begin; i < end; ++i)
      worst = std::max(worst, (a * t.z[i] + b).squaredNorm());
    frame.error_mm[s] = std::sqrt(worst);
    if (raise) below = std::max(below, frame.error_mm[s]);
  }
}

void interpolate(const Window& w, const Interpolator& interp, std::size_t k, Frame& frame) {
  for (std::size_t s = 0; s < w.t->segments; ++s) {
    frame.local_rotation[s] = interp.rotation(s, k);
    frame.local_translation[s] = interp.translation(s, k);
  }
}

ReductionError evaluate(const Window& w, const Keys& keys) {
  ReductionError result;
  if (w.frames == 0) return result;
  Interpolator interp(w, keys);
  Frame frame(w.t->segments);
  interp.seek(0);
  for (std::size_t k = 0; k < w.frames; ++k) {
    interp.advance(k);
    interpolate(w, interp, k, frame);
    compose(w, k, frame, result.max_error_mm, true);
    for (std::size_t s = 0; s < w.t->segments; ++s) {
      if (frame.error_mm[s] > result.max_error_mm) result = {frame.error_mm[s], w.first + k, s};
    }
  }
  return result;
}

// The take's jitter at frames [from, to) of the window (take frames w.first + k): keys at every
// frame holding the mean of the frame and its kJitterRadius neighbours on each side (fewer at
// the take's ends; the window has those neighbours), stored as floats and composed as a viewer
// would; per frame the largest distance of any checked point from the full animation.
void measure_jitter(const Window& w, std::size_t from, std::size_t to, double* jitter_mm) {
  const Take& t = *w.t;
  const std::size_t n = w.frames;
  Frame frame(t.segments);
  for (std::size_t k = from; k < to; ++k) {
    const std::size_t take_k = w.first + k;
    const std::size_t r = std::min({kJitterRadius, take_k, t.frames - 1 - take_k});
    assert(k >= r && k + r < n);
    for (std::size_t s = 0; s < t.segments; ++s) {
      if (t.at_rest[2 * s]) {
        frame.local_rotation[s] = Eigen::Quaterniond::Identity();
      } else {
        Eigen::Vector4d q = Eigen::Vector4d::Zero();
        for (std::size_t j = k - r; j <= k + r; ++j) q += w.local_rotation[s * n + j].coeffs();
        frame.local_rotation[s] =
            key_rotation(Eigen::Quaterniond(q.normalized()), false).normalized();
      }
      if (t.at_rest[2 * s + 1]) {
        frame.local_translation[s] = t.rest_translation[s];
      } else {
        Eigen::Vector3d l = Eigen::Vector3d::Zero();
        for (std::size_t j = k - r; j <= k + r; ++j) l += w.local_translation[s * n + j];
        frame.local_translation[s] = key_translation_mm(l / double(2 * r + 1));
      }
    }
    compose(w, k, frame, 0.0, true);
    jitter_mm[take_k] = *std::max_element(frame.error_mm.begin(), frame.error_mm.end());
  }
}

// The selection of one window: per channel a flag per frame (kept or not) and the sorted keys.
class Reducer {
 public:
  // radius: workspace.
  Reducer(const Window& w, double tolerance_mm, std::vector<double>& radius)
      : w_(w),
        t_(*w.t),
        tolerance_mm_(tolerance_mm),
        radius_(radius),
        flags_(2 * t_.segments),
        keys_(2 * t_.segments) {
    subtree_radius(w, radius_);
  }

  // Max estimated error of channel ch over (a, b) (a == b: over every frame, holding a) and
  // where. Rotations: slerp written as a·cos(uθ) + c·sin(uθ) (c the unit quaternion orthogonal
  // to a in the plane of a and b), the angle stepped by a rotation per frame, with u linear in
  // the frame rather than in the float key times (they differ by float rounding): no sin per
  // frame, and the composed checks use the exact slerp at the stored times.
  std::pair<double, std::size_t> worst(std::size_t ch, std::size_t a, std::size_t b) const {
    const std::size_t s = ch / 2, n = w_.frames;
    const std::size_t first = a == b ? 0 : a + 1, last = a == b ? n : b;
    double max_error = 0.0;
    std::size_t at = first;
    if (ch % 2 == 0) {
      const Eigen::Vector4d qa = w_.key_rotation_at(s, 0, a).coeffs();
      Eigen::Vector4d qb = w_.key_rotation_at(s, 0, b).coeffs();
      double d = qa.dot(qb);
      if (d < 0) qb = -qb, d = -d;
      Eigen::Vector4d c = qb - d * qa;
      const double c_norm = c.norm();
      const double theta = a == b || c_norm < 1e-12 ? 0.0 : std::atan2(c_norm, d);
      c = theta > 0 ? Eigen::Vector4d(c / c_norm) : Eigen::Vector4d::Zero();
      const double step = theta / double(std::max<std::size_t>(1, b - a));
      const double cos_step = std::cos(step), sin_step = std::sin(step);
      double cos_u = 1.0, sin_u = 0.0;
      if (first > a) {  // u at frame a + 1
        cos_u = cos_step, sin_u = sin_step;
      }
      const Eigen::Quaterniond* q = w_.local_rotation.data() + s * n;
      const double* radius = radius_.data() + s * n;
      // chord² / 4 = 1 − (v·q)² for the unit quaternion v, times radius².
      for (std::size_t k = first; k < last; ++k) {
        const Eigen::Vector4d v = cos_u * qa + sin_u * c;
        const double vq = v.dot(q[k].coeffs());
        const double e = (1.0 - vq * vq) * radius[k] * radius[k];
        if (e > max_error) max_error = e, at = k;
        const double next_cos = cos_u * cos_step - sin_u * sin_step;
        sin_u = sin_u * cos_step + cos_u * sin_step;
        cos_u = next_cos;
      }
      return {2.0 * std::sqrt(std::max(0.0, max_error)), at};
    }
    if (!t_.has_points[s]) return {0.0, first};
    const Eigen::Vector3d* l = w_.local_translation.data() + s * n;
    const Eigen::Vector3d la = w_.key_translation_at(s, 0, a);
    const Eigen::Vector3d dl = w_.key_translation_at(s, 0, b) - la;
    const double ta = w_.time_s[a], inv = a == b ? 0.0 : 1.0 / (w_.time_s[b] - ta);
    for (std::size_t k = first; k < last; ++k) {
      const double u = (w_.time_s[k] - ta) * inv;
      const double e = (la + u * dl - l[k]).squaredNorm();
      if (e > max_error) max_error = e, at = k;
    }
    return {std::sqrt(max_error), at};
  }

  // Douglas–Peucker on [a, b] (both kept): splits at the worst frame until every interval is
  // within budget and, for rotations, its keys lie in one hemisphere.
  bool split(std::size_t ch, std::size_t a, std::size_t b, double budget) {
    bool added = false;
    std::vector<std::pair<std::size_t, std::size_t>> stack{{a, b}};
    const std::size_t s = ch / 2;
    while (!stack.empty()) {
      const auto [lo, hi] = stack.back();
      stack.pop_back();
      if (hi - lo < 2) continue;
      auto [max_error, at] = worst(ch, lo, hi);
      const bool far_apart =
          ch % 2 == 0 && w_.key_rotation_at(s, 0, lo).dot(w_.key_rotation_at(s, 0, hi)) <= 0;
      if (max_error <= budget && !far_apart) continue;
      if (max_error == 0.0 || at <= lo || at >= hi) at = lo + (hi - lo) / 2;
      flags_[ch][at] = 1;
      added = true;
      stack.push_back({lo, at});
      stack.push_back({at, hi});
    }
    return added;
  }

  // A held channel: its one key. Any other: both window ends (so that windows never
  // interact) and what its budget needs between them.
  void select_channel(std::size_t ch) {
    const std::size_t n = w_.frames;
    flags_[ch].assign(n, 0);
    flags_[ch][0] = 1;
    if (!t_.held[ch] && n > 1) {
      flags_[ch][n - 1] = 1;
      split(ch, 0, n - 1, t_.budget_mm[ch] * tolerance_mm_);
    }
    rebuild(ch);
  }

  void keep_all(std::size_t ch) {
    flags_[ch].assign(w_.frames, t_.held[ch] ? 0 : 1);
    flags_[ch][0] = 1;
    rebuild(ch);
  }

  void rebuild(std::size_t ch) {
    keys_[ch].clear();
    for (std::size_t k = 0; k < w_.frames; ++k) {
      if (flags_[ch][k]) keys_[ch].push_back(std::uint32_t(k));
    }
  }

  // Verifies the frames of `ranges` (sorted, disjoint [first, last]) and refines the channel
  // to blame wherever a segment is off by more than the tolerance. Returns the frame ranges
  // whose interpolation changed (to verify again); empty when everything held.
  std::vector<std::pair<std::size_t, std::size_t>> verify(
      const std::vector<std::pair<std::size_t, std::size_t>>& ranges) {
    struct Blame {
      std::size_t channel, a, b;
      bool operator<(const Blame& o) const {
        return channel != o.channel ? channel < o.channel : a < o.a;
      }
      bool operator==(const Blame& o) const { return channel == o.channel && a == o.a; }
    };
    std::vector<Blame> blames;
    Interpolator interp(w_, keys_);
    Frame frame(t_.segments);
    const std::size_t n = w_.frames;
    for (const auto& [first, last] : ranges) {
      interp.seek(first);
      for (std::size_t k = first; k <= last; ++k) {
        interp.advance(k);
        interpolate(w_, interp, k, frame);
        compose(w_, k, frame, tolerance_mm_);
        for (std::size_t s = 0; s < t_.segments; ++s) {
          if (frame.error_mm[s] <= tolerance_mm_) continue;
          // Blame the channel on the chain with the largest bound term at this frame (held
          // channels cannot take keys).
          double max_term = -1.0;
          std::size_t blamed = 0;
          for (std::size_t a : t_.chain[s]) {
            const double rotation_term =
                chord(frame.local_rotation[a], w_.local_rotation[a * n + k]) * radius_[a * n + k];
            const double translation_term =
                (frame.local_translation[a] - w_.local_translation[a * n + k]).norm();
            if (!t_.held[2 * a] && rotation_term > max_term)
              max_term = rotation_term, blamed = 2 * a;
            if (!t_.held[2 * a + 1] && translation_term > max_term)
              max_term = translation_term, blamed = 2 * a + 1;
          }
          if (max_term < 0) continue;  // every channel held: the final check decides
          const auto [a, b] = interp.interval(blamed);
          if (a != b) blames.push_back({blamed, a, b});
        }
      }
    }
    std::sort(blames.begin(), blames.end());
    blames.erase(std::unique(blames.begin(), blames.end()), blames.end());

    std::vector<std::pair<std::size_t, std::size_t>> changed;
    std::vector<char> touched(keys_.size(), 0);
    for (const Blame& blame : blames) {
      const std::size_t ch = blame.channel;
      // Halve the channel's worst error over the interval (a key is added unless the blamed
      // channel is off only at rounding level; the final check catches that).
      const double max_error = worst(ch, blame.a, blame.b).first;
      if (!split(ch, blame.a, blame.b, 0.5 * max_error)) continue;
      touched[ch] = 1;
      changed.push_back({blame.a, blame.b});
    }
    for (std::size_t ch = 0; ch < keys_.size(); ++ch) {
      if (touched[ch]) rebuild(ch);
    }
    return merge(std::move(changed));
  }

  static std::vector<std::pair<std::size_t, std::size_t>> merge(
      std::vector<std::pair<std::size_t, std::size_t>> ranges) {
    std::sort(ranges.begin(), ranges.end());
    std::vector<std::pair<std::size_t, std::size_t>> merged;
    for (const auto& r : ranges) {
      if (!merged.empty() && r.first <= merged.back().second + 1) {
        merged.back().second = std::max(merged.back().second, r.second);
      } else {
        merged.push_back(r);
      }
    }
    return merged;
  }

  const Keys& keys() const { return keys_; }

 private:
  const Window& w_;
  const Take& t_;
  double tolerance_mm_;
  std::vector<double>& radius_;           // [s * frames + k]
  std::vector<std::vector<char>> flags_;  // per channel, per frame
  Keys keys_;
};

Keys to_keys(std::span<const KeySelection> selection) {
  Keys keys;
  for (const KeySelection& s : selection) {
    assert(!s.rotation_frames.empty() && !s.translation_frames.empty());
    keys.push_back(s.rotation_frames);
    keys.push_back(s.translation_frames);
  }
  return keys;
}

// The keys of segment s with their values as stored (frames relative to the window).
KeySelection to_selection(const Window& w, const Keys& keys, std::size_t s) {
  const Take& t = *w.t;
  KeySelection out;
  out.rotation_frames = keys[2 * s];
  out.translation_frames = keys[2 * s + 1];
  out.rotation_shorts = t.shorts[s] != 0;
  for (std::uint32_t k : out.rotation_frames) {
    out.rotations.push_back(
        t.held[2 * s] ? t.held_rotation[s]
                      : key_rotation(w.local_rotation[s * w.frames + k], out.rotation_shorts));
  }
  for (std::uint32_t k : out.translation_frames)
    out.translations_mm.push_back(w.key_translation_at(s, 0, k));
  return out;
}

// One segment's keys of a window as the file stores them, compact until the windows are joined
// (a raw take keeps a third of its frames): frames relative to the window, rotation components
// as the integers c of c / 32767 or as floats, translations as float metres. Held channels
// have none: their one key is the take's.
struct CompactKeys {
  std::vector<std::uint16_t> rotation_frames, translation_frames;
  std::vector<std::int16_t> short_rotations;  // x y z w per key
  std::vector<float> float_rotations;         // x y z w per key
  std::vector<float> translations_m;          // x y z per key

  static_assert(kReduceWindowFrames < 65535);
  void add(const KeySelection& keys, bool rotation_held, bool translation_held) {
    if (!rotation_held) {
      for (std::size_t i = 0; i < keys.rotation_frames.size(); ++i) {
        rotation_frames.push_back(std::uint16_t(keys.rotation_frames[i]));
        const Eigen::Vector4d& c = keys.rotations[i].coeffs();
        for (int j = 0; j < 4; ++j) {
          if (keys.rotation_shorts) {
            short_rotations.push_back(std::int16_t(std::lround(c[j] * 32767.0)));
          } else {
            float_rotations.push_back(static_cast<float>(c[j]));
          }
        }
      }
    }
    if (!translation_held) {
      for (std::size_t i = 0; i < keys.translation_frames.size(); ++i) {
        translation_frames.push_back(std::uint16_t(keys.translation_frames[i]));
        for (int j = 0; j < 3; ++j)
          translations_m.push_back(static_cast<float>(0.001 * keys.translations_mm[i][j]));
      }
    }
  }
  // Key i's values as KeySelection holds them (exactly: key_rotation, key_translation_mm).
  Eigen::Quaterniond rotation(std::size_t i) const {
    Eigen::Vector4d c;
    for (int j = 0; j < 4; ++j) {
      c[j] = short_rotations.empty() ? double(float_rotations[4 * i + j])
                                     : double(short_rotations[4 * i + j]) / 32767.0;
    }
    return Eigen::Quaterniond(c[3], c[0], c[1], c[2]);
  }
  Eigen::Vector3d translation_mm(std::size_t i) const {
    return {1000.0 * double(translations_m[3 * i]), 1000.0 * double(translations_m[3 * i + 1]),
            1000.0 * double(translations_m[3 * i + 2])};
  }
};

struct WindowResult {
  std::vector<CompactKeys> segments;  // frames relative to the window's first
  ReductionError error;               // of the selection as stored, take frames
  int refinement_passes = 0;
  bool over = false;  // over the tolerance even with every frame kept
};

// Reduces window frames [w.first, w.first + w.frames), every key as stored checked from
// scratch at every frame (this is the guarantee; should it fail, at rounding level, the window
// keeps every frame).
WindowResult reduce_window(Window& w, double tolerance_mm, bool every_frame,
                           std::vector<double>& radius) {
  const Take& t = *w.t;
  const std::size_t channels = 2 * t.segments;
  WindowResult result;
  Reducer reducer(w, tolerance_mm * (1.0 - kTargetMargin), radius);
  if (every_frame || tolerance_mm <= 0) {
    for (std::size_t ch = 0; ch < channels; ++ch) reducer.keep_all(ch);
  } else {
    for (std::size_t ch = 0; ch < channels; ++ch) reducer.select_channel(ch);
    std::vector<std::pair<std::size_t, std::size_t>> ranges{{0, w.frames - 1}};
    while (!ranges.empty()) {
      ranges = reducer.verify(ranges);
      if (!ranges.empty()) ++result.refinement_passes;
    }
  }
  std::vector<KeySelection> selection;
  const auto check = [&] {
    selection.clear();
    for (std::size_t s = 0; s < t.segments; ++s)
      selection.push_back(to_selection(w, reducer.keys(), s));
    w.given = selection;
    result.error = evaluate(w, reducer.keys());
    w.given = {};
  };
  check();
  if (tolerance_mm > 0 && result.error.max_error_mm > tolerance_mm && !every_frame) {
    for (std::size_t ch = 0; ch < channels; ++ch) reducer.keep_all(ch);
    check();
  }
  result.over = tolerance_mm > 0 && result.error.max_error_mm > tolerance_mm;
  result.segments.resize(t.segments);
  for (std::size_t s = 0; s < t.segments; ++s)
    result.segments[s].add(selection[s], t.held[2 * s], t.held[2 * s + 1]);
  return result;
}

// Reads the frames of a take in ascending windows that may overlap by a few frames.
class FrameCursor {
 public:
  FrameCursor(const TakeStream& take, std::size_t segments) : take_(take), segments_(segments) {}

  // Frames [begin, end), frame-major; begin not before the previous call's.
  std::span<const RigidMotion> rows(std::size_t begin, std::size_t end) {
    assert(begin >= begin_ && begin <= end && end <= take_.frames);
    std::size_t kept = 0;
    if (begin < end_) {  // the previous window's last frames
      kept = std::min(end, end_) - begin;
      std::copy_n(buffer_.begin() + std::ptrdiff_t((begin - begin_) * segments_), kept * segments_,
                  buffer_.begin());
    }
    buffer_.resize((end - begin) * segments_);
    if (!reader_ && begin + kept < end) reader_ = take_.open();
    for (std::size_t f = begin + kept; f < end;) {
      const std::span<const RigidMotion> got = reader_->read(f);
      assert(!got.empty() && got.size() % segments_ == 0);
      const std::size_t n = std::min(got.size() / segments_, end - f);
      std::copy_n(got.begin(), n * segments_,
                  buffer_.begin() + std::ptrdiff_t((f - begin) * segments_));
      f += n;
    }
    begin_ = begin, end_ = end;
    return buffer_;
  }

 private:
  const TakeStream& take_;
  std::size_t segments_;
  std::unique_ptr<MotionReader> reader_;
  std::vector<RigidMotion> buffer_;
  std::size_t begin_ = 0, end_ = 0;
};

// What a thread reuses from window to window (no allocation once the first window is done).
struct Worker {
  FrameCursor cursor;
  Window window;
  std::vector<double> radius;
  Worker(const TakeStream& take, std::size_t segments) : cursor(take, segments) {}
};

// Runs task(window, worker) for windows 0 .. count − 1 on up to `threads` threads, the calling
// one among them (it calls `report` with the windows done so far after each of its own).
// Windows are taken in ascending order, so each thread reads its frames in ascending order.
// Rethrows the error of the lowest window that failed, so the error is the take's first.
template <class Task>
void for_windows(std::size_t count, unsigned threads, const TakeStream& take, std::size_t segments,
                 const Task& task, const std::function<void(std::size_t)>& report) {
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<std::size_t> failed_at{count};
  std::mutex mutex;
  std::vector<std::pair<std::size_t, std::exception_ptr>> errors;
  const auto work = [&](bool reporting) {
    Worker worker(take, segments);
    for (std::size_t i; (i = next.fetch_add(1)) < count;) {
      if (i > failed_at.load()) break;
      try {
        task(i, worker);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        errors.emplace_back(i, std::current_exception());
        std::size_t at = failed_at.load();
        while (i < at && !failed_at.compare_exchange_weak(at, i)) {
        }
        break;
      }
      const std::size_t total = done.fetch_add(1) + 1;
      if (reporting && report) report(total);
    }
  };
  const unsigned helpers = unsigned(std::min<std::size_t>(std::max(1u, threads), count)) - 1;
  std::vector<std::thread> pool;
  for (unsigned i = 0; i < helpers; ++i) pool.emplace_back(work, false);
  work(true);
  for (std::thread& thread : pool) thread.join();
  if (!errors.empty()) {
    std::rethrow_exception(
        std::min_element(errors.begin(), errors.end(), [](const auto& a, const auto& b) {
          return a.first < b.first;
        })->second);
  }
}

// Window i covers take frames [i·W, min((i + 1)·W, n − 1)]: neighbours share their end frame,
// where every moving channel has a key.
std::size_t window_count(std::size_t frames) {
  return frames <= 1 ? 1 : (frames - 2) / kReduceWindowFrames + 1;
}
std::pair<std::size_t, std::size_t> window_frames(std::size_t i, std::size_t frames) {
  const std::size_t first = i * kReduceWindowFrames;
  return {first, std::min(first + kReduceWindowFrames, frames == 0 ? 0 : frames - 1)};
}

}  // namespace

KeyReduction reduce_keys(const TakeStream& take, const HandRig& rig,
                         std::span<const Eigen::Vector3d> pivots_mm, double tolerance_mm,
                         std::span<const TriangleMesh> meshes,
                         const std::function<void(std::size_t, std::size_t)>& progress,
                         unsigned threads) {
  assert(tolerance_mm <= 0 || tolerance_mm >= 1e-6);
  Take t = make_take(take.name, take.fps, take.frames, rig, pivots_mm, meshes);
  const std::size_t n = take.frames, segments = t.segments, channels = 2 * segments;
  KeyReduction result;
  result.segments.resize(segments);
  if (n == 0) return result;

  const std::size_t windows = window_count(n);
  const std::size_t steps = 2 * windows;  // each window's statistics, then its selection
  std::size_t told = 0;
  const auto tell = [&](std::size_t done) {
    if (progress && (done > told || done == 0)) progress(done, steps);
    told = std::max(told, done);
  };
  tell(0);

  // Pass 1: what needs the whole take (constant channels, radii), window by window.
  FrameValues frame0(segments);
  {
    FrameCursor cursor(take, segments);
    convert_frame(t, cursor.rows(0, 1).data(), 0, frame0);
  }
  std::vector<Stats> stats(windows, Stats(segments));
  for_windows(
      windows, threads, take, segments,
      [&](std::size_t i, Worker& worker) {
        auto [first, last] = window_frames(i, n);
        if (i + 1 < windows) --last;  // the next window's first frame is its own
        fill_window(t, worker.cursor.rows(first, last + 1), first, worker.window, false);
        stats[i] = measure(worker.window, frame0, worker.radius);
      },
      [&](std::size_t done) { tell(done); });
  for (std::size_t i = 1; i < windows; ++i) stats[0].merge(stats[i]);
  for (std::size_t ch = 0; ch < channels; ++ch) {
    const bool constant =
        stats[0].constant_dev[ch] <= (ch % 2 == 0 ? kConstantQuaternion : kConstantMm);
    result.keys_before += constant ? 1 : n;
  }

  // Pass 2: each window's selection, verified and checked from scratch on its own.
  std::vector<double> jitter_mm(tolerance_mm > 0 ? n : 0);
  std::vector<WindowResult> selected(windows);
  const auto select = [&](bool every_frame) {
    decide_storage(t, stats[0], frame0, tolerance_mm, every_frame);
    for_windows(
        windows, threads, take, segments,
        [&](std::size_t i, Worker& worker) {
          const auto [first, last] = window_frames(i, n);
          // Jitter needs kJitterRadius frames around each of the window's own frames.
          const bool jitter = !jitter_mm.empty() && !every_frame;
          const std::size_t margin = jitter ? kJitterRadius : 0;
          const std::size_t begin = first - std::min(first, margin);
          const std::size_t end = std::min(n, last + 1 + margin);
          Window& w = worker.window;
          fill_window(t, worker.cursor.rows(begin, end), begin, w);
          if (jitter) {
            const std::size_t own_end = i + 1 < windows ? last : last + 1;
            measure_jitter(w, first - begin, own_end - begin, jitter_mm.data());
          }
          trim(w, first - begin, last - first + 1);
          store_keys(w);
          selected[i] = reduce_window(w, tolerance_mm, every_frame, worker.radius);
        },
        [&](std::size_t done) { tell(windows + done); });
  };
  select(false);
  if (std::any_of(selected.begin(), selected.end(), [](const WindowResult& r) { return r.over; })) {
    // It would take errors at rounding level: keep every frame, as floats.
    select(true);
  }

  // Join the windows: shared end keys once, rotation signs continuous across windows (a
  // window's keys are negated as a whole, which a viewer's slerp does not see); each window's
  // keys are dropped as soon as they are in.
  for (const WindowResult& r : selected) {
    result.max_error_mm = std::max(result.max_error_mm, r.error.max_error_mm);
    result.refinement_passes = std::max(result.refinement_passes, r.refinement_passes);
  }
  for (std::size_t s = 0; s < segments; ++s) {
    KeySelection& out = result.segments[s];
    out.rotation_shorts = t.shorts[s] != 0;
    std::size_t rotations = 0, translations = 0;
    for (std::size_t i = 0; i < windows; ++i) {
      const CompactKeys& part = selected[i].segments[s];
      if (!part.rotation_frames.empty()) rotations += part.rotation_frames.size() - (i > 0);
      if (!part.translation_frames.empty())
        translations += part.translation_frames.size() - (i > 0);
    }
    if (t.held[2 * s]) {
      out.rotation_frames = {0};
      out.rotations = {t.held_rotation[s]};
    } else {
      out.rotation_frames.reserve(rotations);
      out.rotations.reserve(rotations);
    }
    if (t.held[2 * s + 1]) {
      out.translation_frames = {0};
      out.translations_mm = {t.held_translation[s]};
    } else {
      out.translation_frames.reserve(translations);
      out.translations_mm.reserve(translations);
    }
  }
  for (std::size_t i = 0; i < windows; ++i) {
    const std::uint32_t first = std::uint32_t(window_frames(i, n).first);
    for (std::size_t s = 0; s < segments; ++s) {
      KeySelection& out = result.segments[s];
      const CompactKeys& part = selected[i].segments[s];
      const std::size_t skip = i > 0 ? 1 : 0;
      if (!part.rotation_frames.empty()) {
        const double sign =
            i > 0 && out.rotations.back().coeffs().dot(part.rotation(0).coeffs()) < 0 ? -1.0 : 1.0;
        for (std::size_t j = skip; j < part.rotation_frames.size(); ++j) {
          out.rotation_frames.push_back(first + part.rotation_frames[j]);
          out.rotations.push_back(Eigen::Quaterniond(sign * part.rotation(j).coeffs()));
        }
      }
      for (std::size_t j = skip; j < part.translation_frames.size(); ++j) {
        out.translation_frames.push_back(first + part.translation_frames[j]);
        out.translations_mm.push_back(part.translation_mm(j));
      }
    }
    selected[i] = WindowResult{};
  }
  for (const KeySelection& out : result.segments)
    result.keys_after += out.rotation_frames.size() + out.translation_frames.size();
  if (!jitter_mm.empty()) {
    std::nth_element(jitter_mm.begin(), jitter_mm.begin() + std::ptrdiff_t(n / 2), jitter_mm.end());
    result.jitter_mm = jitter_mm[n / 2];
  }
  tell(steps);
  return result;
}

KeyReduction reduce_keys(const PoseTrack& track, const HandRig& rig,
                         std::span<const Eigen::Vector3d> pivots_mm, double tolerance_mm,
                         std::span<const TriangleMesh> meshes,
                         const std::function<void(std::size_t, std::size_t)>& progress,
                         unsigned threads) {
  assert(track.segment_count == rig.segments.size());
  return reduce_keys(stream_of(track), rig, pivots_mm, tolerance_mm, meshes, progress, threads);
}

ReductionError evaluate_reduction(const PoseTrack& track, const HandRig& rig,
                                  std::span<const Eigen::Vector3d> pivots_mm,
                                  std::span<const KeySelection> selection,
                                  std::span<const TriangleMesh> meshes) {
  assert(selection.size() == rig.segments.size());
  assert(track.segment_count == rig.segments.size());
  const std::size_t n = track.frame_count();
  Take t = make_take(track.name, track.fps, n, rig, pivots_mm, meshes);
  if (n == 0) return {};
  // The whole take as one window: a selection need not have keys at window ends.
  Window w = make_window(t, track.motions, 0);
  FrameValues frame0(t.segments);
  convert_frame(t, track.motions.data(), 0, frame0);
  std::vector<double> radius;
  decide_storage(t, measure(w, frame0, radius), frame0, 0.0, true);
  store_keys(w);
  // Channels without values: the frames' own (floats), or the rest value when at rest.
  for (std::size_t ch = 0; ch < 2 * t.segments; ++ch) t.held[ch] = t.at_rest[ch];
  w.given = selection;
  return evaluate(w, to_keys(selection));
}

}  // namespace glovebake
