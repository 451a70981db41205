#pragma once
// Completion of the posture examples on each segment's driving sensor (paper sec. 4.2,
// eq. 8-10): the relative motion (q_sn, t_sn) of segment n for a glove value φ_s.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string_view>
#include <variant>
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
/// Beyond the paper (docs/method.md, "Beyond the paper"; posing/fit_kinematic.h):
///   kinematic  a fitted joint: rotation = smooth curve in the rotation vectors about the
///              examples' mean rotation (a fixed axis unless the data say otherwise), translation
///              = rotation about a fitted centre plus a polynomial slide; the variant (degrees,
///              one axis or free) is chosen per segment by leave-one-out error
///   automatic  ("auto") per segment, the best of linear and the kinematic variants by
///              leave-one-out error (posing/select_completion.h); idw1/idw2 are not candidates:
///              on the sample hand they lost on dense error and, when chosen, raised the max
///              error (docs/fidelity.md); also the coupled models (below), each taken only
///              when its leave-one-out error beats the best single-sensor one by a margin
///   coupled    a joint driven by its sensor plus one or two *coupled* sensors (the glove's
///              sensors that drive no segment: abductions, wrist abduction), a second rotation
///              axis per coupled sensor (posing/fit_coupled.h); sensors and variant chosen per
///              segment by leave-one-out error; segments without coupled candidates fall back
///              to kinematic
///   markley1, markley2  the weights of idw1 / idw2, but the rotation is the weighted Markley
///              average (the principal eigenvector of Σ w_k q_k q_kᵀ; Markley et al. 2007)
///              instead of the normalised component sum: blind to the signs of the examples'
///              quaternions (q and −q are the same rotation), so it needs no hemisphere rule;
///              about one axis it is the circular mean of the angles. Translation as idw.
enum class CompletionMethod {
  idw1,
  idw2,
  linear,
  kinematic,
  automatic,
  coupled,
  markley1,
  markley2
};

/// What completion does with a glove value outside the range of the examples' φ (per segment,
/// the used examples): `extend` lets each method continue as it does (linear its line, idw
/// evens its weights out; the fitted joints, kinematic and coupled, keep turning about their
/// fitted centre at the joint's mean rate over the examples' range, the chord of the fitted
/// curve, while the slide stays where the range's end left it: a straight continuation that a
/// cubic's end tangent, fitted to noisy examples, cannot throw off — on 210 simulated hands this
/// cut the worst dense error from 1.94x to 1.23x the paper's, docs/fidelity.md); `clamp` holds
/// φ at the nearest end of the range, so the pose stops at the last example's.
enum class Extrapolation { extend, clamp };
std::string_view extrapolation_name(Extrapolation e);  // "extend", "clamp"
std::optional<Extrapolation> parse_extrapolation(std::string_view text);

/// Fitted joint of the kinematic method, u = (φ − phi_centre) / phi_scale:
///   q(φ) = exp(r(u)) ⊗ q_mean,  r(u) = Σ_i rot[i] uⁱ (rotation vector, radians, i < 4);
///   t(φ) = (I − R(φ)) centre_mm + Σ_i slide_mm[i] uⁱ  (i < 3).
/// For a hinge through C the rot[i] are parallel to its axis and centre_mm = C − O_n.
/// Outside [u_min, u_max] (the examples' range) see Extrapolation.
struct KinematicModel {
  double phi_centre = 0.0, phi_scale = 1.0;
  double u_min = 0.0, u_max = 0.0;
  Eigen::Quaterniond q_mean = Eigen::Quaterniond::Identity();
  std::array<Eigen::Vector3d, 4> rot{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                     Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  Eigen::Vector3d centre_mm = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 3> slide_mm{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                          Eigen::Vector3d::Zero()};
  int variant = -1;  // index into kinematic_variants() that was fitted
};

/// Fitted joint of the coupled method (posing/fit_coupled.h). u = (φ − phi_centre) / phi_scale
/// on the driving sensor, v_j = (ψ_j − v_centre[j]) / v_scale[j] on coupled sensor j < inputs:
///   a(u) = Σ_{1≤i<4} rot[i] uⁱ    (primary rotation vector, radians; rot[0] = 0)
///   b(v) = Σ_j axis_rot[j] v_j     (second axis, radians)
///   q = exp(b) ⊗ q_centre ⊗ exp(a)  (outer: the coupled DOF turns the primary's axis with it)
///   q = exp(a) ⊗ q_centre ⊗ exp(b)  (inner)
///   t = (I − R) centre_mm + Σ_i slide_mm[i] uⁱ + Σ_j coupled_slide_mm[j] v_j.
/// Exact for two hinges through one centre at angles polynomial in u and linear in v.
/// Outside the examples' range: u as KinematicModel; v is linear anyway, so `extend` continues
/// it and `clamp` holds it at the range's end. A non-finite coupled value is taken at its
/// examples' centre (v = 0): a missing abduction reading poses the mean abduction.
struct CoupledModel {
  static constexpr int kMaxInputs = 2;
  double phi_centre = 0.0, phi_scale = 1.0;
  double u_min = 0.0, u_max = 0.0;
  int inputs = 0;                              // coupled sensors used, 1..kMaxInputs
  std::array<int, kMaxInputs> sensor{-1, -1};  // HandRig::sensors index of each
  std::array<int, kMaxInputs> slot{-1, -1};    // index into ExampleTransform::coupled_phi
  std::array<double, kMaxInputs> v_centre{}, v_scale{1.0, 1.0}, v_min{}, v_max{};
  bool outer = true;
  Eigen::Quaterniond q_centre = Eigen::Quaterniond::Identity();  // the motion at u = v = 0
  std::array<Eigen::Vector3d, 4> rot{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                     Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, kMaxInputs> axis_rot{Eigen::Vector3d::Zero(),
                                                   Eigen::Vector3d::Zero()};
  Eigen::Vector3d centre_mm = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 3> slide_mm{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                          Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, kMaxInputs> coupled_slide_mm{Eigen::Vector3d::Zero(),
                                                           Eigen::Vector3d::Zero()};
  int variant = -1;  // index into coupled_variants()
};

std::string_view method_name(CompletionMethod method);  // "idw1", ...
/// The methods that choose a model per segment by leave-one-out error (kinematic, coupled,
/// auto): a model file keeps each segment's choice, so reading it refits that one model instead
/// of repeating the selection (most of a second on the sample hand, on every predict and bake).
bool selects_per_segment(CompletionMethod method);
std::optional<CompletionMethod> parse_completion_method(std::string_view text);

/// A segment's motion relative to its parent, about its origin O_n (the paper's eq. 5, mm, in
/// the parent's reference frame): x ↦ rotation·(x − O_n) + translation_mm + O_n. As a plain
/// motion: RigidMotion::about(rotation, translation_mm, O_n).
using LocalMotion = RigidMotion;

/// idw1, idw2 (eq. 8, 9), markley1, markley2: the examples as a table sorted by φ. Examples
/// with exactly equal φ are merged into one row holding their mean, with `count` = how many
/// (that keeps eq. 9 exact, since equal φ get equal weights, and makes an exact hit on a tie
/// return the mean of the ties). Padding rows after the first `distinct` have φ = +∞ and
/// count 0, so their weight is 0.
struct WeightedMeanModel {
  static constexpr int kRow = 8;    // row layout: q.w q.x q.y q.z t.x t.y t.z 1
  static constexpr int kChunk = 4;  // the tables are padded to a multiple of this (SIMD)
  int power = 1;                    // w_k ∝ 1/|φ − φ_k|^power (1 or 2)
  bool markley = false;             // the rotation by Markley's average, not the component sum
  int distinct = 0;                 // K', the number of distinct example φ
  std::vector<double> phi;          // size K' rounded up to kChunk
  std::vector<double> count;        // same size
  std::vector<double> rows;         // [k * kRow + c]; the trailing 1 makes Σ w fall out of the sum
  // For a combined q of (numerically) zero length: the examples' mean rotation.
  Eigen::Quaterniond fallback_q = Eigen::Quaterniond::Identity();
};

/// linear (eq. 10): component c (q.w q.x q.y q.z t.x t.y t.z) = slope[c] · φ + intercept[c].
/// All examples at one φ (or a single example) give slope 0 and the mean.
struct LinearModel {
  std::array<double, 7> slope{};
  std::array<double, 7> intercept{};
  // For a q of (numerically) zero length, which needs a line through the origin of R⁴: the
  // examples' mean rotation.
  Eigen::Quaterniond fallback_q = Eigen::Quaterniond::Identity();
};

/// One segment's fitted completion, one type per method; std::monostate: the identity (the
/// root, or a segment without a driving sensor).
using SegmentFit =
    std::variant<std::monostate, WeightedMeanModel, LinearModel, KinematicModel, CoupledModel>;

/// A segment's completion, precomputed at calibration so completing a frame does no allocation
/// and no search beyond one pass over the examples.
struct SegmentModel {
  int parent = -1;  // HandRig::segments index; -1 for the root
  int sensor = -1;  // driving sensor; -1: always the identity (root)
  Eigen::Vector3d origin_mm = Eigen::Vector3d::Zero();
  SegmentFit fit;
  // Beyond the paper: the examples' φ range (used ones) and the policy outside it. For the
  // paper's methods with `extend` neither changes a result.
  double phi_min = 0.0, phi_max = 0.0;
  Extrapolation extrapolation = Extrapolation::extend;
  double loo_error_mm = std::numeric_limits<double>::quiet_NaN();  // auto/kinematic/coupled: the
                                                                   // chosen candidate's LOO error

  /// The method of the fit (never automatic); the identity reads as linear (it is every
  /// method's root).
  CompletionMethod method() const;
  /// The coupled model, or null.
  const CoupledModel* coupled() const { return std::get_if<CoupledModel>(&fit); }
};

/// All segments (HandRig::segments order: parents precede children).
struct CompletionModel {
  CompletionMethod method = CompletionMethod::linear;  // automatic: segments differ
  Extrapolation extrapolation = Extrapolation::extend;
  std::size_t sensor_count = 0;  // length of the glove vector φ
  std::vector<SegmentModel> segments;
};

/// Builds a segment's model from its table; the table's quaternions are re-aligned to one
/// hemisphere (align_hemisphere), so their signs do not matter, and used as given otherwise
/// (example_transforms gives unit ones). Examples with weight 0 (rejected) are left out; the
/// paper's methods ignore other weights. Precondition: a non-root table has an example of
/// weight > 0 and its φ are finite.
/// probe_mm: points (rig frame, mm, pose 0; usually the segment's reference markers) on which
/// kinematic / automatic measure motion errors for their leave-one-out choice; empty: points
/// 30 mm around the origin.
SegmentModel build_segment_model(const SegmentExamples& table, int parent, CompletionMethod method,
                                 Extrapolation extrapolation = Extrapolation::extend,
                                 std::span<const Eigen::Vector3d> probe_mm = {});

/// One model per rig segment (probes: each segment's reference markers). Precondition:
/// tables.size() == rig.segments.size().
CompletionModel build_completion_model(const HandRig& rig, std::span<const SegmentExamples> tables,
                                       CompletionMethod method,
                                       Extrapolation extrapolation = Extrapolation::extend);

/// Completed relative motion of one segment at glove value phi (of its driving sensor). idw:
/// an exact hit returns that example (the mean of ties); far outside the example range the
/// weights even out. linear extrapolates. A coupled model takes its coupled sensors at their
/// examples' centre here (use the glove-vector overload). No allocation.
LocalMotion complete_segment(const SegmentModel& model, double phi);

/// The same from the whole glove vector (size sensor_count): a coupled model reads its coupled
/// sensors from it. No allocation.
LocalMotion complete_segment(const SegmentModel& model, std::span<const double> glove);

/// The same with a coupled model's sensors given: psi[j] for its input j (NaN: the examples'
/// centre); other models do not read psi. What the overloads above call. No allocation.
LocalMotion complete_segment(const SegmentModel& model, double phi,
                             std::span<const double, CoupledModel::kMaxInputs> psi);

/// Completed relative motion of every segment for glove vector phi (size sensor_count) into
/// local (size segments). No allocation. phi must be finite (a NaN gives NaN motions).
void complete(const CompletionModel& model, std::span<const double> phi,
              std::span<LocalMotion> local);

}  // namespace glovebake
