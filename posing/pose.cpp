#include "posing/pose.h"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <string>
#include <thread>

#include "core/errors.h"
#include "core/markers.h"
#include "posing/fit_coupled.h"
#include "posing/fit_kinematic.h"
#include "posing/pose_kernel.h"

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
  rotate(local.rotation, o, qo);
  const double offset[3] = {local.translation_mm.x() + o[0] - qo[0],
                            local.translation_mm.y() + o[1] - qo[1],
                            local.translation_mm.z() + o[2] - qo[2]};
  double moved[3];
  rotate(parent.rotation, offset, moved);
  const Eigen::Quaterniond& a = parent.rotation;
  const Eigen::Quaterniond& b = local.rotation;
  const Eigen::Quaterniond product(a.w() * b.w() - a.x() * b.x() - a.y() * b.y() - a.z() * b.z(),
                                   a.w() * b.x() + a.x() * b.w() + a.y() * b.z() - a.z() * b.y(),
                                   a.w() * b.y() - a.x() * b.z() + a.y() * b.w() + a.z() * b.x(),
                                   a.w() * b.z() + a.x() * b.y() - a.y() * b.x() + a.z() * b.w());
  out.translation_mm =
      Eigen::Vector3d(moved[0] + parent.translation_mm.x(), moved[1] + parent.translation_mm.y(),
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

using pose_kernel::BlockMotion;
using KernelFunction = void (*)(const pose_kernel::Plan&, const double* const*, BlockMotion*,
                                const pose_kernel::Output&);

// The kernel writes RigidMotions itself when they are the 8 doubles it assumes (Eigen's
// Quaterniond x y z w, the Vector3d, padding): the case with every Eigen configuration we know.
bool kernel_can_write_rigid_motions() {
  const RigidMotion m;
  const auto* base = reinterpret_cast<const char*>(&m);
  return sizeof(RigidMotion) == 8 * sizeof(double) &&
         reinterpret_cast<const char*>(m.rotation.coeffs().data()) == base &&
         reinterpret_cast<const char*>(m.translation_mm.data()) == base + 4 * sizeof(double);
}

struct Kernel {
  std::string_view name;
  KernelFunction run;
};

std::vector<Kernel> available_kernels() {  // widest first
  std::vector<Kernel> kernels;
#if GLOVEBAKE_X86_POSE_KERNELS
  __builtin_cpu_init();
  if (__builtin_cpu_supports("x86-64-v4"))
    kernels.push_back({"avx512", pose_kernel::pose_block_avx512});
  if (__builtin_cpu_supports("x86-64-v3"))
    kernels.push_back({"avx2", pose_kernel::pose_block_avx2});
#endif
  kernels.push_back({"generic", pose_kernel::pose_block_generic});
  return kernels;
}

const std::vector<Kernel>& kernels() {
  static const std::vector<Kernel> all = available_kernels();
  return all;
}

std::atomic<const Kernel*>& current_kernel() {
  static std::atomic<const Kernel*> current{&kernels().front()};
  return current;
}

const Kernel* find_kernel(std::string_view name) {
  for (const Kernel& k : kernels()) {
    if (k.name == name) return &k;
  }
  return nullptr;
}

void copy3(const Eigen::Vector3d& v, double* out) {
  for (int i = 0; i < 3; ++i) out[i] = v[i];
}

void copy_wxyz(const Eigen::Quaterniond& q, double* out) {
  out[0] = q.w(), out[1] = q.x(), out[2] = q.y(), out[3] = q.z();
}

// The joint fields both fitted joints (kinematic, coupled) have.
template <typename Joint>
void set_joint(const Joint& j, const Eigen::Quaterniond& q_fixed, pose_kernel::Segment& k) {
  static_assert(std::tuple_size_v<decltype(j.rot)> == 4 &&
                std::tuple_size_v<decltype(j.slide_mm)> == 3);
  k.phi_centre = j.phi_centre, k.phi_scale = j.phi_scale, k.u_min = j.u_min, k.u_max = j.u_max;
  for (int i = 0; i < 4; ++i) copy3(j.rot[std::size_t(i)], k.rot[i]);
  copy3(mean_turn_rate(j.rot, j.u_min, j.u_max), k.turn_rate);
  for (int i = 0; i < 3; ++i) copy3(j.slide_mm[std::size_t(i)], k.slide[i]);
  copy3(j.centre_mm, k.centre);
  copy_wxyz(q_fixed, k.q_fixed);
}

// pose_kernel::Segment::n2 and p from the linear model: q O q* is the quadratic form
// B(q, q) with B(x, y) = (x_w y_w − x_u·y_u) O + (x_u·O) y_u + (y_u·O) x_u + x_w (y_u × O) + y_w
// (x_u × O), so at q = aφ + b it is B(a,a) φ² + 2 B(a,b) φ + B(b,b).
void set_linear_quadratics(const LinearModel& m, const Eigen::Vector3d& o,
                           pose_kernel::Segment& k) {
  const Eigen::Vector4d a(m.slope[0], m.slope[1], m.slope[2], m.slope[3]);
  const Eigen::Vector4d b(m.intercept[0], m.intercept[1], m.intercept[2], m.intercept[3]);
  const auto form = [&](const Eigen::Vector4d& x, const Eigen::Vector4d& y) -> Eigen::Vector3d {
    const Eigen::Vector3d xu = x.tail<3>(), yu = y.tail<3>();
    return (x[0] * y[0] - xu.dot(yu)) * o + xu.dot(o) * yu + yu.dot(o) * xu + x[0] * yu.cross(o) +
           y[0] * xu.cross(o);
  };
  const Eigen::Vector3d p2 = form(a, a), p1 = 2.0 * form(a, b), p0 = form(b, b);
  for (int c = 0; c < 3; ++c) {
    k.p[c][0] = p2[c];
    k.p[c][1] = p1[c];
    k.p[c][2] = p0[c];
  }
  k.n2[0] = a.squaredNorm();
  k.n2[1] = 2.0 * a.dot(b);
  k.n2[2] = b.squaredNorm();
}

// The one translation of a segment's model into the kernel's plain form. Segments the vector
// kernels do not complete (`clamp`, Markley's average, the identity off the root) are
// Kind::scalar: complete_segment per frame. weighted_rows: storage for an idw table's
// count-weighted rows, which k points into.
pose_kernel::Segment kernel_segment(const SegmentModel& m, std::vector<double>& weighted_rows) {
  using pose_kernel::Kind;
  pose_kernel::Segment k;
  k.parent = m.parent;
  k.sensor = m.sensor;
  copy3(m.origin_mm, k.origin);
  struct Fill {
    const SegmentModel& m;
    pose_kernel::Segment& k;
    std::vector<double>& weighted;
    Kind operator()(std::monostate) const { return Kind::scalar; }
    Kind operator()(const LinearModel& line) const {
      for (int i = 0; i < 7; ++i) {
        k.slope[i] = line.slope[i];
        k.intercept[i] = line.intercept[i];
      }
      set_linear_quadratics(line, m.origin_mm, k);
      copy_wxyz(line.fallback_q, k.fallback_q);
      return Kind::linear;
    }
    Kind operator()(const WeightedMeanModel& table) const {
      k.k_count = std::size_t(table.distinct);  // the padding is for complete.cpp's SIMD
      k.phi = table.phi.data();
      k.count = table.count.data();
      k.rows = table.rows.data();
      weighted = table.rows;
      for (std::size_t row = 0; row < table.count.size(); ++row) {
        for (int i = 0; i < WeightedMeanModel::kRow; ++i)
          weighted[row * WeightedMeanModel::kRow + i] *= table.count[row];
      }
      k.weighted_rows = weighted.data();
      copy_wxyz(table.fallback_q, k.fallback_q);
      if (table.markley) return Kind::scalar;
      return table.power == 2 ? Kind::idw2 : Kind::idw1;
    }
    Kind operator()(const KinematicModel& joint) const {
      set_joint(joint, joint.q_mean, k);
      return Kind::kinematic;
    }
    Kind operator()(const CoupledModel& joint) const {
      static_assert(CoupledModel::kMaxInputs == 2);
      set_joint(joint, joint.q_centre, k);
      k.inputs = joint.inputs;
      k.outer = joint.outer;
      for (int i = 0; i < joint.inputs; ++i) {
        k.coupled_sensor[i] = joint.sensor[std::size_t(i)];
        k.v_centre[i] = joint.v_centre[std::size_t(i)];
        k.v_scale[i] = joint.v_scale[std::size_t(i)];
        copy3(joint.axis_rot[std::size_t(i)], k.axis_rot[i]);
        copy3(joint.coupled_slide_mm[std::size_t(i)], k.coupled_slide[i]);
      }
      return Kind::coupled;
    }
  };
  k.kind = std::visit(Fill{m, k, weighted_rows}, m.fit);
  if (m.parent < 0)
    k.kind = Kind::root;
  else if (m.extrapolation != Extrapolation::extend)
    k.kind = Kind::scalar;
  return k;
}

}  // namespace

std::string_view pose_kernel_name() { return current_kernel().load()->name; }

std::vector<std::string_view> pose_kernel_names() {
  std::vector<std::string_view> names;
  for (const Kernel& k : kernels()) names.push_back(k.name);
  return names;
}

bool use_pose_kernel(std::string_view name) {
  const Kernel* k = find_kernel(name);
  if (k) current_kernel().store(k);
  return k != nullptr;
}

struct TakePoser::State {
  static constexpr std::size_t kFrames = pose_kernel::kFrames;
  static_assert(kFrames == kBlockFrames);

  const HandRig& rig;
  const CompletionModel& model;
  KernelFunction kernel;
  std::vector<pose_kernel::Segment> segments;
  std::vector<std::vector<double>> weighted_rows;  // per segment, see pose_kernel::Segment
  pose_kernel::Plan plan;
  std::vector<char> driving;  // must be finite
  std::vector<char> read;     // driving or coupled (a NaN there poses the examples' centre)
  std::vector<const double*> columns;
  std::vector<double> tail;  // padded copy of the columns for the last, partial block
  std::vector<BlockMotion> world;

  State(const HandRig& r, const CompletionModel& m)
      : rig(r),
        model(m),
        kernel(current_kernel().load()->run),
        driving(m.sensor_count, 0),
        read(m.sensor_count, 0),
        columns(m.sensor_count, nullptr),
        tail(m.sensor_count * kFrames, 0.0),
        world(m.segments.size()) {
    for (const SegmentModel& s : m.segments) {
      segments.push_back(kernel_segment(s, weighted_rows.emplace_back()));
      if (s.sensor >= 0) driving[std::size_t(s.sensor)] = read[std::size_t(s.sensor)] = 1;
      if (const CoupledModel* coupled = s.coupled()) {
        for (int j = 0; j < coupled->inputs; ++j) read[std::size_t(coupled->sensor[j])] = 1;
      }
    }
    plan = {segments.data(), segments.size(), &State::complete_scalar, this};
  }

  // Checks and pads the block's columns, fills the roots; returns the block's frame count.
  std::size_t prepare(const GloveTake& take, std::size_t begin,
                      std::span<const RigidMotion> root_motions);

  // Kind::scalar segments: complete_segment frame by frame (q already unit).
  static void complete_scalar(const void* context, std::size_t n, const double* const* cols,
                              pose_kernel::Lanes* c) {
    const SegmentModel& m = static_cast<const State*>(context)->model.segments[n];
    const double* phi = cols[m.sensor];
    for (std::size_t f = 0; f < kFrames; ++f) {
      double psi[CoupledModel::kMaxInputs] = {NAN, NAN};
      if (const CoupledModel* coupled = m.coupled()) {
        for (int j = 0; j < coupled->inputs; ++j) psi[j] = cols[coupled->sensor[j]][f];
      }
      const LocalMotion local = complete_segment(m, phi[f], psi);
      c[0][f] = local.rotation.w();
      c[1][f] = local.rotation.x();
      c[2][f] = local.rotation.y();
      c[3][f] = local.rotation.z();
      for (int i = 0; i < 3; ++i) c[4 + i][f] = local.translation_mm[i];
    }
  }
};

TakePoser::TakePoser(const HandRig& rig, const CompletionModel& model)
    : state_(std::make_unique<State>(rig, model)) {
  assert(model.sensor_count == rig.sensors.size());
}

TakePoser::~TakePoser() = default;

namespace {

// Root motions into the block (lanes ≥ n repeat frame n − 1).
void fill_roots(const CompletionModel& model, std::span<const RigidMotion> root_motions,
                std::size_t begin, std::size_t n, std::vector<BlockMotion>& world) {
  for (std::size_t si = 0; si < model.segments.size(); ++si) {
    if (model.segments[si].parent >= 0) continue;
    BlockMotion& out = world[si];
    for (std::size_t f = 0; f < kPoseBlockFrames; ++f) {
      double q[4] = {1, 0, 0, 0}, t[3] = {0, 0, 0};
      if (!root_motions.empty()) {
        const RigidMotion& r = root_motions[begin + std::min(f, n - 1)];
        q[0] = r.rotation.w();
        q[1] = r.rotation.x();
        q[2] = r.rotation.y();
        q[3] = r.rotation.z();
        for (int i = 0; i < 3; ++i) t[i] = r.translation_mm[i];
      }
      for (int i = 0; i < 4; ++i) out.q[i][f] = q[i];
      for (int i = 0; i < 3; ++i) out.t[i][f] = t[i];
    }
  }
}

}  // namespace

std::size_t TakePoser::State::prepare(const GloveTake& take, std::size_t begin,
                                      std::span<const RigidMotion> root_motions) {
  const std::size_t frames = take.frame_count();
  assert(take.sensors == rig.sensors && begin < frames);
  assert(root_motions.empty() || root_motions.size() == frames);
  const std::size_t n = std::min(kFrames, frames - begin);
  for (std::size_t s = 0; s < model.sensor_count; ++s) {
    if (!read[s]) continue;
    const double* column = take.values.data() + s * frames + begin;
    // Driving values: finite and within ±kMaxGloveMagnitude; coupled ones may be NaN (the
    // examples' centre) but not beyond the bound either.
    bool valid = true;  // no early exit: the loop vectorises
    if (driving[s]) {
      for (std::size_t f = 0; f < n; ++f) valid &= std::fabs(column[f]) <= kMaxGloveMagnitude;
    } else {
      for (std::size_t f = 0; f < n; ++f) valid &= !(std::fabs(column[f]) > kMaxGloveMagnitude);
    }
    if (!valid) [[unlikely]] {
      std::size_t f = 0;
      while (std::fabs(column[f]) <= kMaxGloveMagnitude || (!driving[s] && std::isnan(column[f])))
        ++f;
      const std::string place = "frame " + std::to_string(begin + f);
      if (std::isnan(column[f])) {
        throw InputError(take.name, place,
                         "sensor " + rig.sensors[s] + " has no value (dropout); fill gaps first");
      }
      char value[32];
      std::snprintf(value, sizeof value, "%.6g", column[f]);
      throw InputError(take.name, place,
                       "sensor " + rig.sensors[s] + " = " + value + " " + kGloveValueTooLarge);
    }
    if (n < kFrames) {
      double* padded = tail.data() + s * kFrames;
      for (std::size_t f = 0; f < kFrames; ++f) padded[f] = column[std::min(f, n - 1)];
      column = padded;
    }
    columns[s] = column;
  }
  fill_roots(model, root_motions, begin, n, world);
  return n;
}

std::size_t TakePoser::pose(const GloveTake& take, std::size_t begin, std::span<RigidMotion> world,
                            std::span<const RigidMotion> root_motions) {
  State& st = *state_;
  const std::size_t n = st.prepare(take, begin, root_motions), segments = st.model.segments.size();
  assert(world.size() >= n * segments);
  static const bool direct = kernel_can_write_rigid_motions();
  if (direct) {
    const pose_kernel::Output output{reinterpret_cast<double*>(world.data()), 8 * segments, n};
    st.kernel(st.plan, st.columns.data(), st.world.data(), output);
    return n;
  }
  st.kernel(st.plan, st.columns.data(), st.world.data(), {});
  for (std::size_t f = 0; f < n; ++f) {
    RigidMotion* row = world.data() + f * segments;
    for (std::size_t si = 0; si < segments; ++si) {
      const BlockMotion& m = st.world[si];
      row[si].rotation = Eigen::Quaterniond(m.q[0][f], m.q[1][f], m.q[2][f], m.q[3][f]);
      row[si].translation_mm = Eigen::Vector3d(m.t[0][f], m.t[1][f], m.t[2][f]);
    }
  }
  return n;
}

std::size_t TakePoser::pose_block(const GloveTake& take, std::size_t begin,
                                  std::span<const RigidMotion> root_motions) {
  State& st = *state_;
  const std::size_t n = st.prepare(take, begin, root_motions);
  st.kernel(st.plan, st.columns.data(), st.world.data(), {});
  return n;
}

std::span<const BlockMotion> TakePoser::block() const { return state_->world; }

PoseTrack pose_take(const HandRig& rig, const CompletionModel& model, const GloveTake& take,
                    double fps, std::span<const RigidMotion> root_motions, unsigned threads) {
  assert(fps > 0.0 && threads >= 1);
  assert(take.sensors == rig.sensors && model.sensor_count == rig.sensors.size());
  assert(take.values.size() == take.sensor_count() * take.frame_count());
  PoseTrack track;
  track.name = take.name;
  track.fps = fps;
  track.segment_count = model.segments.size();
  track.motions.resize(take.frame_count() * model.segments.size());
  const std::size_t segments = model.segments.size(), block = TakePoser::kBlockFrames;
  const std::size_t blocks = (take.frame_count() + block - 1) / block;
  const std::size_t runs = std::clamp<std::size_t>(threads, 1, std::max<std::size_t>(blocks, 1));
  std::vector<std::exception_ptr> errors(runs);
  const auto pose_run = [&](std::size_t run) {
    try {
      TakePoser poser(rig, model);
      for (std::size_t b = blocks * run / runs; b < blocks * (run + 1) / runs; ++b) {
        poser.pose(take, b * block, std::span(track.motions).subspan(b * block * segments),
                   root_motions);
      }
    } catch (...) {
      errors[run] = std::current_exception();
    }
  };
  std::vector<std::thread> workers;
  for (std::size_t run = 1; run < runs; ++run) workers.emplace_back(pose_run, run);
  pose_run(0);
  for (std::thread& w : workers) w.join();
  for (const std::exception_ptr& e : errors) {  // runs are in frame order: the first bad frame
    if (e) std::rethrow_exception(e);
  }
  return track;
}

}  // namespace glovebake
