#include "posing/fit_coupled.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/glove_take.h"
#include "core/hand_template.h"
#include "posing/calibrate.h"
#include "posing/pose.h"
#include "posing/select_completion.h"
#include "tests/posing/coupled_truth.h"

namespace glovebake {
namespace {

std::vector<PostureExample> two_axis_examples(const HandRig& rig, const test::TwoAxisTruth& truth,
                                              int count, std::mt19937& rng) {
  std::vector<PostureExample> out;
  for (int k = 0; k < count; ++k) {
    out.push_back(truth.example(rig, "e" + std::to_string(k), test::random_glove(rng),
                                test::random_placement(rng)));
  }
  return out;
}

// Max over all markers of |posed − truth| (mm), root at the identity.
double pose_error_mm(const HandRig& rig, const CompletionModel& model,
                     const test::TwoAxisTruth& truth, const std::vector<double>& phi) {
  std::vector<RigidMotion> world(rig.segments.size());
  pose_frame(model, phi, world);
  const PostureExample expected = truth.example(rig, "x", phi, Eigen::Isometry3d::Identity());
  double worst = 0.0;
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    for (int m : rig.segments[n].markers) {
      worst =
          std::max(worst, (world[n].apply(rig.reference_mm[m]) - expected.markers_mm[m]).norm());
    }
  }
  return worst;
}

TEST(FitCoupled, CouplesToTheSensorsThatDriveNoSegment) {
  const HandRig rig = test::chain_rig();
  EXPECT_EQ(coupled_sensors(rig), std::vector<int>{2});  // s_spare
  std::mt19937 rng(3);
  const auto examples = two_axis_examples(rig, test::TwoAxisTruth{}, 4, rng);
  const auto tables = example_transforms(rig, examples);
  EXPECT_TRUE(tables[0].coupled_sensors.empty());  // the root
  ASSERT_EQ(tables[1].coupled_sensors, std::vector<int>{2});
  for (std::size_t k = 0; k < examples.size(); ++k) {
    EXPECT_EQ(tables[1].examples[k].coupled_phi, std::vector<double>{examples[k].phi[2]});
  }
}

// The standard 18-segment rig (names only: enough for the candidate lists).
HandRig template_rig() {
  HandRig rig;
  for (std::string_view s : template_sensors()) rig.sensors.emplace_back(s);
  for (const TemplateSegment& t : template_segments()) {
    Segment segment;
    segment.name = std::string(t.name);
    segment.parent = t.parent.empty() ? -1 : rig.find_segment(std::string(t.parent));
    segment.sensor = t.sensor.empty() ? -1 : rig.find_sensor(std::string(t.sensor));
    rig.segments.push_back(segment);
  }
  return rig;
}

std::vector<std::string> candidate_names(const HandRig& rig, const char* segment) {
  std::vector<std::string> out;
  for (int c : coupled_sensors(rig, rig.find_segment(segment))) out.push_back(rig.sensors[c]);
  return out;
}

TEST(FitCoupled, OnTheStandardGloveADigitCouplesToTheSensorsBesideIt) {
  HandRig rig = template_rig();
  using Names = std::vector<std::string>;
  EXPECT_EQ(coupled_sensors(rig).size(), 5u);  // the four abductions and wrist_abd
  EXPECT_EQ(candidate_names(rig, "palm"), Names{"wrist_abd"});
  EXPECT_EQ(candidate_names(rig, "palm_ulnar"), Names{"wrist_abd"});
  EXPECT_EQ(candidate_names(rig, "thumb_meta"), Names{"thumb_index_abd"});
  EXPECT_EQ(candidate_names(rig, "index_prox"), (Names{"thumb_index_abd", "index_middle_abd"}));
  EXPECT_EQ(candidate_names(rig, "middle_dist"), (Names{"index_middle_abd", "middle_ring_abd"}));
  EXPECT_EQ(candidate_names(rig, "little_mid"), Names{"ring_little_abd"});
  // A glove of its own naming: no anatomy to go by, every candidate for every segment.
  rig.sensors[std::size_t(rig.find_sensor("ring_little_abd"))] = "spread_4";
  EXPECT_EQ(coupled_sensors(rig, rig.find_segment("little_mid")), coupled_sensors(rig));
  EXPECT_EQ(coupled_sensors(rig, rig.find_segment("palm")), coupled_sensors(rig));
}

TEST(FitCoupled, ExactTwoAxisRotationIsRecoveredFromTwelveExamples) {
  const HandRig rig = test::chain_rig();
  for (bool outer : {true, false}) {
    SCOPED_TRACE(outer ? "outer" : "inner");
    test::TwoAxisTruth truth;
    truth.outer = outer;
    truth.axis_a = Eigen::Vector3d(0.1, 1.0, 0.2);
    truth.axis_b = Eigen::Vector3d(0.0, 0.3, 1.0);
    std::mt19937 rng(11);
    const auto examples = two_axis_examples(rig, truth, 12, rng);
    const auto tables = example_transforms(rig, examples);
    // The variant of the right order, fitted directly: exact.
    const int variant = outer ? 0 : 1;
    ASSERT_EQ(coupled_variants()[variant].outer, outer);
    const SegmentModel fitted =
        build_candidate_model(tables[1], 0, {CompletionMethod::coupled, variant, {0, -1}});
    ASSERT_EQ(fitted.method(), CompletionMethod::coupled);
    EXPECT_EQ(fitted.coupled()->sensor[0], 2);
    // The coupled method (choice by leave-one-out) and auto both find it and pose within 0.01 mm
    // over new glove vectors inside the examples' range.
    for (CompletionMethod method : {CompletionMethod::coupled, CompletionMethod::automatic}) {
      CalibrateOptions options;
      options.method = method;
      const HandModel model = calibrate(rig, examples, options);
      EXPECT_EQ(model.completion.segments[1].method(), CompletionMethod::coupled);
      EXPECT_EQ(model.completion.segments[1].coupled()->outer, outer);
      std::mt19937 probe(5);
      for (int i = 0; i < 20; ++i) {
        std::vector<double> phi = test::random_glove(probe);
        phi[0] = std::clamp(phi[0], 20.0, 180.0);
        EXPECT_LT(pose_error_mm(rig, model.completion, truth, phi), 0.01) << method_name(method);
      }
    }
  }
}

TEST(FitCoupled, WithoutAVaryingCoupledSensorAutoStaysSingleSensor) {
  const HandRig rig = test::chain_rig();
  test::TwoAxisTruth truth;
  truth.b1 = 0.0;  // the spare sensor reads, the segment does not follow it
  std::mt19937 rng(2);
  std::vector<PostureExample> examples;
  for (int k = 0; k < 10; ++k) {
    std::vector<double> phi = test::random_glove(rng);
    phi[2] = 77.0;  // constant: no information
    examples.push_back(
        truth.example(rig, "e" + std::to_string(k), phi, test::random_placement(rng)));
  }
  const auto tables = example_transforms(rig, examples);
  const std::vector<Eigen::Vector3d> probes = {{50, 0, 0}, {60, 5, 0}, {55, 0, 6}};
  EXPECT_TRUE(std::isinf(select_coupled(tables[1], probes).loo_error_mm));
  const HandModel model = calibrate(rig, examples, {});
  EXPECT_NE(model.completion.segments[1].method(), CompletionMethod::coupled);
}

TEST(FitCoupled, MissingCoupledValuePosesTheExamplesCentre) {
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(4);
  const auto examples = two_axis_examples(rig, test::TwoAxisTruth{}, 12, rng);
  CalibrateOptions options;
  options.method = CompletionMethod::coupled;
  const HandModel model = calibrate(rig, examples, options);
  const SegmentModel& s = model.completion.segments[1];
  ASSERT_EQ(s.method(), CompletionMethod::coupled);
  const double centre = s.coupled()->v_centre[0];
  const LocalMotion missing = complete_segment(s, std::vector<double>{90.0, 10.0, NAN});
  const LocalMotion at_centre = complete_segment(s, std::vector<double>{90.0, 10.0, centre});
  EXPECT_LT(missing.rotation.angularDistance(at_centre.rotation), 1e-12);
  EXPECT_LT((missing.translation_mm - at_centre.translation_mm).norm(), 1e-9);
  // The single-value overload takes the coupled sensor at its centre too.
  const LocalMotion single = complete_segment(s, 90.0);
  EXPECT_LT(single.rotation.angularDistance(at_centre.rotation), 1e-12);
}

TEST(FitCoupled, PoseTakeMatchesPoseFrame) {
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(9);
  const auto examples = two_axis_examples(rig, test::TwoAxisTruth{}, 12, rng);
  for (Extrapolation extrapolation : {Extrapolation::extend, Extrapolation::clamp}) {
    CalibrateOptions options;
    options.extrapolation = extrapolation;
    const HandModel model = calibrate(rig, examples, options);
    ASSERT_EQ(model.completion.segments[1].method(), CompletionMethod::coupled);
    GloveTake take;
    take.name = "t";
    take.sensors = rig.sensors;
    const std::size_t frames = 37;  // two full blocks of 16 and a partial one
    for (std::size_t f = 0; f < frames; ++f) take.times_s.push_back(double(f) / 100.0);
    take.values.resize(3 * frames);
    for (std::size_t f = 0; f < frames; ++f) {
      take.values[0 * frames + f] = -20.0 + 6.5 * double(f);
      take.values[1 * frames + f] = 5.0 * double(f);
      take.values[2 * frames + f] =
          f == 20 ? NAN : 30.0 + 4.0 * double(f);  // one missing coupled value
    }
    const PoseTrack track = pose_take(rig, model.completion, take, 100.0);
    std::vector<RigidMotion> world(3);
    for (std::size_t f = 0; f < frames; ++f) {
      const std::vector<double> phi = {take.values[f], take.values[frames + f],
                                       take.values[2 * frames + f]};
      pose_frame(model.completion, phi, world);
      for (std::size_t n = 0; n < 3; ++n) {
        const RigidMotion& m = track.motions[f * 3 + n];
        EXPECT_LT(m.rotation.angularDistance(world[n].rotation), 1e-12) << f;
        EXPECT_LT((m.translation_mm - world[n].translation_mm).norm(), 1e-9) << f;
      }
    }
  }
}

// A fixed dataset: the two-axis joint with capture-like noise (1° per axis, 0.3 mm markers), 16
// examples; held-out fold: 40 further postures. auto (the default) must not do worse than the
// best single method on it.
TEST(FitCoupled, AutoIsNeverWorseThanTheBestSingleMethodOnAHeldOutFold) {
  const HandRig rig = test::chain_rig();
  const test::TwoAxisTruth truth;
  std::mt19937 rng(21);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<PostureExample> examples;
  for (int k = 0; k < 16; ++k) {
    const std::vector<double> phi = test::random_glove(rng);
    test::TwoAxisTruth captured = truth;  // the marker session is off by about a degree
    captured.a0 += noise(rng) * M_PI / 180.0;
    captured.b0 += noise(rng) * M_PI / 180.0;
    PostureExample e =
        captured.example(rig, "e" + std::to_string(k), phi, test::random_placement(rng));
    for (Eigen::Vector3d& p : e.markers_mm)
      p += 0.3 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    examples.push_back(e);
  }
  std::vector<std::vector<double>> held_out;
  for (int i = 0; i < 40; ++i) held_out.push_back(test::random_glove(rng));
  const auto fold_error = [&](CompletionMethod method) {
    CalibrateOptions options;
    options.method = method;
    const HandModel model = calibrate(rig, examples, options);
    double sum = 0.0;
    for (const auto& phi : held_out) sum += pose_error_mm(rig, model.completion, truth, phi);
    return sum / double(held_out.size());
  };
  const double automatic = fold_error(CompletionMethod::automatic);
  double best_single = INFINITY;
  for (CompletionMethod m :
       {CompletionMethod::idw1, CompletionMethod::idw2, CompletionMethod::linear,
        CompletionMethod::kinematic, CompletionMethod::coupled}) {
    best_single = std::min(best_single, fold_error(m));
  }
  EXPECT_LE(automatic, best_single * (1.0 + 1e-9)) << automatic << " vs " << best_single;
  EXPECT_LT(automatic, 0.5 * fold_error(CompletionMethod::kinematic));  // the coupling pays
}

}  // namespace
}  // namespace glovebake
