#pragma once
// The vectorised inner loop of pose_take / TakePoser (posing/pose.h): completes and poses a block
// of frames in structure-of-arrays form. Compiled three times (pose_kernel_{generic,avx2,avx512}
// .cpp, the same source with different -march) and picked at run time by the CPU, so a Debian
// build for baseline x86-64 still runs at the machine's vector width.
//
// Only plain data crosses this interface (no Eigen, no inline functions of other headers): an
// inline function compiled with AVX-512 in one translation unit must never be what the linker
// keeps for the baseline one.

#include <cstddef>

#include "posing/block_motion.h"

namespace glovebake::pose_kernel {

inline constexpr std::size_t kFrames = kPoseBlockFrames;  // frames per block (lanes)
using Lanes = double[kFrames];

enum class Kind : int { root, linear, idw1, idw2, kinematic, coupled, scalar };

struct Segment {
  Kind kind = Kind::root;
  int parent = -1;
  int sensor = -1;
  double origin[3] = {0, 0, 0};
  // linear: component c (q.w q.x q.y q.z t.x t.y t.z) = slope[c] · φ + intercept[c]
  double slope[7] = {};
  double intercept[7] = {};
  // linear, with q = aφ + b unnormalised: |q|² = n2[0] φ² + n2[1] φ + n2[2] and
  // q O q* = p[c][0] φ² + p[c][1] φ + p[c][2] (c = x y z), so q̂ O q̂* = (q O q*) / |q|².
  double n2[3] = {};
  double p[3][3] = {};
  // idw: k_count rows (the distinct example φ, ascending) of WeightedMeanModel::kRow values
  std::size_t k_count = 0;
  const double* phi = nullptr;
  const double* count = nullptr;
  const double* rows = nullptr;
  const double* weighted_rows = nullptr;  // count_k · rows (the trailing 1 becomes count_k)
  double fallback_q[4] = {1, 0, 0, 0};    // w x y z, for a combined q of zero length
  // kinematic and coupled (KinematicModel, CoupledModel; `extend` only): u = (φ − phi_centre) /
  // phi_scale; outside [u_min, u_max] the rotation goes on at turn_rate (mean_turn_rate) and
  // the slide holds its value at the range's end.
  double phi_centre = 0.0, phi_scale = 1.0, u_min = 0.0, u_max = 0.0;
  double rot[4][3] = {};     // rotation-vector polynomial (coupled: the primary a(u))
  double turn_rate[3] = {};  // radians per unit u beyond the range
  double slide[3][3] = {};   // slide polynomial, mm
  double centre[3] = {};     // mm
  double q_fixed[4] = {1, 0, 0,
                       0};  // w x y z: kinematic q_mean (q = exp(r) q_mean), coupled q_centre
  // coupled only: v_j = (ψ_j − v_centre[j]) / v_scale[j] on sensor coupled_sensor[j] (0 when ψ_j
  // is not finite), b = Σ_j axis_rot[j] v_j, q = exp(b) q_centre exp(a) (outer) or exp(a) q_centre
  // exp(b).
  int inputs = 0;
  int coupled_sensor[2] = {-1, -1};
  double v_centre[2] = {}, v_scale[2] = {1.0, 1.0};
  double axis_rot[2][3] = {};
  double coupled_slide[2][3] = {};
  bool outer = true;
};

using glovebake::BlockMotion;

/// Local components (q.w q.x q.y q.z t.x t.y t.z, q unit) of a Kind::scalar segment for one
/// block, by the caller's own completion (kinematic, coupled, clamped, ...).
using ScalarComplete = void (*)(const void* context, std::size_t segment,
                                const double* const* columns, Lanes* components);

struct Plan {
  const Segment* segments = nullptr;  // parents precede children; the root(s) first
  std::size_t segment_count = 0;
  ScalarComplete scalar = nullptr;
  const void* context = nullptr;
};

/// world[n] for every segment n of the plan. columns[s]: kFrames values of sensor s (only the
/// sensors the plan reads need be valid). Root segments' world entries are read, not written:
/// the caller fills them with the root motions first.
/// out (may be null): also writes frame f < out_frames, segment n as 8 doubles
/// (q.x q.y q.z q.w t.x t.y t.z 0, RigidMotion's layout) at out + f · out_frame_stride + 8 n.
struct Output {
  double* out = nullptr;
  std::size_t out_frame_stride = 0;  // doubles
  std::size_t out_frames = 0;
};
void pose_block_generic(const Plan& plan, const double* const* columns, BlockMotion* world,
                        const Output& output);
/// sin and cos of n values x ≥ 0 as the kernels compute them (for tests).
void sincos_generic(const double* x, double* sin, double* cos, std::size_t n);
void sincos_avx2(const double* x, double* sin, double* cos, std::size_t n);
void sincos_avx512(const double* x, double* sin, double* cos, std::size_t n);
void pose_block_avx2(const Plan& plan, const double* const* columns, BlockMotion* world,
                     const Output& output);
void pose_block_avx512(const Plan& plan, const double* const* columns, BlockMotion* world,
                       const Output& output);

}  // namespace glovebake::pose_kernel
