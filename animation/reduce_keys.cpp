#include "animation/reduce_keys.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <functional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/errors.h"

namespace glovebake {
namespace {

constexpr double kUnitQuaternionTolerance = 1e-6;  // as the exporter
constexpr double kConstantMm = 1e-6;               // the exporter's 1e-9 m
constexpr double kConstantQuaternion = 1e-9;
// First-pass budget of one channel: this share of the tolerance over sqrt(channels on the
// longest chain through it). Errors of different channels rarely add up in full, so this is
// optimistic; the verification passes insert keys where it was too optimistic.
constexpr double kInitialShare = 2.0;
// Storing a unit quaternion as normalised shorts moves each component by at most 0.5 / 32767,
// the quaternion by at most 1 / 32767 and so the rotation by at most twice that angle.
constexpr double kShortAngle = 2.0 / 32767.0 * 1.001;
// Short rotation keys are used where their rounding costs at most this share of the tolerance.
constexpr double kShortShare = 0.05;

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
      inv_sin_ = 1.0 / std::sin(theta_);
    }
  }
  Eigen::Quaterniond operator()(double u) const {
    Eigen::Vector4d c;
    if (linear_) {
      c = ((1.0 - u) * a_ + u * b_).normalized();
    } else {
      c = (std::sin((1.0 - u) * theta_) * inv_sin_) * a_ + (std::sin(u * theta_) * inv_sin_) * b_;
    }
    return Eigen::Quaterniond(c[3], c[0], c[1], c[2]);  // coeffs are x y z w
  }

 private:
  Eigen::Vector4d a_ = Eigen::Vector4d(0, 0, 0, 1), b_ = Eigen::Vector4d(0, 0, 0, 1);
  double theta_ = 0.0, inv_sin_ = 0.0;
  bool linear_ = true;
};

// Chord length of the rotation between two unit quaternions per unit radius: 2 sin(θ/2).
double chord(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const double d = a.dot(b);
  return 2.0 * std::sqrt(std::max(0.0, 1.0 - d * d));
}

// Everything per take that the selection and its check need, rig frame, mm.
struct Context {
  std::size_t frames = 0;
  std::size_t segments = 0;
  std::vector<int> parent;
  std::vector<Eigen::Quaterniond> world_rotation;  // [s * frames + k], from the track
  std::vector<Eigen::Vector3d> world_translation;  // M_s(k).translation_mm
  std::vector<Eigen::Quaterniond> local_rotation;  // [s * frames + k], hemisphere-continuous
  std::vector<Eigen::Vector3d> local_translation;
  // Points per segment: x (pose 0) in [point_begin[s], point_begin[s + 1]), z = x − pivot_s.
  std::vector<std::size_t> point_begin;
  std::vector<Eigen::Vector3d> x;
  std::vector<Eigen::Vector3d> z;
  std::vector<Eigen::Vector3d> pivot;  // per segment
  // How keys are stored: per segment, rotations as normalised shorts (else floats); per
  // channel (2 s rotation, 2 s + 1 translation), constant at the rest value (no channel).
  std::vector<char> shorts;
  std::vector<char> at_rest;
  std::vector<Eigen::Vector3d> rest_translation;  // per segment: pivot − parent pivot
  // Key values given by a selection (evaluate_reduction), else the frames' own, as stored.
  std::span<const KeySelection> given;
  // Frame k's time as the file stores it, float(k / fps): a viewer interpolates between keys
  // at these times, so the reduction's check does too (the exact ratio (k − a) / (b − a)
  // differs from it by float rounding, up to 0.1 % of a frame's motion late in a long take).
  std::vector<double> time_s;
  double weight(std::size_t a, std::size_t b, std::size_t k) const {
    return (time_s[k] - time_s[a]) / (time_s[b] - time_s[a]);
  }
  // When > 0, keys take the mean of their frame and this many neighbours on each side (fewer at
  // the ends) instead of the frame's own value: measure_jitter_mm.
  std::size_t key_mean_radius = 0;

  Eigen::Quaterniond mean_rotation(std::size_t s, std::size_t k) const {
    const std::size_t r = std::min({key_mean_radius, k, frames - 1 - k});
    Eigen::Vector4d q = Eigen::Vector4d::Zero();
    for (std::size_t j = k - r; j <= k + r; ++j)
      q += local_rotation[s * frames + j].coeffs();  // continuous
    return Eigen::Quaterniond(q.normalized());
  }
  Eigen::Vector3d mean_translation(std::size_t s, std::size_t k) const {
    const std::size_t r = std::min({key_mean_radius, k, frames - 1 - k});
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    for (std::size_t j = k - r; j <= k + r; ++j) t += local_translation[s * frames + j];
    return t / double(2 * r + 1);
  }

  // The value the key of frame k (key index i) of segment s holds, as a viewer decodes it.
  Eigen::Quaterniond key_rotation_at(std::size_t s, std::size_t i, std::size_t k) const {
    if (!given.empty() && !given[s].rotations.empty()) return given[s].rotations[i].normalized();
    if (at_rest[2 * s]) return Eigen::Quaterniond::Identity();
    if (key_mean_radius > 0) return key_rotation(mean_rotation(s, k), shorts[s]).normalized();
    return key_rotation(local_rotation[s * frames + k], shorts[s]).normalized();
  }
  Eigen::Vector3d key_translation_at(std::size_t s, std::size_t i, std::size_t k) const {
    if (!given.empty() && !given[s].translations_mm.empty()) return given[s].translations_mm[i];
    if (at_rest[2 * s + 1]) return rest_translation[s];
    if (key_mean_radius > 0) return key_translation_mm(mean_translation(s, k));
    return key_translation_mm(local_translation[s * frames + k]);
  }
};

Context make_context(const PoseTrack& track, const HandRig& rig,
                     std::span<const Eigen::Vector3d> pivots_mm,
                     std::span<const TriangleMesh> meshes) {
  Context c;
  c.segments = rig.segments.size();
  c.frames = track.frame_count();
  c.time_s.resize(c.frames);
  for (std::size_t k = 0; k < c.frames; ++k) {
    c.time_s[k] = track.fps > 0 ? double(static_cast<float>(double(k) / track.fps)) : double(k);
  }
  assert(track.segment_count == c.segments);
  assert(pivots_mm.size() == c.segments);
  assert(meshes.empty() || meshes.size() == c.segments);
  const std::size_t n = c.frames;
  for (const Segment& segment : rig.segments) c.parent.push_back(segment.parent);
  c.pivot.assign(pivots_mm.begin(), pivots_mm.end());

  c.point_begin.push_back(0);
  for (std::size_t s = 0; s < c.segments; ++s) {
    assert(pivots_mm[s].allFinite());
    for (int m : rig.segments[s].markers) {
      const Eigen::Vector3d& p = rig.reference_mm[std::size_t(m)];
      if (p.allFinite()) c.x.push_back(p);
    }
    if (!meshes.empty() && !meshes[s].positions_mm.empty()) {
      Eigen::AlignedBox3d box;
      for (const Eigen::Vector3f& v : meshes[s].positions_mm) box.extend(v.cast<double>());
      for (int corner = 0; corner < 8; ++corner) {
        c.x.push_back(box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)));
      }
    }
    while (c.z.size() < c.x.size()) c.z.push_back(c.x[c.z.size()] - pivots_mm[s]);
    c.point_begin.push_back(c.x.size());
  }

  c.shorts.assign(c.segments, 0);
  c.at_rest.assign(2 * c.segments, 0);
  for (std::size_t s = 0; s < c.segments; ++s) {
    const int p = c.parent[s];
    c.rest_translation.push_back(p >= 0 ? Eigen::Vector3d(c.pivot[s] - c.pivot[std::size_t(p)])
                                        : c.pivot[s]);
  }
  c.world_rotation.resize(c.segments * n);
  c.world_translation.resize(c.segments * n);
  c.local_rotation.resize(c.segments * n);
  c.local_translation.resize(c.segments * n);
  std::vector<Eigen::Vector3d> origin(c.segments);  // o_s = W_s · 0 = R_s pivot_s + t_s
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t s = 0; s < c.segments; ++s) {
      const RigidMotion& m = track.at(k, s);
      if (!m.rotation.coeffs().allFinite() || !m.translation_mm.allFinite()) {
        throw InputError(track.name, "frame " + std::to_string(k),
                         "segment '" + rig.segments[s].name + "': motion is not finite");
      }
      if (std::abs(m.rotation.norm() - 1.0) > kUnitQuaternionTolerance) {
        throw InputError(
            track.name, "frame " + std::to_string(k),
            "segment '" + rig.segments[s].name + "': rotation is not a unit quaternion");
      }
      const Eigen::Quaterniond r = m.rotation.normalized();
      const std::size_t i = s * n + k;
      c.world_rotation[i] = r;
      c.world_translation[i] = m.translation_mm;
      origin[s] = r * pivots_mm[s] + m.translation_mm;
      Eigen::Quaterniond local_r = r;
      Eigen::Vector3d local_t = origin[s];
      if (const int p = c.parent[s]; p >= 0) {
        const Eigen::Quaterniond& rp = c.world_rotation[std::size_t(p) * n + k];
        local_r = (rp.conjugate() * r).normalized();
        local_t = rp.conjugate() * (origin[s] - origin[std::size_t(p)]);
      }
      if (k > 0 && c.local_rotation[i - 1].dot(local_r) < 0) local_r.coeffs() = -local_r.coeffs();
      c.local_rotation[i] = local_r;
      c.local_translation[i] = local_t;
    }
  }
  return c;
}

// Channel c: segment c / 2, rotation when c is even, translation when odd.
// keys[c]: ascending kept frames; one key = hold that value.
using Keys = std::vector<std::vector<std::uint32_t>>;

// Walks the frames of a range in order, giving each channel's interpolated value.
class Interpolator {
 public:
  Interpolator(const Context& c, const Keys& keys)
      : c_(c), keys_(keys), index_(keys.size()), slerp_(keys.size()) {}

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
    const std::size_t i = index_[2 * s];
    if (k <= a || a == b) return c_.key_rotation_at(s, i, a);
    if (k >= b) return c_.key_rotation_at(s, i + 1, b);
    return slerp_[2 * s](c_.weight(a, b, k));
  }
  Eigen::Vector3d translation(std::size_t s, std::size_t k) const {
    const auto [a, b] = interval(2 * s + 1);
    const std::size_t i = index_[2 * s + 1];
    if (k <= a || a == b) return c_.key_translation_at(s, i, a);
    if (k >= b) return c_.key_translation_at(s, i + 1, b);
    const double u = c_.weight(a, b, k);
    const Eigen::Vector3d ta = c_.key_translation_at(s, i, a);
    return ta + u * (c_.key_translation_at(s, i + 1, b) - ta);
  }

 private:
  void update(std::size_t ch) {
    if (ch % 2 != 0) return;
    const auto [a, b] = interval(ch);
    if (a != b) {
      const std::size_t s = ch / 2;
      slerp_[ch] =
          Slerp(c_.key_rotation_at(s, index_[ch], a), c_.key_rotation_at(s, index_[ch] + 1, b));
    }
  }

  const Context& c_;
  const Keys& keys_;
  std::vector<std::size_t> index_;
  std::vector<Slerp> slerp_;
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

// Composes frame k root to leaf from the interpolated locals; fills frame.error_mm.
void compose(const Context& c, const Interpolator& interp, std::size_t k, Frame& frame) {
  for (std::size_t s = 0; s < c.segments; ++s) {
    const Eigen::Quaterniond q = interp.rotation(s, k);
    const Eigen::Vector3d l = interp.translation(s, k);
    frame.local_rotation[s] = q;
    frame.local_translation[s] = l;
    if (const int p = c.parent[s]; p >= 0) {
      const Eigen::Quaterniond& rp = frame.world_rotation[std::size_t(p)];
      frame.world_rotation[s] = rp * q;
      frame.world_origin[s] = rp * l + frame.world_origin[std::size_t(p)];
    } else {
      frame.world_rotation[s] = q;
      frame.world_origin[s] = l;
    }
    const Eigen::Matrix3d reduced = frame.world_rotation[s].toRotationMatrix();
    const Eigen::Matrix3d full = c.world_rotation[s * c.frames + k].toRotationMatrix();
    const Eigen::Vector3d& t = c.world_translation[s * c.frames + k];
    double worst = 0.0;
    for (std::size_t i = c.point_begin[s]; i < c.point_begin[s + 1]; ++i) {
      const Eigen::Vector3d d = (reduced * c.z[i] + frame.world_origin[s]) - (full * c.x[i] + t);
      worst = std::max(worst, d.squaredNorm());
    }
    frame.error_mm[s] = std::sqrt(worst);
  }
}

ReductionError evaluate(const Context& c, const Keys& keys) {
  ReductionError result;
  if (c.frames == 0) return result;
  Interpolator interp(c, keys);
  Frame frame(c.segments);
  interp.seek(0);
  for (std::size_t k = 0; k < c.frames; ++k) {
    interp.advance(k);
    compose(c, interp, k, frame);
    for (std::size_t s = 0; s < c.segments; ++s) {
      if (frame.error_mm[s] > result.max_error_mm) result = {frame.error_mm[s], k, s};
    }
  }
  return result;
}

Keys to_keys(std::span<const KeySelection> selection) {
  Keys keys;
  for (const KeySelection& s : selection) {
    assert(!s.rotation_frames.empty() && !s.translation_frames.empty());
    keys.push_back(s.rotation_frames);
    keys.push_back(s.translation_frames);
  }
  return keys;
}

// The reduction's state: per channel a flag per frame (kept or not) and the sorted keys.
class Reducer {
 public:
  Reducer(const Context& c, double tolerance_mm)
      : c_(c), tolerance_mm_(tolerance_mm), flags_(2 * c.segments), keys_(2 * c.segments) {
    const std::size_t n = c.frames;
    chain_.resize(c.segments);
    for (std::size_t s = 0; s < c.segments; ++s) {
      if (const int p = c.parent[s]; p >= 0) chain_[s] = chain_[std::size_t(p)];
      chain_[s].push_back(s);
    }
    // Channel weights: the rotation error of node i moves a point p of its subtree by at most
    // 2 sin(θ/2) |p − o_i| (o_i the node's origin), its translation error by |Δl| — and the
    // composed error is at most the sum of these along the chain (the other factors of the
    // composition are isometries). radius_[i][k] = max over subtree points of |p(k) − o_i(k)|.
    radius_.assign(c.segments * n, 0.0);
    has_points_.assign(c.segments, 0);
    std::vector<Eigen::Vector3d> origin(c.segments);
    for (std::size_t k = 0; k < n; ++k) {
      for (std::size_t s = 0; s < c.segments; ++s) {
        origin[s] = c.world_rotation[s * n + k] * c.pivot[s] + c.world_translation[s * n + k];
      }
      for (std::size_t s = 0; s < c.segments; ++s) {
        const Eigen::Matrix3d r = c.world_rotation[s * n + k].toRotationMatrix();
        const Eigen::Vector3d& t = c.world_translation[s * n + k];
        for (std::size_t i = c.point_begin[s]; i < c.point_begin[s + 1]; ++i) {
          const Eigen::Vector3d p = r * c.x[i] + t;
          for (std::size_t a : chain_[s]) {
            double& radius = radius_[a * n + k];
            radius = std::max(radius, (p - origin[a]).norm());
          }
        }
      }
    }
    std::vector<std::size_t> height(c.segments, 1), depth(c.segments, 1);
    for (std::size_t s = c.segments; s-- > 0;) {
      if (c.point_begin[s] < c.point_begin[s + 1]) {
        for (std::size_t a : chain_[s]) has_points_[a] = 1;
      }
      if (const int p = c.parent[s]; p >= 0)
        height[std::size_t(p)] = std::max(height[std::size_t(p)], height[s] + 1);
    }
    for (std::size_t s = 0; s < c.segments; ++s) depth[s] = chain_[s].size();
    budget_.resize(2 * c.segments);
    for (std::size_t s = 0; s < c.segments; ++s) {
      const double channels = 2.0 * double(depth[s] + height[s] - 1);
      budget_[2 * s] = budget_[2 * s + 1] = tolerance_mm * kInitialShare / std::sqrt(channels);
    }
  }

  // Channel ch's error at frame k under the interpolation of interval [a, b] (a == b: hold).
  double error(std::size_t ch, std::size_t a, std::size_t b, std::size_t k,
               const Slerp& slerp) const {
    const std::size_t s = ch / 2, n = c_.frames;
    if (ch % 2 == 0) {
      const Eigen::Quaterniond q = a == b || k == a ? c_.key_rotation_at(s, 0, a)
                                   : k == b         ? c_.key_rotation_at(s, 0, b)
                                                    : slerp(c_.weight(a, b, k));
      return chord(q, c_.local_rotation[s * n + k]) * radius_[s * n + k];
    }
    if (!has_points_[s]) return 0.0;
    const Eigen::Vector3d* t = c_.local_translation.data() + s * n;
    const Eigen::Vector3d ta = c_.key_translation_at(s, 0, a);
    const Eigen::Vector3d v =
        a == b ? ta : ta + c_.weight(a, b, k) * (c_.key_translation_at(s, 0, b) - ta);
    return (v - t[k]).norm();
  }

  // Max error of channel ch over (a, b) (a == b: over every frame, holding a) and where.
  std::pair<double, std::size_t> worst(std::size_t ch, std::size_t a, std::size_t b) const {
    const std::size_t s = ch / 2, n = c_.frames;
    Slerp slerp;
    if (ch % 2 == 0 && a != b)
      slerp = Slerp(c_.key_rotation_at(s, 0, a), c_.key_rotation_at(s, 0, b));
    const std::size_t first = a == b ? 0 : a + 1, last = a == b ? n : b;
    double max_error = 0.0;
    std::size_t at = first;
    for (std::size_t k = first; k < last; ++k) {
      const double e = error(ch, a, b, k, slerp);
      if (e > max_error) max_error = e, at = k;
    }
    return {max_error, at};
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
          ch % 2 == 0 && c_.key_rotation_at(s, 0, lo).dot(c_.key_rotation_at(s, 0, hi)) <= 0;
      if (max_error <= budget && !far_apart) continue;
      if (max_error == 0.0) at = lo + (hi - lo) / 2;
      flags_[ch][at] = 1;
      added = true;
      stack.push_back({lo, at});
      stack.push_back({at, hi});
    }
    return added;
  }

  void select_channel(std::size_t ch) {
    const std::size_t n = c_.frames;
    flags_[ch].assign(n, 0);
    flags_[ch][0] = 1;
    if (n > 1 && worst(ch, 0, 0).first > budget_[ch]) {
      flags_[ch][n - 1] = 1;
      split(ch, 0, n - 1, budget_[ch]);
    }
    rebuild(ch);
  }

  void keep_all(std::size_t ch, bool constant) {
    flags_[ch].assign(c_.frames, constant ? 0 : 1);
    flags_[ch][0] = 1;
    rebuild(ch);
  }

  void rebuild(std::size_t ch) {
    keys_[ch].clear();
    for (std::size_t k = 0; k < c_.frames; ++k) {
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
    Interpolator interp(c_, keys_);
    Frame frame(c_.segments);
    const std::size_t n = c_.frames;
    for (const auto& [first, last] : ranges) {
      interp.seek(first);
      for (std::size_t k = first; k <= last; ++k) {
        interp.advance(k);
        compose(c_, interp, k, frame);
        for (std::size_t s = 0; s < c_.segments; ++s) {
          if (frame.error_mm[s] <= tolerance_mm_) continue;
          // Blame the channel on the chain with the largest bound term at this frame.
          double max_term = -1.0;
          std::size_t blamed = 0;
          for (std::size_t a : chain_[s]) {
            const double rotation_term =
                chord(frame.local_rotation[a], c_.local_rotation[a * n + k]) * radius_[a * n + k];
            const double translation_term =
                (frame.local_translation[a] - c_.local_translation[a * n + k]).norm();
            if (rotation_term > max_term) max_term = rotation_term, blamed = 2 * a;
            if (translation_term > max_term) max_term = translation_term, blamed = 2 * a + 1;
          }
          const auto [a, b] = interp.interval(blamed);
          blames.push_back({blamed, a, b});
        }
      }
    }
    std::sort(blames.begin(), blames.end());
    blames.erase(std::unique(blames.begin(), blames.end()), blames.end());

    std::vector<std::pair<std::size_t, std::size_t>> changed;
    std::vector<char> touched(keys_.size(), 0);
    for (const Blame& blame : blames) {
      const std::size_t ch = blame.channel;
      std::size_t a = blame.a, b = blame.b;
      // Halve the channel's worst error over the interval (at least one key is added: the
      // blamed channel is off at the failing frame, or the composed error could not exceed
      // the tolerance).
      const double max_error = worst(ch, a, b).first;
      bool added = false;
      if (a == b) {  // a held channel starts to move
        a = 0, b = n - 1;
        added = flags_[ch][b] == 0;
        flags_[ch][a] = flags_[ch][b] = 1;
      }
      added = split(ch, a, b, 0.5 * max_error) || added;
      if (!added) continue;  // only at rounding level; the final check catches it
      touched[ch] = 1;
      changed.push_back({a, b});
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
  double max_radius(std::size_t s) const {
    return *std::max_element(radius_.begin() + std::ptrdiff_t(s * c_.frames),
                             radius_.begin() + std::ptrdiff_t((s + 1) * c_.frames));
  }

 private:
  const Context& c_;
  double tolerance_mm_;
  std::vector<std::vector<std::size_t>> chain_;  // root .. s
  std::vector<double> radius_;                   // [s * frames + k]
  std::vector<char> has_points_;                 // the subtree of s has points
  std::vector<double> budget_;                   // per channel, mm
  std::vector<std::vector<char>> flags_;         // per channel, per frame
  Keys keys_;
};

bool constant_channel(const Context& c, std::size_t ch) {
  const std::size_t s = ch / 2, n = c.frames;
  for (std::size_t k = 1; k < n; ++k) {
    if (ch % 2 == 0) {
      const Eigen::Vector4d d =
          c.local_rotation[s * n + k].coeffs() - c.local_rotation[s * n].coeffs();
      if (d.lpNorm<Eigen::Infinity>() > kConstantQuaternion) return false;
    } else if ((c.local_translation[s * n + k] - c.local_translation[s * n])
                   .lpNorm<Eigen::Infinity>() > kConstantMm) {
      return false;
    }
  }
  return true;
}

// Constant channels at their rest value are written as no channel (the exporter omits them):
// their key is the rest value itself.
void mark_at_rest(Context& c) {
  for (std::size_t s = 0; s < c.segments; ++s) {
    const Eigen::Vector4d q = c.local_rotation[s * c.frames].coeffs();
    c.at_rest[2 * s] = constant_channel(c, 2 * s) &&
                       std::min((q - Eigen::Vector4d(0, 0, 0, 1)).lpNorm<Eigen::Infinity>(),
                                (q + Eigen::Vector4d(0, 0, 0, 1)).lpNorm<Eigen::Infinity>()) <=
                           kConstantQuaternion;
    c.at_rest[2 * s + 1] =
        constant_channel(c, 2 * s + 1) &&
        (c.local_translation[s * c.frames] - c.rest_translation[s]).lpNorm<Eigen::Infinity>() <=
            kConstantMm;
  }
}

// The take's jitter: keys at every frame holding the mean of the frame and its two neighbours
// on each side (fewer at the ends), composed as a viewer would; per frame the largest distance
// of any checked point from the full animation; the median over frames. A tolerance below it
// has to follow the frame-to-frame noise, so few keys can go.
double measure_jitter_mm(Context& c) {
  const std::size_t n = c.frames;
  c.key_mean_radius = 2;
  std::vector<std::uint32_t> all(n);
  for (std::size_t k = 0; k < n; ++k) all[k] = static_cast<std::uint32_t>(k);
  const Keys every(2 * c.segments, all);
  Interpolator interp(c, every);
  Frame frame(c.segments);
  std::vector<double> worst(n);
  interp.seek(0);
  for (std::size_t k = 0; k < n; ++k) {
    interp.advance(k);
    compose(c, interp, k, frame);
    worst[k] = *std::max_element(frame.error_mm.begin(), frame.error_mm.end());
  }
  c.key_mean_radius = 0;
  std::nth_element(worst.begin(), worst.begin() + std::ptrdiff_t(n / 2), worst.end());
  return worst[n / 2];
}

KeySelection to_selection(const Context& c, const Keys& keys, std::size_t s) {
  KeySelection out;
  out.rotation_frames = keys[2 * s];
  out.translation_frames = keys[2 * s + 1];
  out.rotation_shorts = c.shorts[s] != 0;
  for (std::uint32_t k : out.rotation_frames) {
    out.rotations.push_back(
        c.at_rest[2 * s] ? Eigen::Quaterniond::Identity()
                         : key_rotation(c.local_rotation[s * c.frames + k], out.rotation_shorts));
  }
  for (std::uint32_t k : out.translation_frames)
    out.translations_mm.push_back(c.key_translation_at(s, 0, k));
  return out;
}

}  // namespace

constexpr double kTargetMargin = 1e-4;

KeyReduction reduce_keys(const PoseTrack& track, const HandRig& rig,
                         std::span<const Eigen::Vector3d> pivots_mm, double tolerance_mm,
                         std::span<const TriangleMesh> meshes,
                         const std::function<void(std::size_t, std::size_t)>& progress) {
  assert(tolerance_mm <= 0 || tolerance_mm >= 1e-6);
  Context c = make_context(track, rig, pivots_mm, meshes);
  KeyReduction result;
  result.segments.resize(c.segments);
  if (c.frames == 0) return result;
  mark_at_rest(c);
  const std::size_t channels = 2 * c.segments;
  for (std::size_t ch = 0; ch < channels; ++ch)
    result.keys_before += constant_channel(c, ch) ? 1 : c.frames;

  if (tolerance_mm > 0) result.jitter_mm = measure_jitter_mm(c);
  // The selection aims a little inside the tolerance: its incremental checks and the final one
  // from scratch below can differ at rounding level (~1e-6 mm), and a result just over the
  // tolerance would fall back to every frame.
  Reducer reducer(c, tolerance_mm * (1.0 - kTargetMargin));
  // Rotation keys as normalised shorts where their rounding is small against the tolerance
  // (it is part of every error computed below, so the bound includes it).
  for (std::size_t s = 0; s < c.segments; ++s) {
    c.shorts[s] =
        tolerance_mm > 0 && kShortAngle * reducer.max_radius(s) <= kShortShare * tolerance_mm;
  }
  const std::size_t steps = channels + 2;  // the channels, the composed check, the final one
  const auto tell = [&](std::size_t done) {
    if (progress) progress(done, steps);
  };
  if (tolerance_mm <= 0) {
    for (std::size_t ch = 0; ch < channels; ++ch) reducer.keep_all(ch, constant_channel(c, ch));
  } else {
    for (std::size_t ch = 0; ch < channels; ++ch) {
      tell(ch);
      reducer.select_channel(ch);
    }
    tell(channels);
    std::vector<std::pair<std::size_t, std::size_t>> ranges{{0, c.frames - 1}};
    while (!ranges.empty()) {
      ranges = reducer.verify(ranges);
      if (!ranges.empty()) ++result.refinement_passes;
    }
  }
  tell(channels + 1);
  // The guarantee: a check from scratch over every frame of the keys as they will be stored,
  // independent of the bookkeeping above. Should it ever fail (it would take errors at
  // rounding level), keep every frame, as floats.
  const auto check = [&] {
    for (std::size_t s = 0; s < c.segments; ++s)
      result.segments[s] = to_selection(c, reducer.keys(), s);
    c.given = result.segments;  // (not a copy of the context: it holds the whole track, twice)
    const double max_error_mm = evaluate(c, reducer.keys()).max_error_mm;
    c.given = {};
    return max_error_mm;
  };
  result.max_error_mm = check();
  if (tolerance_mm > 0 && result.max_error_mm > tolerance_mm) {
    std::fill(c.shorts.begin(), c.shorts.end(), 0);
    for (std::size_t ch = 0; ch < channels; ++ch) reducer.keep_all(ch, constant_channel(c, ch));
    result.max_error_mm = check();
  }
  for (std::size_t s = 0; s < c.segments; ++s) {
    result.keys_after += reducer.keys()[2 * s].size() + reducer.keys()[2 * s + 1].size();
  }
  tell(steps);
  return result;
}

ReductionError evaluate_reduction(const PoseTrack& track, const HandRig& rig,
                                  std::span<const Eigen::Vector3d> pivots_mm,
                                  std::span<const KeySelection> selection,
                                  std::span<const TriangleMesh> meshes) {
  assert(selection.size() == rig.segments.size());
  Context c = make_context(track, rig, pivots_mm, meshes);
  if (c.frames > 0) mark_at_rest(c);
  c.given = selection;
  return evaluate(c, to_keys(selection));
}

}  // namespace glovebake
