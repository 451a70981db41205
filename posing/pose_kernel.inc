// The body of pose_kernel.h's pose_block_* (included once by each of pose_kernel_{generic,avx2,
// avx512}.cpp, each compiled for its own -march, with GLOVEBAKE_KERNEL_BYTES its vector width).
// Everything here has internal linkage, and it calls builtins rather than the inline functions
// of <cmath> / <cstring>: an unoptimised build emits those out of line, and the linker could keep
// this TU's AVX-512 copy for every TU. The lanes are frames: GCC vector types of that width,
// written out rather than left to the auto-vectoriser, which unrolled the 16-frame loops and
// shuffled across components instead. The formulas are those of complete.cpp and pose.cpp's
// pose_frame, in the same order, so results agree up to rounding.

#include <cstddef>
#if defined(__AVX512F__) && GLOVEBAKE_KERNEL_BYTES == 64
#include <immintrin.h>
#define GLOVEBAKE_KERNEL_ESTIMATES 1
#endif

#include "posing/pose_kernel.h"

#ifndef GLOVEBAKE_KERNEL_BYTES
#error "define GLOVEBAKE_KERNEL_BYTES (vector width in bytes) before including pose_kernel.inc"
#endif

namespace {

using glovebake::pose_kernel::BlockMotion;
using glovebake::pose_kernel::kFrames;
using glovebake::pose_kernel::Kind;
using glovebake::pose_kernel::Lanes;
using glovebake::pose_kernel::Output;
using glovebake::pose_kernel::Plan;
using glovebake::pose_kernel::Segment;

typedef double V __attribute__((vector_size(GLOVEBAKE_KERNEL_BYTES)));
constexpr std::size_t kWidth = GLOVEBAKE_KERNEL_BYTES / sizeof(double);
static_assert(kFrames % kWidth == 0 && (kWidth == 2 || kWidth == 4 || kWidth == 8));

constexpr int kRow = 8;                    // SegmentModel::kRow
constexpr double kMinSquaredNorm = 1e-24;  // as complete.cpp
constexpr double kMaxSquaredNorm = 1e300;  // above: normalised after scaling, as complete.cpp

inline V load(const double* p) {
  V v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
inline void store(double* p, V v) { __builtin_memcpy(p, &v, sizeof v); }
inline V splat(double x) { return V{} + x; }
typedef long long Bits __attribute__((vector_size(GLOVEBAKE_KERNEL_BYTES)));
inline V magnitude(V x) {  // clears the sign bits: one instruction instead of compare and blend
  return reinterpret_cast<V>(reinterpret_cast<Bits>(x) & 0x7fffffffffffffffLL);
}
inline V smaller(V a, V b) { return a < b ? a : b; }

// 1/x and 1/√x for normal, finite x > 0. With AVX-512: the 14-bit hardware estimate and two
// Newton steps (each squares the relative error: 2⁻¹⁴ → 2⁻²⁸ → below double rounding), several
// times the throughput of a vector divide or square root (the zero-masking forms, all lanes on:
// GCC 12 warns about the plain ones' undefined source). Elsewhere: divide and square root.
inline V reciprocal(V x) {
#ifdef GLOVEBAKE_KERNEL_ESTIMATES
  V y = reinterpret_cast<V>(_mm512_maskz_rcp14_pd(0xFF, reinterpret_cast<__m512d>(x)));
  y += y * (1.0 - x * y);
  y += y * (1.0 - x * y);
  return y;
#else
  return 1.0 / x;
#endif
}
inline V reciprocal_square_root(V x) {
#ifdef GLOVEBAKE_KERNEL_ESTIMATES
  V y = reinterpret_cast<V>(_mm512_maskz_rsqrt14_pd(0xFF, reinterpret_cast<__m512d>(x)));
  y *= 1.5 - 0.5 * x * y * y;
  y *= 1.5 - 0.5 * x * y * y;
  return y;
#else
  V r;
  for (std::size_t i = 0; i < kWidth; ++i)
    r[i] = 1.0 / __builtin_sqrt(x[i]);  // one vector sqrt, divide
  return r;
#endif
}

inline V square_root(V x) {
  V r;
  for (std::size_t i = 0; i < kWidth; ++i) r[i] = __builtin_sqrt(x[i]);  // one vector sqrt
  return r;
}

// sin x and cos x for x ≥ 0: x = j π/2 + y with |y| ≤ π/4 (π/2 in three parts, the first two
// with 31 and 32 significant bits, so j · part is exact for j < 2²¹), then the Taylor series of
// sin y to y¹⁵ and cos y to y¹⁶ (the first omitted terms are below 5e-17 at π/4). Lanes with
// x > 1e6 (never a joint's half angle, but an extrapolated one might be) use the library.
constexpr double kPiOver2Part1 = 1.5707963267341256141662597656250;
constexpr double kPiOver2Part2 = 6.0771005063039659765862650237977e-11;
constexpr double kPiOver2Part3 = 2.0222662487959506949347086375410e-21;
constexpr double kTwoOverPi = 0.63661977236758134307553505349006;
constexpr double kLargeAngle = 1e6;

inline void sincos(V x, V& sin_x, V& cos_x) {
  const Bits j = __builtin_convertvector(x * kTwoOverPi + 0.5, Bits);  // round(x · 2/π), x ≥ 0
  const V jd = __builtin_convertvector(j, V);
  const V y = ((x - jd * kPiOver2Part1) - jd * kPiOver2Part2) - jd * kPiOver2Part3;
  const V z = y * y;
  // 1/n! (n = 3 .. 16), alternating signs, in Horner form.
  const V sin_y =
      y +
      y * z *
          (-1.0 / 6 +
           z * (1.0 / 120 +
                z * (-1.0 / 5040 + z * (1.0 / 362880 + z * (-1.0 / 39916800 +
                                                            z * (1.0 / 6227020800 +
                                                                 z * (-1.0 / 1307674368000.0)))))));
  const V cos_y =
      1.0 - 0.5 * z +
      z * z *
          (1.0 / 24 + z * (-1.0 / 720 +
                           z * (1.0 / 40320 +
                                z * (-1.0 / 3628800 +
                                     z * (1.0 / 479001600 + z * (-1.0 / 87178291200.0 +
                                                                 z * (1.0 / 20922789888000.0)))))));
  const Bits quadrant = j & 3;
  const Bits swap = (quadrant & 1) != 0;  // odd quadrants: sin x = ±cos y, cos x = ∓sin y
  const V s = swap ? cos_y : sin_y, c = swap ? sin_y : cos_y;
  sin_x = quadrant >= 2 ? -s : s;
  cos_x = (quadrant == 1) | (quadrant == 2) ? -c : c;
  for (std::size_t i = 0; i < kWidth; ++i) {
    if (!(x[i] <= kLargeAngle)) [[unlikely]] {
      sin_x[i] = __builtin_sin(x[i]);
      cos_x[i] = __builtin_cos(x[i]);
    }
  }
}

// The rotation by |r| about r / |r| (rotation_vector::exp_rotation): q = (w, x, y z).
inline void exp_rotation(const V* r, V* q) {
  const V n2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
  const V angle = square_root(n2);
  V s, c;
  sincos(0.5 * angle, s, c);
  const V k = s / angle;
  // Below 1e-12 rad: (1, r/2) normalised (first order).
  const auto small = angle < 1e-12;
  const V inv = 1.0 / square_root(1.0 + 0.25 * n2);
  q[0] = small ? inv : c;
  for (int i = 0; i < 3; ++i) q[1 + i] = small ? 0.5 * r[i] * inv : k * r[i];
}

// a ⊗ b (w x y z).
inline void multiply(const V* a, const V* b, V* out) {
  const V w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  const V x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  const V y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  const V z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
  out[0] = w, out[1] = x, out[2] = y, out[3] = z;
}

inline void splat_quaternion(const double* q, V* out) {
  for (int i = 0; i < 4; ++i) out[i] = splat(q[i]);
}

// Value and slope of Σ_{i<N} c[i] uⁱ per component (Horner, as fit_kinematic's polynomial).
template <int N>
inline void polynomial(const double (*c)[3], V u, V* value, V* slope) {
  for (int k = 0; k < 3; ++k) {
    value[k] = splat(c[N - 1][k]);
    slope[k] = V{};
  }
  for (int i = N - 2; i >= 0; --i) {
    for (int k = 0; k < 3; ++k) {
      slope[k] = slope[k] * u + value[k];
      value[k] = value[k] * u + c[i][k];
    }
  }
}

// The joint models' common part: u, the rotation-vector polynomial r(u) and slide s(u);
// outside [u_min, u_max] r goes on at turn_rate and s holds (Extrapolation::extend).
inline void joint_polynomials(const Segment& s, V phi, V* r, V* slide) {
  const V u = (phi - s.phi_centre) / s.phi_scale;
  V u_end = u < s.u_min ? splat(s.u_min) : u;
  u_end = s.u_max < u_end ? splat(s.u_max) : u_end;
  V dr[3], ds[3];
  polynomial<4>(s.rot, u_end, r, dr);
  polynomial<3>(s.slide, u_end, slide, ds);
  const V du = u - u_end;
  for (int k = 0; k < 3; ++k) r[k] += du * s.turn_rate[k];
}

// c = (q̂, (I − R(q̂)) centre + slide) from an unnormalised joint rotation q.
inline void joint_motion(const Segment& s, const V* q, const V* slide, V* c) {
  const V inv = reciprocal_square_root(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0; i < 4; ++i) c[i] = q[i] * inv;
  const double ox = s.centre[0], oy = s.centre[1], oz = s.centre[2];
  const V bw = c[0], bx = c[1], by = c[2], bz = c[3];
  const V sx = 2.0 * (by * oz - bz * oy), sy = 2.0 * (bz * ox - bx * oz),
          sz = 2.0 * (bx * oy - by * ox);
  c[4] = slide[0] - (bw * sx + (by * sz - bz * sy));  // centre − (centre + w s + u × s)
  c[5] = slide[1] - (bw * sy + (bz * sx - bx * sz));
  c[6] = slide[2] - (bw * sz + (bx * sy - by * sx));
}

// KinematicModel: q = exp(r(u)) q_mean, t = (I − R) centre + s(u) (complete_kinematic).
// The two joint models stay out of line: inlined into pose_block_impl they made the idw and
// linear paths 15–25 % slower (bench/complete_bench, PoseBlock avx512).
__attribute__((noinline)) void complete_kinematic(const Segment& s, V phi, V* c) {
  V r[3], slide[3], e[4], fixed[4], q[4];
  joint_polynomials(s, phi, r, slide);
  exp_rotation(r, e);
  splat_quaternion(s.q_fixed, fixed);
  multiply(e, fixed, q);
  joint_motion(s, q, slide, c);
}

// CoupledModel: the primary a(u) and the coupled sensors' b(v) (complete_coupled).
__attribute__((noinline)) void complete_coupled(const Segment& s, V phi,
                                                const double* const* columns, std::size_t f, V* c) {
  V a[3], slide[3], b[3] = {};
  joint_polynomials(s, phi, a, slide);
  for (int j = 0; j < s.inputs; ++j) {
    const V psi = load(columns[s.coupled_sensor[j]] + f);
    const V v = magnitude(psi) <= __DBL_MAX__ ? (psi - s.v_centre[j]) / s.v_scale[j]
                                              : V{};  // NaN, ±inf → 0
    for (int k = 0; k < 3; ++k) {
      b[k] += v * s.axis_rot[j][k];
      slide[k] += v * s.coupled_slide[j][k];
    }
  }
  V ea[4], eb[4], fixed[4], half[4], q[4];
  exp_rotation(a, ea);
  exp_rotation(b, eb);
  splat_quaternion(s.q_fixed, fixed);
  if (s.outer) {
    multiply(eb, fixed, half);
    multiply(half, ea, q);
  } else {
    multiply(ea, fixed, half);
    multiply(half, eb, q);
  }
  joint_motion(s, q, slide, c);
}

// Completed components c (q.w q.x q.y q.z t.x t.y t.z) of one vector of frames.
inline void complete_linear(const Segment& s, V phi, V* c) {
  for (int i = 0; i < 7; ++i) c[i] = s.slope[i] * phi + s.intercept[i];
}

// Eq. 9 as Σ_k (count_k / d_k^p) [v_k, 1] with p = 1 or 2, normalised by the last component:
// the per-example counts are folded into the rows (Segment::weighted_rows), so each example
// costs one reciprocal and eight multiply-adds per vector of frames. Lanes whose nearest
// distance is zero (an exact hit: that example, the mean of its ties) or outside
// [1e-150, 1e150] (where 1/d² could overflow or every weight underflow) are done again frame
// by frame, exactly as complete.cpp does them.
void complete_idw_frame(const Segment& s, double phi, bool squared, double* c) {
  double d_min = __builtin_inf();
  for (std::size_t k = 0; k < s.k_count; ++k)
    d_min = __builtin_fmin(d_min, __builtin_fabs(phi - s.phi[k]));
  std::size_t hit = 0;
  while (hit < s.k_count && s.phi[hit] != phi) ++hit;
  if (hit < s.k_count) {
    for (int i = 0; i < 7; ++i) c[i] = s.rows[hit * kRow + i];
    return;
  }
  double sum = 0.0;
  for (int i = 0; i < 7; ++i) c[i] = 0.0;
  for (std::size_t k = 0; k < s.k_count; ++k) {
    const double r = d_min / __builtin_fabs(phi - s.phi[k]);
    const double w = s.count[k] * (squared ? r * r : r);
    sum += w;
    for (int i = 0; i < 7; ++i) c[i] += w * s.rows[k * kRow + i];
  }
  for (int i = 4; i < 7; ++i) c[i] /= sum;
}

template <bool kSquared>
inline void complete_idw(const Segment& s, V phi, const double* phi_lanes, V* c) {
  V acc[kRow] = {};
  V d_min = splat(__builtin_inf());
  for (std::size_t k = 0; k < s.k_count; ++k) {
    const double* row = s.weighted_rows + k * kRow;
    const V d = magnitude(phi - s.phi[k]);
    d_min = smaller(d_min, d);
    V w = reciprocal(d);
    if constexpr (kSquared) w *= w;
    for (int i = 0; i < kRow; ++i) acc[i] += w * row[i];
  }
  const V inv_sum = reciprocal(acc[7]);  // also for q: keeps |q|² far from underflow
  for (int i = 0; i < 7; ++i) c[i] = acc[i] * inv_sum;
  for (std::size_t f = 0; f < kWidth; ++f) {
    if (d_min[f] >= 1e-150 && d_min[f] <= 1e150) [[likely]]
      continue;
    double lane[7];
    complete_idw_frame(s, phi_lanes[f], kSquared, lane);
    for (int i = 0; i < 7; ++i) c[i][f] = lane[i];
  }
}

// One frame's q (re-computed from `q` as completed), as complete.cpp's from_components.
void normalise_frame(const double* fallback_q, double* q) {
  double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  if (!(n2 > kMinSquaredNorm)) {
    for (int i = 0; i < 4; ++i) q[i] = fallback_q[i];
    return;
  }
  if (n2 > kMaxSquaredNorm) {  // far outside the examples: scale first, |q|² would overflow
    const double m = __builtin_fmax(__builtin_fmax(__builtin_fabs(q[0]), __builtin_fabs(q[1])),
                                    __builtin_fmax(__builtin_fabs(q[2]), __builtin_fabs(q[3])));
    for (int i = 0; i < 4; ++i) q[i] /= m;
    n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  }
  const double inv = 1.0 / __builtin_sqrt(n2);
  for (int i = 0; i < 4; ++i) q[i] *= inv;
}

// q /= |q|; a q of (numerically) zero length becomes the examples' mean rotation, one whose
// squared length overflows is scaled first (normalise_frame).
inline void normalise(const Segment& s, V* c) {
  const V n2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2] + c[3] * c[3];
  double rare[kWidth][4];
  bool any_rare = false;
  for (std::size_t f = 0; f < kWidth; ++f) {
    if (n2[f] > kMinSquaredNorm && n2[f] <= kMaxSquaredNorm) [[likely]]
      continue;
    any_rare = true;
    for (int i = 0; i < 4; ++i) rare[f][i] = c[i][f];
    normalise_frame(s.fallback_q, rare[f]);
  }
  const V inv = reciprocal_square_root(n2);
  for (int i = 0; i < 4; ++i) c[i] *= inv;
  if (!any_rare) [[likely]]
    return;
  for (std::size_t f = 0; f < kWidth; ++f) {
    if (n2[f] > kMinSquaredNorm && n2[f] <= kMaxSquaredNorm) continue;
    for (int i = 0; i < 4; ++i) c[i][f] = rare[f][i];
  }
}

// world = parent ∘ (x ↦ q(x − O) + t + O) = (R_p q, R_p (t + O − q O) + t_p) for the frames
// [f, f + kWidth). Rotation of a vector by unit (w, u): v + w s + u × s with s = 2 u × v.
inline void compose(const BlockMotion& parent, const V* c, const double* origin, std::size_t f,
                    BlockMotion& out) {
  const double ox = origin[0], oy = origin[1], oz = origin[2];
  const V bw = c[0], bx = c[1], by = c[2], bz = c[3];
  V sx = 2.0 * (by * oz - bz * oy), sy = 2.0 * (bz * ox - bx * oz), sz = 2.0 * (bx * oy - by * ox);
  const V qox = ox + bw * sx + (by * sz - bz * sy);
  const V qoy = oy + bw * sy + (bz * sx - bx * sz);
  const V qoz = oz + bw * sz + (bx * sy - by * sx);
  const V vx = c[4] + ox - qox, vy = c[5] + oy - qoy, vz = c[6] + oz - qoz;
  const V aw = load(parent.q[0] + f), ax = load(parent.q[1] + f), ay = load(parent.q[2] + f),
          az = load(parent.q[3] + f);
  sx = 2.0 * (ay * vz - az * vy);
  sy = 2.0 * (az * vx - ax * vz);
  sz = 2.0 * (ax * vy - ay * vx);
  store(out.t[0] + f, vx + aw * sx + (ay * sz - az * sy) + load(parent.t[0] + f));
  store(out.t[1] + f, vy + aw * sy + (az * sx - ax * sz) + load(parent.t[1] + f));
  store(out.t[2] + f, vz + aw * sz + (ax * sy - ay * sx) + load(parent.t[2] + f));
  store(out.q[0] + f, aw * bw - ax * bx - ay * by - az * bz);
  store(out.q[1] + f, aw * bx + ax * bw + ay * bz - az * by);
  store(out.q[2] + f, aw * by - ax * bz + ay * bw + az * bx);
  store(out.q[3] + f, aw * bz + ax * by - ay * bx + az * bw);
}

// Two-source lane permutation (indices < kWidth: a, else b).
template <int... kIndex>
inline V shuffle(V a, V b) {
#if defined(__clang__)
  return __builtin_shufflevector(a, b, kIndex...);
#else
  return __builtin_shuffle(a, b, Bits{kIndex...});
#endif
}

// The 8 rows (x y z w tx ty tz 0) of kWidth frames transposed into 8 doubles per frame:
// out[i · 8 / kWidth + j] holds frame i's values j · kWidth ... (j + 1) · kWidth − 1.
inline void transpose_rows(const V* r, V* out) {
  if constexpr (kWidth == 8) {
    V a[4], b[4], c[4], d[4];
    for (int p = 0; p < 4; ++p) {
      a[p] = shuffle<0, 8, 2, 10, 4, 12, 6, 14>(r[2 * p], r[2 * p + 1]);  // frames 0 2 4 6
      b[p] = shuffle<1, 9, 3, 11, 5, 13, 7, 15>(r[2 * p], r[2 * p + 1]);  // frames 1 3 5 7
    }
    for (int h = 0; h < 2; ++h) {  // h: rows 0-3, rows 4-7
      c[2 * h] = shuffle<0, 1, 8, 9, 4, 5, 12, 13>(a[2 * h], a[2 * h + 1]);        // frames 0 4
      c[2 * h + 1] = shuffle<2, 3, 10, 11, 6, 7, 14, 15>(a[2 * h], a[2 * h + 1]);  // frames 2 6
      d[2 * h] = shuffle<0, 1, 8, 9, 4, 5, 12, 13>(b[2 * h], b[2 * h + 1]);        // frames 1 5
      d[2 * h + 1] = shuffle<2, 3, 10, 11, 6, 7, 14, 15>(b[2 * h], b[2 * h + 1]);  // frames 3 7
    }
    out[0] = shuffle<0, 1, 2, 3, 8, 9, 10, 11>(c[0], c[2]);
    out[4] = shuffle<4, 5, 6, 7, 12, 13, 14, 15>(c[0], c[2]);
    out[2] = shuffle<0, 1, 2, 3, 8, 9, 10, 11>(c[1], c[3]);
    out[6] = shuffle<4, 5, 6, 7, 12, 13, 14, 15>(c[1], c[3]);
    out[1] = shuffle<0, 1, 2, 3, 8, 9, 10, 11>(d[0], d[2]);
    out[5] = shuffle<4, 5, 6, 7, 12, 13, 14, 15>(d[0], d[2]);
    out[3] = shuffle<0, 1, 2, 3, 8, 9, 10, 11>(d[1], d[3]);
    out[7] = shuffle<4, 5, 6, 7, 12, 13, 14, 15>(d[1], d[3]);
  } else if constexpr (kWidth == 4) {
    for (int h = 0; h < 2; ++h) {  // 4 × 4 blocks: rows 0-3, rows 4-7
      const V* q = r + 4 * h;
      const V a01 = shuffle<0, 4, 2, 6>(q[0], q[1]), b01 = shuffle<1, 5, 3, 7>(q[0], q[1]);
      const V a23 = shuffle<0, 4, 2, 6>(q[2], q[3]), b23 = shuffle<1, 5, 3, 7>(q[2], q[3]);
      out[0 * 2 + h] = shuffle<0, 1, 4, 5>(a01, a23);
      out[1 * 2 + h] = shuffle<0, 1, 4, 5>(b01, b23);
      out[2 * 2 + h] = shuffle<2, 3, 6, 7>(a01, a23);
      out[3 * 2 + h] = shuffle<2, 3, 6, 7>(b01, b23);
    }
  } else {
    for (int p = 0; p < 4; ++p) {
      out[0 * 4 + p] = shuffle<0, 2>(r[2 * p], r[2 * p + 1]);
      out[1 * 4 + p] = shuffle<1, 3>(r[2 * p], r[2 * p + 1]);
    }
  }
}

inline void write_rows(const BlockMotion& m, std::size_t f, std::size_t segment, const Output& o) {
  const V rows[8] = {load(m.q[1] + f), load(m.q[2] + f), load(m.q[3] + f), load(m.q[0] + f),
                     load(m.t[0] + f), load(m.t[1] + f), load(m.t[2] + f), V{}};
  V frames[8];
  transpose_rows(rows, frames);
  constexpr std::size_t kPerFrame = 8 / kWidth;
  for (std::size_t i = 0; i < kWidth && f + i < o.out_frames; ++i) {
    double* at = o.out + (f + i) * o.out_frame_stride + 8 * segment;
    for (std::size_t j = 0; j < kPerFrame; ++j) store(at + j * kWidth, frames[i * kPerFrame + j]);
  }
}

// A linear segment's completion and composition in one: with q = aφ + b, the rotated origin is
// a quadratic in φ over |q|² (Segment::p, n2), which saves rotating O by q̂ each frame.
// Returns false (nothing written) if a lane's q has (numerically) zero length or a length whose
// square overflows: the general path (normalise) then handles it.
inline bool compose_linear(const Segment& s, V phi, const BlockMotion& parent, std::size_t f,
                           BlockMotion& out) {
  const V n2 = (s.n2[0] * phi + s.n2[1]) * phi + s.n2[2];
  for (std::size_t i = 0; i < kWidth; ++i) {
    if (!(n2[i] > kMinSquaredNorm && n2[i] <= kMaxSquaredNorm)) [[unlikely]]
      return false;
  }
  const V inv = reciprocal_square_root(n2), inv2 = inv * inv;
  const V bw = (s.slope[0] * phi + s.intercept[0]) * inv,
          bx = (s.slope[1] * phi + s.intercept[1]) * inv,
          by = (s.slope[2] * phi + s.intercept[2]) * inv,
          bz = (s.slope[3] * phi + s.intercept[3]) * inv;
  V v[3];  // t + O − q̂ O q̂*
  for (int i = 0; i < 3; ++i) {
    const V rotated_origin = (s.p[i][0] * phi + s.p[i][1]) * phi + s.p[i][2];
    v[i] = (s.slope[4 + i] * phi + (s.intercept[4 + i] + s.origin[i])) - rotated_origin * inv2;
  }
  const V vx = v[0], vy = v[1], vz = v[2];
  const V aw = load(parent.q[0] + f), ax = load(parent.q[1] + f), ay = load(parent.q[2] + f),
          az = load(parent.q[3] + f);
  const V sx = 2.0 * (ay * vz - az * vy), sy = 2.0 * (az * vx - ax * vz),
          sz = 2.0 * (ax * vy - ay * vx);
  store(out.t[0] + f, vx + aw * sx + (ay * sz - az * sy) + load(parent.t[0] + f));
  store(out.t[1] + f, vy + aw * sy + (az * sx - ax * sz) + load(parent.t[1] + f));
  store(out.t[2] + f, vz + aw * sz + (ax * sy - ay * sx) + load(parent.t[2] + f));
  store(out.q[0] + f, aw * bw - ax * bx - ay * by - az * bz);
  store(out.q[1] + f, aw * bx + ax * bw + ay * bz - az * by);
  store(out.q[2] + f, aw * by - ax * bz + ay * bw + az * bx);
  store(out.q[3] + f, aw * bz + ax * by - ay * bx + az * bw);
  return true;
}

void pose_block_impl(const Plan& plan, const double* const* columns, BlockMotion* world,
                     const Output& output) {
  Lanes scalar[7];  // Kind::scalar segments: the caller's completion of the whole block
  for (std::size_t n = 0; n < plan.segment_count; ++n) {
    const Segment& s = plan.segments[n];
    if (s.kind == Kind::root) continue;
    if (s.kind == Kind::scalar) plan.scalar(plan.context, n, columns, scalar);
    const double* phi_lanes = columns[s.sensor];
    for (std::size_t f = 0; f < kFrames; f += kWidth) {
      const V phi = load(phi_lanes + f);
      if (s.kind == Kind::linear && compose_linear(s, phi, world[s.parent], f, world[n])) {
        if (output.out) write_rows(world[n], f, n, output);
        continue;
      }
      V c[7] = {};
      switch (s.kind) {
        case Kind::linear:
          complete_linear(s, phi, c);
          normalise(s, c);
          break;
        case Kind::idw1:
          complete_idw<false>(s, phi, phi_lanes + f, c);
          normalise(s, c);
          break;
        case Kind::idw2:
          complete_idw<true>(s, phi, phi_lanes + f, c);
          normalise(s, c);
          break;
        case Kind::kinematic:
          complete_kinematic(s, phi, c);
          break;
        case Kind::coupled:
          complete_coupled(s, phi, columns, f, c);
          break;
        case Kind::scalar:
          for (int i = 0; i < 7; ++i) c[i] = load(scalar[i] + f);
          break;
        case Kind::root:
          __builtin_unreachable();  // skipped above
      }
      compose(world[s.parent], c, s.origin, f, world[n]);
      if (output.out) write_rows(world[n], f, n, output);
    }
  }
  if (!output.out) return;
  for (std::size_t n = 0; n < plan.segment_count; ++n) {  // the roots, as given
    if (plan.segments[n].kind != Kind::root) continue;
    for (std::size_t f = 0; f < kFrames; f += kWidth) write_rows(world[n], f, n, output);
  }
}

// sincos for the tests (pose_kernel.h).
void sincos_impl(const double* x, double* sin_x, double* cos_x, std::size_t n) {
  for (std::size_t i = 0; i < n; i += kWidth) {
    double lanes[kWidth] = {};
    for (std::size_t k = 0; k < kWidth && i + k < n; ++k) lanes[k] = x[i + k];
    V s, c;
    sincos(load(lanes), s, c);
    for (std::size_t k = 0; k < kWidth && i + k < n; ++k) sin_x[i + k] = s[k], cos_x[i + k] = c[k];
  }
}

}  // namespace
