#pragma once
// A deterministic synthetic right hand with an 18-sensor glove: rig, meshes, posture examples,
// an evaluation posture and takes, with the dense ground truth the tests need.
//
// Rig frame (millimetres): x toward the little finger (ulnar), y toward the fingertips (distal),
// z out of the back of the hand (dorsal); the hand lies flat, palm down (pose 0). The origin is
// near the wrist's centre of rotation. The forearm is the root and stays put in the rig frame.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "core/examples.h"
#include "core/glove_take.h"
#include "core/hand.h"
#include "core/markers.h"
#include "core/mesh.h"
#include "core/motion.h"

namespace glovebake {

namespace sample_model {
struct SegmentModel;
}

/// Joint degrees of freedom of the sample hand, degrees. Flexion is positive toward the palm,
/// abduction positive toward the thumb (radial), palm_arch positive cups the ulnar palm,
/// thumb_roll positive swings the thumb under the palm (opposition). All zero = pose 0.
enum Dof : int {
  kWristFlex,
  kWristAbd,
  kPalmArch,
  kThumbRoll,
  kThumbAbd,
  kThumbMcp,
  kThumbIp,
  kIndexAbd,
  kIndexMcp,
  kIndexPip,
  kIndexDip,
  kMiddleAbd,
  kMiddleMcp,
  kMiddlePip,
  kMiddleDip,
  kRingAbd,
  kRingMcp,
  kRingPip,
  kRingDip,
  kLittleAbd,
  kLittleMcp,
  kLittlePip,
  kLittleDip,
  kDofCount
};

/// "wrist_flex", "index_dip", ... (the enum names in snake_case).
std::string_view dof_name(int dof);

struct HandPosture {
  std::array<double, kDofCount> angles_deg{};  // indexed by Dof
};

/// How the simulated joints move: the sample's centres that slide with flexion, a fixed hinge
/// (pure rotation about one axis, the assumption of a point-joint model), or rolling contact
/// (2.2 x the slide, and a flexion axis that turns with flexion).
enum class JointDesign { sliding, hinge, rolling };

/// The shape of each bend sensor's response: the sample's gentle tanh with a quadratic term,
/// a straight line, or one that saturates well inside the working range.
enum class SensorDesign { curved, linear, saturating };

/// The simulated hand's and glove's design. The defaults are the sample's own; evaluation's
/// hand families (glovebake-fidelity) vary every field, so accuracy is measured on hands the
/// methods were not tuned on.
struct HandDesign {
  JointDesign joints = JointDesign::sliding;
  SensorDesign sensors = SensorDesign::curved;
  double size_scale = 1.0;                                            // every length of the hand
  std::array<double, 5> digit_length_scale{1.0, 1.0, 1.0, 1.0, 1.0};  // thumb, index ... little
  bool left = false;                                                  // the mirror-image hand
  double dip_variation_deg = 8.0;  // DIP = 2/3 PIP + uniform(±this) per posture; 0 = rigid
  double cross_coupling = 1.0;     // x each sensor's pick-up of neighbouring joints
  double hysteresis_counts = 0.0;  // a reading is ± half this, by the side it was approached from
  double range_use_min = 0.72;     // each sensor's working range spans this fraction of 0..255
  double range_use_max = 0.88;     // (drawn per sensor): less of it means coarser quantisation
  double grasp_variation_deg = 0.0;  // sd per joint: this performer's own way of each grasp
  bool thumb_negatives = false;      // negative examples may be on the thumb too
};

struct SampleOptions {
  std::uint64_t seed = 1;
  HandDesign design;
  double reproduction_error_deg = 2.5;  // sd per joint between glove and marker session
                                        // (truncated at 2.5 sd)
  double marker_noise_mm = 0.3;         // sd per coordinate and frame
  double glove_noise_counts = 0.6;      // sd before 8-bit quantisation
  double tremor_deg = 0.3;              // physiological tremor amplitude per joint
  int negative_examples = 2;            // examples with one finger grasped clearly differently
  double negative_min_deg = 20.0;       // their offset at the finger's MCP and PIP
  double negative_max_deg = 30.0;
  double placement_rotation_deg = 4.0;     // each example capture places the whole hand anew
  double placement_translation_mm = 15.0;  // (random rigid motion up to these; 0 = rig frame)
  double long_take_seconds = 0.0;          // > 0: write_sample_hand also writes takes/long_<s>s.csv
  double long_take_rate_hz = 120.0;
  bool scan = false;  // write_sample_hand also writes scan/ (samples/fused_scan.h)
};

/// One reference-object grasp, recorded in a glove session and, again, in a marker session.
struct SampleExample {
  PostureExample example;        // exactly what read_examples gives for the written files:
                                 // phi = median of the hold over glove_window, markers = mean
  HandPosture glove_posture;     // true posture held in the glove session (without tremor)
  HandPosture marker_posture;    // true posture reproduced in the marker session
  std::vector<double> true_phi;  // noise-free, unquantised glove values of glove_posture
  RigidMotion placement;         // rig frame -> capture frame of the marker session
  GloveTake glove;               // the 2 s hold at 100 Hz, raw counts
  MarkerData markers;            // the 1 s capture at 100 Hz, capture frame, noisy
  bool negative = false;
  std::string negative_finger;    // "index", "middle", "ring" or "little" when negative
  double negative_mcp_deg = 0.0;  // the offsets added to that finger's MCP, PIP (and 2/3 of
  double negative_pip_deg = 0.0;  // the PIP offset to its DIP) in the marker session
};

/// Whether a negative example on `digit` ("index" ... "little", or "thumb") has segment
/// `segment` grasped differently: a finger's three phalanges (its MCP, PIP and DIP were off),
/// the thumb's prox and dist (its MCP and IP). The truth detection is scored against.
bool negative_changes(std::string_view digit, std::string_view segment);

/// A glove take with the true motion behind it.
struct SampleTake {
  GloveTake glove;                    // raw counts
  std::vector<HandPosture> postures;  // one per frame
  MarkerData true_markers;            // one frame per glove frame, rig frame, noise-free
};

/// The glove's response of one sensor to its joint angle a (degrees, after cross-coupling):
/// raw = offset + gain * (s * tanh(a / s) + curvature * a * |a| / 100), s = saturation_deg.
struct SensorCurve {
  double gain = 1.0;  // counts per degree near 0; negative for sensors that read down
  double offset = 0.0;
  double saturation_deg = 150.0;
  double curvature = 0.0;
};

class SampleHand {
 public:
  static constexpr double kGloveHoldSeconds = 2.0;
  static constexpr double kGloveRateHz = 100.0;
  static constexpr double kGloveWindowStart = 0.5;  // glove_window of every example, seconds
  static constexpr double kGloveWindowEnd = 1.5;
  static constexpr double kMarkerSeconds = 1.0;
  static constexpr double kMarkerRateHz = 100.0;
  static constexpr double kTakeRateHz = 120.0;
  static constexpr double kTakeSeconds = 4.0;
  // The optical system tracking the forearm during fist_to_open: its own rate, started before
  // the glove and stopped after it (root-file time = take time + kRootLeadSeconds).
  static constexpr double kRootRateHz = 100.0;
  static constexpr double kRootLeadSeconds = 1.25;
  static constexpr double kRootTailSeconds = 0.75;

  explicit SampleHand(const SampleOptions& options = {});

  const SampleOptions& options() const { return options_; }
  /// 18 segments (forearm root first, parents before children), 54 markers "<segment>_1..3",
  /// 18 sensors. reference_mm is the mean of reference_capture() (as read_hand computes it),
  /// so it differs from true_markers_mm(pose 0) by the averaged marker noise. Mesh paths empty.
  const HandRig& rig() const { return rig_; }
  /// One closed, outward-oriented mesh per rig segment, pose 0, rig frame, millimetres.
  const std::vector<TriangleMesh>& meshes() const { return meshes_; }
  /// The static pose-0 capture (1 s, 100 Hz, rig frame) written as reference.trc.
  const MarkerData& reference_capture() const { return reference_; }

  /// A plausible posture inside the range the 16 examples' glove postures span.
  HandPosture random_posture(std::mt19937_64& rng) const;
  /// A posture as a free take reaches them: between and beyond two examples' postures (up to
  /// 30 % past either, plus 3° sd per joint), limited only by the joints' anatomical ranges, so
  /// that many leave the examples' range as real takes do.
  HandPosture free_posture(std::mt19937_64& rng) const;
  /// Per sensor, the side its joint approaches this reading from (+1 flexing, -1 extending),
  /// drawn from `rng` only when the design has hysteresis (else empty: no effect).
  std::vector<double> random_approach(std::mt19937_64& rng) const;
  /// Per rig segment, its motion from pose 0 (rig frame), forearm = identity.
  std::vector<RigidMotion> segment_motions(const HandPosture& posture) const;
  /// Noise-free marker positions, one per rig marker, rig frame.
  std::vector<Eigen::Vector3d> true_markers_mm(const HandPosture& posture) const;
  /// Noise-free, unquantised glove values (the sensor model's curve), one per rig sensor.
  std::vector<double> true_phi(const HandPosture& posture) const;
  /// The per-sensor response curves (drawn from the seed), one per rig sensor.
  const std::vector<SensorCurve>& sensor_curves() const { return curves_; }
  /// Raw glove values as the device reports them: noisy, rounded, clamped to 0..255; with
  /// hysteresis each sensor reads per `approach` (random_approach; empty = no offset).
  std::vector<double> glove_counts(const HandPosture& posture, std::mt19937_64& rng,
                                   const std::vector<double>& approach = {}) const;

  /// The 16 posture examples, in examples.json order.
  const std::vector<SampleExample>& examples() const { return examples_; }
  /// The held-out 17th posture (eval/eval.json).
  const SampleExample& evaluation() const { return evaluation_; }
  /// "fist_to_open": 4 s at 120 Hz, fist -> open hand.
  const SampleTake& fist_to_open() const { return fist_to_open_; }
  /// A long free-motion take (glove only; postures and markers left empty), `seconds` long at
  /// options().long_take_rate_hz, named "long_<seconds>s". Deterministic per seed and length.
  SampleTake long_take(double seconds) const;
  /// The forearm's motion through the studio (rig frame, from pose 0) at fist_to_open take
  /// time t_s (also before and after the take): the whole hand moves with it.
  RigidMotion forearm_motion(double t_s) const;
  /// The forearm's markers as the optical system tracked them during fist_to_open: kRootRateHz
  /// from kRootLeadSeconds before the take to kRootTailSeconds after it (times from 0 at its
  /// start), marker noise as the captures, the first marker occluded for 0.05 s at take time 2 s.
  MarkerData forearm_track() const;

 private:
  std::vector<Eigen::Isometry3d> poses(const HandPosture& posture) const;
  double hysteresis_offset(std::size_t sensor, double approach) const;  // counts

  SampleOptions options_;
  // This design's anatomy (right hand, size 1), shared by copies of the hand.
  std::shared_ptr<const std::vector<sample_model::SegmentModel>> models_;
  Eigen::Matrix3d frame_ = Eigen::Matrix3d::Identity();  // model -> rig: mirror and size
  HandRig rig_;
  std::vector<TriangleMesh> meshes_;
  MarkerData reference_;
  std::vector<Eigen::Vector3d> true_reference_;  // noise-free pose-0 markers
  std::vector<SensorCurve> curves_;              // per sensor, drawn from the seed
  std::vector<SampleExample> examples_;
  SampleExample evaluation_;
  SampleTake fist_to_open_;
  HandPosture range_min_, range_max_;
};

/// Writes the sample data set under `dir` (created if needed; see samples/README.md):
///   hand.json, reference.trc, meshes/<segment>.ply, examples.json, examples/<name>.glove.csv
///   and .trc, eval/eval.json with eval/<name>.glove.csv and .trc, takes/fist_to_open.csv,
///   truth/fist_to_open.trc, truth/truth.json, and takes/long_<s>s.csv when asked for.
/// Returns the rig with the written mesh paths. Every file is written atomically; throws
/// OutputError.
HandRig write_sample_hand(const std::filesystem::path& dir, const SampleHand& hand);
HandRig write_sample_hand(const std::filesystem::path& dir, const SampleOptions& options = {});

}  // namespace glovebake
