#include "samples/sample_hand.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "importers/read_glove_csv.h"
#include "samples/glove_model.h"
#include "samples/grasps.h"
#include "samples/hand_model.h"
#include "samples/sample_random.h"

namespace glovebake {
namespace {

using sample_random::normal;
using sample_random::uniform;

// Independent random streams, one per purpose (see sample_random::stream).
enum Stream : std::uint64_t {
  kCurvesStream = 1,
  kReferenceStream = 2,
  kNegativesStream = 3,
  kDipStream = 4,
  kFistStream = 5,
  kLongStream = 6,
  kForearmStream = 7,
  kGraspStream = 8,
  // 9: the picking error of `sample --scan`'s markers (fused_scan.cpp)
  kExampleStream = 100,  // + example index; the evaluation posture uses index 16
};

constexpr const char* kDofNames[kDofCount] = {
    "wrist_flex", "wrist_abd",  "palm_arch",  "thumb_roll", "thumb_abd", "thumb_mcp",
    "thumb_ip",   "index_abd",  "index_mcp",  "index_pip",  "index_dip", "middle_abd",
    "middle_mcp", "middle_pip", "middle_dip", "ring_abd",   "ring_mcp",  "ring_pip",
    "ring_dip",   "little_abd", "little_mcp", "little_pip", "little_dip"};

constexpr const char* kFingers[4] = {"index", "middle", "ring", "little"};
constexpr int kFingerAbd[4] = {kIndexAbd, kMiddleAbd, kRingAbd, kLittleAbd};

// Anatomical range of each joint, degrees (Dof order): where free_posture stops.
constexpr std::array<std::array<double, 2>, kDofCount> kDofLimits = {{
    {-70, 75}, {-30, 20}, {-5, 30},              // wrist flex, abd; palm arch
    {-10, 75}, {-20, 50}, {-15, 65}, {-20, 85},  // thumb roll, abd, mcp, ip
    {-10, 25}, {-25, 95}, {-5, 110}, {-10, 85},  // index abd, mcp, pip, dip
    {-12, 12}, {-25, 95}, {-5, 110}, {-10, 85},  // middle
    {-15, 10}, {-25, 95}, {-5, 110}, {-10, 85},  // ring
    {-30, 10}, {-25, 95}, {-5, 110}, {-10, 85},  // little
}};

// Physiological tremor (8-12 Hz, a fraction of a degree) plus a slow postural drift per joint.
struct Tremor {
  std::array<std::array<double, 6>, kDofCount> terms{};  // amp, Hz, phase; drift amp, Hz, phase

  static Tremor make(std::mt19937_64& rng, double amplitude_deg) {
    Tremor tremor;
    for (auto& t : tremor.terms) {
      t = {amplitude_deg * uniform(rng, 0.5, 1.0),
           uniform(rng, 8.0, 12.0),
           uniform(rng, 0.0, 2.0 * std::numbers::pi),
           amplitude_deg * uniform(rng, 0.5, 1.5),
           uniform(rng, 0.2, 0.8),
           uniform(rng, 0.0, 2.0 * std::numbers::pi)};
    }
    return tremor;
  }

  HandPosture add_to(const HandPosture& posture, double t_s) const {
    HandPosture out = posture;
    for (int d = 0; d < kDofCount; ++d) {
      const auto& k = terms[d];
      out.angles_deg[d] += k[0] * std::sin(2.0 * std::numbers::pi * k[1] * t_s + k[2]) +
                           k[3] * std::sin(2.0 * std::numbers::pi * k[4] * t_s + k[5]);
    }
    return out;
  }
};

MarkerData empty_capture(const HandRig& rig, std::size_t frames, double rate_hz) {
  MarkerData data;
  data.labels = rig.marker_names;
  data.rate_hz = rate_hz;
  data.first_frame = 1;
  data.times_s.resize(frames);
  for (std::size_t f = 0; f < frames; ++f) data.times_s[f] = static_cast<double>(f) / rate_hz;
  data.positions_mm.resize(frames * rig.marker_names.size());
  return data;
}

GloveTake empty_take(const HandRig& rig, std::string name, std::size_t frames, double rate_hz) {
  GloveTake take;
  take.name = std::move(name);
  take.sensors = rig.sensors;
  take.times_s.resize(frames);
  for (std::size_t f = 0; f < frames; ++f) take.times_s[f] = static_cast<double>(f) / rate_hz;
  take.values.resize(frames * rig.sensors.size());
  return take;
}

// Rotation about a uniformly random axis by an angle uniform in [0, max], translation uniform
// in the cube [-max, max]^3.
RigidMotion random_placement(std::mt19937_64& rng, double max_rotation_deg,
                             double max_translation_mm) {
  Eigen::Vector3d axis(normal(rng), normal(rng), normal(rng));
  if (axis.norm() < 1e-9) axis = Eigen::Vector3d::UnitZ();
  const double angle = uniform(rng, 0.0, max_rotation_deg) * std::numbers::pi / 180.0;
  RigidMotion placement;
  placement.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized()));
  for (int k = 0; k < 3; ++k)
    placement.translation_mm[k] = uniform(rng, -max_translation_mm, max_translation_mm);
  return placement;
}

// DIP follows the PIP only loosely: 2/3 of it plus a per-posture variation.
HandPosture with_dips(HandPosture posture, double variation_deg, std::mt19937_64& rng) {
  for (int abd : kFingerAbd) {
    double& dip = posture.angles_deg[abd + 3];
    const double variation = uniform(rng, -variation_deg, variation_deg);
    if (std::isnan(dip)) dip = 2.0 / 3.0 * posture.angles_deg[abd + 2] + variation;
  }
  return posture;
}

// With hysteresis, the side each sensor's joint last moved toward (+1 flexing): what its
// reading lags by in a take. Empty (no effect) for a glove without hysteresis.
class MotionSide {
 public:
  explicit MotionSide(const SampleHand& hand)
      : coupling_(hand.options().design.cross_coupling),
        active_(hand.options().design.hysteresis_counts > 0.0) {}

  const std::vector<double>& update(const HandPosture& posture) {
    if (!active_) return side_;
    const auto angles = sample_glove::sensor_angles_deg(posture, coupling_);
    if (side_.empty()) {
      side_.assign(angles.size(), 1.0);
      previous_.assign(angles.begin(), angles.end());
    }
    for (std::size_t s = 0; s < angles.size(); ++s) {
      if (angles[s] != previous_[s]) side_[s] = angles[s] > previous_[s] ? 1.0 : -1.0;
      previous_[s] = angles[s];
    }
    return side_;
  }

 private:
  double coupling_;
  bool active_;
  std::vector<double> side_, previous_;
};

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

}  // namespace

bool negative_changes(std::string_view digit, std::string_view segment) {
  if (digit == "thumb") return segment == "thumb_prox" || segment == "thumb_dist";
  return segment.size() > digit.size() && segment.starts_with(digit) &&
         segment[digit.size()] == '_';
}

std::string_view dof_name(int dof) {
  assert(dof >= 0 && dof < kDofCount);
  return kDofNames[dof];
}

SampleHand::SampleHand(const SampleOptions& options) : options_(options) {
  assert(options.negative_examples >= 0 && options.negative_examples <= 16);
  const HandDesign& design = options.design;
  models_ = std::make_shared<const std::vector<sample_model::SegmentModel>>(
      sample_model::segment_models(design));
  const auto& models = *models_;
  // The left hand is the right one mirrored across the rig's sagittal (y-z) plane.
  frame_ = Eigen::Vector3d(design.left ? -design.size_scale : design.size_scale, design.size_scale,
                           design.size_scale)
               .asDiagonal();

  rig_.name = design.left ? "sample_left_hand" : "sample_right_hand";
  rig_.sensors = sample_model::sensor_names();
  for (const auto& model : models) {
    Segment segment;
    segment.name = model.name;
    segment.parent = model.parent;
    segment.sensor = model.sensor.empty() ? -1 : rig_.find_sensor(model.sensor);
    assert(model.sensor.empty() || segment.sensor >= 0);
    for (int k = 0; k < 3; ++k) {
      segment.markers.push_back(static_cast<int>(rig_.marker_names.size()));
      rig_.marker_names.push_back(model.name + "_" + std::to_string(k + 1));
      true_reference_.push_back(frame_ *
                                sample_model::marker_position(model.shape, model.sites[k]));
    }
    rig_.segments.push_back(segment);
    TriangleMesh mesh = sample_model::build_mesh(model.shape);
    if (!frame_.isIdentity(0.0)) {
      const Eigen::Matrix3f to_rig = frame_.cast<float>();
      const Eigen::Matrix3f mirror =
          Eigen::Vector3f(design.left ? -1.f : 1.f, 1.f, 1.f).asDiagonal();
      for (Eigen::Vector3f& v : mesh.positions_mm) v = to_rig * v;
      for (Eigen::Vector3f& n : mesh.normals) n = mirror * n;
      if (design.left)  // a mirror turns the winding: keep the faces outward
        for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
    }
    meshes_.push_back(std::move(mesh));
  }

  // The reference capture defines the rig frame: pose 0, no placement, only marker noise.
  {
    auto rng = sample_random::stream(options_.seed, kReferenceStream);
    const std::size_t frames =
        static_cast<std::size_t>(std::lround(kMarkerSeconds * kMarkerRateHz));
    reference_ = empty_capture(rig_, frames, kMarkerRateHz);
    for (std::size_t f = 0; f < frames; ++f) {
      for (std::size_t m = 0; m < true_reference_.size(); ++m) {
        Eigen::Vector3d noise(normal(rng), normal(rng), normal(rng));
        reference_.at(f, m) = true_reference_[m] + options_.marker_noise_mm * noise;
      }
    }
    rig_.reference_mm = mean_positions(reference_);
  }

  {
    auto rng = sample_random::stream(options_.seed, kCurvesStream);
    curves_ = sample_glove::make_curves(rng, design);
  }

  // This performer's own way of each grasp (the sample's performer: exactly as taught).
  std::vector<sample_grasps::Grasp> grasps = sample_grasps::example_grasps();
  sample_grasps::Grasp evaluation_grasp = sample_grasps::evaluation_grasp();
  if (design.grasp_variation_deg > 0.0) {
    auto rng = sample_random::stream(options_.seed, kGraspStream);
    grasps.push_back(evaluation_grasp);
    for (auto& grasp : grasps) {
      for (int d = 0; d < kDofCount; ++d) {
        double& angle = grasp.posture.angles_deg[d];
        angle = std::clamp(angle + design.grasp_variation_deg * normal(rng), kDofLimits[d][0],
                           kDofLimits[d][1]);  // a NaN DIP (follows the PIP) stays NaN
      }
    }
    evaluation_grasp = grasps.back();
    grasps.pop_back();
  }
  std::vector<int> negative_of(grasps.size(), -1);  // finger index per negative example
  {
    auto rng = sample_random::stream(options_.seed, kNegativesStream);
    int chosen = 0;
    while (chosen < options_.negative_examples) {
      const int k = sample_random::uniform_index(rng, static_cast<int>(grasps.size()));
      const int finger = sample_random::uniform_index(rng, design.thumb_negatives ? 5 : 4);
      if (negative_of[k] >= 0) continue;
      negative_of[k] = finger;
      ++chosen;
    }
  }

  auto dip_rng = sample_random::stream(options_.seed, kDipStream);
  auto record = [&](const sample_grasps::Grasp& grasp, std::size_t index, int negative_finger) {
    SampleExample ex;
    auto rng = sample_random::stream(options_.seed, kExampleStream + index);
    ex.glove_posture = with_dips(grasp.posture, design.dip_variation_deg, dip_rng);
    ex.true_phi = true_phi(ex.glove_posture);

    // Glove session: a static hold with tremor, 2 s at 100 Hz (both ends included, so the
    // median window holds an odd number of samples).
    const Tremor glove_tremor = Tremor::make(rng, options_.tremor_deg);
    const std::size_t glove_frames =
        static_cast<std::size_t>(std::lround(kGloveHoldSeconds * kGloveRateHz)) + 1;
    ex.glove = empty_take(rig_, grasp.name + ".glove", glove_frames, kGloveRateHz);
    const std::vector<double> approach = random_approach(rng);  // the grasp closes on one side
    for (std::size_t f = 0; f < glove_frames; ++f) {
      const auto counts =
          glove_counts(glove_tremor.add_to(ex.glove_posture, ex.glove.times_s[f]), rng, approach);
      for (std::size_t s = 0; s < counts.size(); ++s) ex.glove.channel(s)[f] = counts[s];
    }

    // Marker session: the grasp reproduced a few degrees differently; for a negative example
    // one finger clearly otherwise.
    ex.marker_posture = ex.glove_posture;
    for (double& angle : ex.marker_posture.angles_deg) {
      angle += sample_random::truncated_normal(rng, options_.reproduction_error_deg, 2.5);
    }
    if (negative_finger >= 0) {
      ex.negative = true;
      const bool thumb = negative_finger == 4;
      ex.negative_finger = thumb ? "thumb" : kFingers[negative_finger];
      // The two flexion joints the finger was grasped differently at, and the one after them
      // (the DIP, 2/3 of the PIP's offset; none on the thumb).
      const int first = thumb ? kThumbMcp : kFingerAbd[negative_finger] + 1;
      // Both joints off the same way, so the fingertip ends up clearly elsewhere: a flexed
      // finger was grasped straighter, a straight one more flexed.
      const double flexion =
          0.5 * (ex.glove_posture.angles_deg[first] + ex.glove_posture.angles_deg[first + 1]);
      const double sign = flexion > 45.0 ? -1.0 : 1.0;
      ex.negative_mcp_deg =
          sign * uniform(rng, options_.negative_min_deg, options_.negative_max_deg);
      ex.negative_pip_deg =
          sign * uniform(rng, options_.negative_min_deg, options_.negative_max_deg);
      ex.marker_posture.angles_deg[first] += ex.negative_mcp_deg;
      ex.marker_posture.angles_deg[first + 1] += ex.negative_pip_deg;
      if (!thumb) ex.marker_posture.angles_deg[first + 2] += 2.0 / 3.0 * ex.negative_pip_deg;
    }
    ex.placement =
        random_placement(rng, options_.placement_rotation_deg, options_.placement_translation_mm);
    const Tremor marker_tremor = Tremor::make(rng, options_.tremor_deg);
    const std::size_t marker_frames =
        static_cast<std::size_t>(std::lround(kMarkerSeconds * kMarkerRateHz));
    ex.markers = empty_capture(rig_, marker_frames, kMarkerRateHz);
    for (std::size_t f = 0; f < marker_frames; ++f) {
      const auto truth =
          true_markers_mm(marker_tremor.add_to(ex.marker_posture, ex.markers.times_s[f]));
      for (std::size_t m = 0; m < truth.size(); ++m) {
        Eigen::Vector3d noise(normal(rng), normal(rng), normal(rng));
        ex.markers.at(f, m) = ex.placement.apply(truth[m]) + options_.marker_noise_mm * noise;
      }
    }

    // What read_examples computes from the written files.
    ex.example.name = grasp.name;
    ex.example.phi =
        hold_vector(ex.glove, std::pair(kGloveWindowStart, kGloveWindowEnd), grasp.name);
    ex.example.markers_mm = mean_positions(ex.markers);
    return ex;
  };

  for (std::size_t k = 0; k < grasps.size(); ++k)
    examples_.push_back(record(grasps[k], k, negative_of[k]));
  evaluation_ = record(evaluation_grasp, grasps.size(), -1);

  range_min_ = range_max_ = examples_.front().glove_posture;
  for (const SampleExample& ex : examples_) {
    for (int d = 0; d < kDofCount; ++d) {
      range_min_.angles_deg[d] = std::min(range_min_.angles_deg[d], ex.glove_posture.angles_deg[d]);
      range_max_.angles_deg[d] = std::max(range_max_.angles_deg[d], ex.glove_posture.angles_deg[d]);
    }
  }

  // Fist -> open: fingers open one after another, index first, wrist and palm relax late.
  {
    auto rng = sample_random::stream(options_.seed, kFistStream);
    const HandPosture fist = sample_grasps::fist_posture();
    const Tremor tremor = Tremor::make(rng, options_.tremor_deg);
    const std::size_t frames = static_cast<std::size_t>(std::lround(kTakeSeconds * kTakeRateHz));
    fist_to_open_.glove = empty_take(rig_, "fist_to_open", frames, kTakeRateHz);
    fist_to_open_.true_markers = empty_capture(rig_, frames, kTakeRateHz);
    MotionSide side(*this);
    for (std::size_t f = 0; f < frames; ++f) {
      const double t = fist_to_open_.glove.times_s[f];
      HandPosture p;
      for (int d = 0; d < kDofCount; ++d) {
        double lag = 0.15;  // wrist, palm
        if (d >= kThumbRoll && d <= kThumbIp) lag = 0.05;
        if (d >= kIndexAbd) lag = 0.08 * ((d - kIndexAbd) / 4);  // index 0 ... little 0.24
        p.angles_deg[d] = fist.angles_deg[d] * (1.0 - smoothstep((t - 0.5 - lag) / 2.6));
      }
      p = tremor.add_to(p, t);
      fist_to_open_.postures.push_back(p);
      const auto counts = glove_counts(p, rng, side.update(p));
      for (std::size_t s = 0; s < counts.size(); ++s) fist_to_open_.glove.channel(s)[f] = counts[s];
      const auto truth = true_markers_mm(p);
      for (std::size_t m = 0; m < truth.size(); ++m) fist_to_open_.true_markers.at(f, m) = truth[m];
    }
  }
}

HandPosture SampleHand::free_posture(std::mt19937_64& rng) const {
  const int n = static_cast<int>(examples_.size());
  const int a = sample_random::uniform_index(rng, n);
  int b = sample_random::uniform_index(rng, n - 1);
  if (b >= a) ++b;
  const double t = uniform(rng, -0.3, 1.3);
  HandPosture p;
  for (int d = 0; d < kDofCount; ++d) {
    const double from = examples_[a].glove_posture.angles_deg[d];
    const double to = examples_[b].glove_posture.angles_deg[d];
    p.angles_deg[d] =
        std::clamp(from + t * (to - from) + 3.0 * normal(rng), kDofLimits[d][0], kDofLimits[d][1]);
  }
  return p;
}

std::vector<double> SampleHand::random_approach(std::mt19937_64& rng) const {
  if (options_.design.hysteresis_counts <= 0.0) return {};
  std::vector<double> approach(rig_.sensors.size());
  for (double& side : approach) side = uniform(rng) < 0.5 ? -1.0 : 1.0;
  return approach;
}

HandPosture SampleHand::random_posture(std::mt19937_64& rng) const {
  const int n = static_cast<int>(examples_.size());
  const int a = sample_random::uniform_index(rng, n);
  int b = sample_random::uniform_index(rng, n - 1);
  if (b >= a) ++b;
  const double t = uniform(rng);
  HandPosture p;
  for (int d = 0; d < kDofCount; ++d) {
    const double from = examples_[a].glove_posture.angles_deg[d];
    const double to = examples_[b].glove_posture.angles_deg[d];
    p.angles_deg[d] = std::clamp(from + t * (to - from) + 2.0 * normal(rng),
                                 range_min_.angles_deg[d], range_max_.angles_deg[d]);
  }
  return p;
}

std::vector<Eigen::Isometry3d> SampleHand::poses(const HandPosture& posture) const {
  std::vector<Eigen::Isometry3d> poses = sample_model::segment_poses(*models_, posture);
  if (frame_.isIdentity(0.0)) return poses;
  // The model's motions seen in the mirrored, scaled rig frame: A · pose · A⁻¹.
  const Eigen::Matrix3d inverse = frame_.inverse();
  for (Eigen::Isometry3d& pose : poses) {
    pose.linear() = frame_ * pose.linear() * inverse;
    pose.translation() = frame_ * pose.translation();
  }
  return poses;
}

std::vector<RigidMotion> SampleHand::segment_motions(const HandPosture& posture) const {
  const auto poses = this->poses(posture);
  std::vector<RigidMotion> motions(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    motions[i].rotation = Eigen::Quaterniond(poses[i].linear()).normalized();
    motions[i].translation_mm = poses[i].translation();
  }
  return motions;
}

std::vector<Eigen::Vector3d> SampleHand::true_markers_mm(const HandPosture& posture) const {
  const auto poses = this->poses(posture);
  std::vector<Eigen::Vector3d> markers(true_reference_.size());
  for (std::size_t s = 0; s < rig_.segments.size(); ++s) {
    for (int m : rig_.segments[s].markers) markers[m] = poses[s] * true_reference_[m];
  }
  return markers;
}

std::vector<double> SampleHand::true_phi(const HandPosture& posture) const {
  const auto angles = sample_glove::sensor_angles_deg(posture, options_.design.cross_coupling);
  std::vector<double> phi(angles.size());
  for (std::size_t s = 0; s < angles.size(); ++s)
    phi[s] = sample_glove::response(curves_[s], angles[s]);
  return phi;
}

std::vector<double> SampleHand::glove_counts(const HandPosture& posture, std::mt19937_64& rng,
                                             const std::vector<double>& approach) const {
  std::vector<double> values = true_phi(posture);
  for (std::size_t s = 0; s < values.size(); ++s) {
    if (!approach.empty()) values[s] += hysteresis_offset(s, approach[s]);
    values[s] = sample_glove::quantise(values[s], options_.glove_noise_counts, rng);
  }
  return values;
}

double SampleHand::hysteresis_offset(std::size_t sensor, double approach) const {
  // A bend sensor lags its joint: approached by flexing it reads a little less bent.
  const double toward_flexed = curves_[sensor].gain < 0.0 ? -1.0 : 1.0;
  return -0.5 * options_.design.hysteresis_counts * approach * toward_flexed;
}

RigidMotion SampleHand::forearm_motion(double t_s) const {
  // Forearm markers' centroid: the forearm turns about it (pronation and a lift) while it
  // swings sideways and drifts forward, as when a performer reaches across a table.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int m : rig_.segments[0].markers) c += true_reference_[m];
  c /= double(rig_.segments[0].markers.size());
  const double angle = 0.45 * std::sin(0.8 * t_s) + 0.1 * t_s;
  const Eigen::Quaterniond q(
      Eigen::AngleAxisd(angle, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()));
  const Eigen::Vector3d d(150.0 * std::sin(0.6 * t_s), 60.0 * t_s,
                          80.0 * (1.0 - std::cos(0.9 * t_s)));
  RigidMotion m;
  m.rotation = q;
  m.translation_mm = c + d - q * c;
  return m;
}

MarkerData SampleHand::forearm_track() const {
  auto rng = sample_random::stream(options_.seed, kForearmStream);
  const double span_s = kRootLeadSeconds + kTakeSeconds + kRootTailSeconds;
  const std::size_t frames = static_cast<std::size_t>(std::lround(span_s * kRootRateHz)) + 1;
  MarkerData track;
  const Segment& forearm = rig_.segments[0];
  for (int m : forearm.markers) track.labels.push_back(rig_.marker_names[m]);
  track.rate_hz = kRootRateHz;
  track.first_frame = 1;
  for (std::size_t f = 0; f < frames; ++f) {
    const double tau = double(f) / kRootRateHz;
    track.times_s.push_back(tau);
    const RigidMotion motion = forearm_motion(tau - kRootLeadSeconds);
    for (std::size_t i = 0; i < forearm.markers.size(); ++i) {
      const Eigen::Vector3d noise(normal(rng), normal(rng), normal(rng));
      Eigen::Vector3d p =
          motion.apply(true_reference_[forearm.markers[i]]) + options_.marker_noise_mm * noise;
      // The first marker is occluded for 0.05 s in the middle of the take.
      const double t = tau - kRootLeadSeconds;
      if (i == 0 && t >= 2.0 && t < 2.05) p = Eigen::Vector3d::Constant(kMissing);
      track.positions_mm.push_back(p);
    }
  }
  return track;
}

SampleTake SampleHand::long_take(double seconds) const {
  assert(seconds > 0.0);
  const double rate = options_.long_take_rate_hz;
  const std::size_t frames = static_cast<std::size_t>(std::llround(seconds * rate));
  auto rng = sample_random::stream(options_.seed, kLongStream + 1000003ull * frames);
  char label[64];
  std::snprintf(label, sizeof label, "long_%gs", seconds);
  SampleTake take;
  take.glove = empty_take(rig_, label, frames, rate);
  const Tremor tremor = Tremor::make(rng, options_.tremor_deg);
  MotionSide side(*this);
  // Free motion: hold or move between random postures, smoothly, 0.4 to 2 s per move.
  HandPosture from, to = random_posture(rng);
  double start = 0.0, duration = uniform(rng, 0.4, 2.0);
  for (std::size_t f = 0; f < frames; ++f) {
    const double t = take.glove.times_s[f];
    while (t >= start + duration) {
      from = to;
      to = random_posture(rng);
      start += duration;
      duration = uniform(rng, 0.4, 2.0);
    }
    const double s = smoothstep((t - start) / duration);
    HandPosture p;
    for (int d = 0; d < kDofCount; ++d)
      p.angles_deg[d] = from.angles_deg[d] + s * (to.angles_deg[d] - from.angles_deg[d]);
    p = tremor.add_to(p, t);
    const auto angles = sample_glove::sensor_angles_deg(p, options_.design.cross_coupling);
    const std::vector<double>& approach = side.update(p);
    for (std::size_t c = 0; c < angles.size(); ++c) {
      double value = sample_glove::response(curves_[c], angles[c]);
      if (!approach.empty()) value += hysteresis_offset(c, approach[c]);
      take.glove.channel(c)[f] = sample_glove::quantise(value, options_.glove_noise_counts, rng);
    }
  }
  return take;
}

}  // namespace glovebake
