#pragma once
// Completion of the posture examples on each segment's driving sensor (paper sec. 4.2,
// eq. 8-10): the relative motion (q_sn, t_sn) of segment n for a glove value φ_s.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "core/hand.h"
#include "posing/example_transforms.h"

namespace glovebake {

/// The paper's methods (Table 1):
///   idw1   method 1a: weighted mean, w_k ∝ 1/|φ_s − φ_k|      (eq. 8, 9)
///   idw2   method 1b: weighted mean, w_k ∝ 1/(φ_s − φ_k)²     (eq. 8, 9)
///   linear method 2:  least-squares regression line per component on φ (eq. 10)
/// The weights of eq. 9 are normalised to sum 1. q is re-normalised after combining (the
/// components are combined as a 4-vector, so the hemisphere rule must hold: see
/// align_hemisphere); t is not.
enum class CompletionMethod { idw1, idw2, linear };

std::string_view method_name(CompletionMethod method);                     // "idw1", ...
std::optional<CompletionMethod> parse_completion_method(std::string_view text);

/// Relative motion of a segment about its origin O_n (mm):  x ↦ q·(x − O_n) + t_mm + O_n.
struct LocalMotion {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t_mm = Eigen::Vector3d::Zero();
};

/// Per-segment data precomputed at calibration so completing a frame does no allocation and no
/// search beyond one pass over the examples.
struct SegmentModel {
  static constexpr int kRow = 8;  // row layout: q.w q.x q.y q.z t.x t.y t.z 1

  CompletionMethod method = CompletionMethod::linear;
  int parent = -1;  // HandRig::segments index; -1 for the root
  int sensor = -1;  // driving sensor; -1: always the identity (root)
  Eigen::Vector3d origin_mm = Eigen::Vector3d::Zero();

  static constexpr int kChunk = 4;  // idw tables are padded to a multiple of this (SIMD)

  // idw tables: the distinct example φ ascending; examples with exactly equal φ are merged
  // into one row holding their mean, with `count` = how many (that keeps eq. 9 exact, since
  // equal φ get equal weights, and makes an exact hit on a tie return the mean of the ties).
  // Padding rows after the first `distinct` have φ = +∞ and count 0, so their weight is 0.
  int distinct = 0;          // K', the number of distinct example φ
  std::vector<double> phi;   // size K' rounded up to kChunk
  std::vector<double> count; // same size
  std::vector<double> rows;  // [k * kRow + c]; the trailing 1 makes Σ w fall out of the sum

  // linear: component c (row order, c < 7) = slope[c] · φ + intercept[c]. All examples at one φ
  // (or a single example) give slope 0 and the mean.
  std::array<double, 7> slope{};
  std::array<double, 7> intercept{};

  // Used only if a combined q has (numerically) zero length, which needs a linear
  // extrapolation through the origin of R⁴; the examples' mean rotation.
  Eigen::Quaterniond fallback_q = Eigen::Quaterniond::Identity();
};

/// All segments (HandRig::segments order: parents precede children).
struct CompletionModel {
  CompletionMethod method = CompletionMethod::linear;
  std::size_t sensor_count = 0;  // length of the glove vector φ
  std::vector<SegmentModel> segments;
};

/// Builds a segment's model from its table; the table's quaternions are re-aligned to one
/// hemisphere (align_hemisphere), so their signs do not matter, and used as given otherwise
/// (example_transforms gives unit ones). Precondition: a non-root table is not empty and its
/// φ are finite.
SegmentModel build_segment_model(const SegmentExamples& table, int parent, CompletionMethod method);

/// One model per rig segment. Precondition: tables.size() == rig.segments.size().
CompletionModel build_completion_model(const HandRig& rig, std::span<const SegmentExamples> tables,
                                       CompletionMethod method);

/// Completed relative motion of one segment at glove value phi (of its driving sensor). idw:
/// an exact hit returns that example (the mean of ties); far outside the example range the
/// weights even out. linear extrapolates. No allocation.
LocalMotion complete_segment(const SegmentModel& model, double phi);

/// Completed relative motion of every segment for glove vector phi (size sensor_count) into
/// local (size segments). No allocation. phi must be finite (a NaN gives NaN motions).
void complete(const CompletionModel& model, std::span<const double> phi,
              std::span<LocalMotion> local);

}  // namespace glovebake
