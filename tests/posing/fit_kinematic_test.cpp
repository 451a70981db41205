#include "posing/fit_kinematic.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "posing/calibrate.h"
#include "posing/pose.h"
#include "posing/select_completion.h"
#include "tests/posing/hinge_truth.h"

namespace glovebake {
namespace {

// Max over the segment's reference markers of |completed motion − truth| (mm).
double marker_error_mm(const HandRig& rig, int n, const LocalMotion& m, const Eigen::Quaterniond& q,
                       const Eigen::Vector3d& t) {
  const Eigen::Vector3d origin = test::parent_centroid(rig, n);
  double worst = 0.0;
  for (int k : rig.segments[n].markers) {
    const Eigen::Vector3d p = rig.reference_mm[k] - origin;
    worst = std::max(worst, (m.rotation * p + m.translation_mm - (q * p + t)).norm());
  }
  return worst;
}

std::vector<PostureExample> hinge_examples(const HandRig& rig, const test::HingeTruth& h,
                                           const std::vector<double>& phis, std::mt19937& rng) {
  std::vector<PostureExample> out;
  for (std::size_t k = 0; k < phis.size(); ++k) {
    out.push_back(test::hinge_example(rig, h, "e" + std::to_string(k),
                                      {phis[k], 200.0 - phis[k], 0.0},
                                      test::random_placement(rng)));
  }
  return out;
}

TEST(FitKinematic, ExactHingeWithSlideIsRecoveredFromEightExamples) {
  const HandRig rig = test::chain_rig();
  for (bool curved : {false, true}) {
    SCOPED_TRACE(curved ? "angle quadratic in phi, slide linear in angle"
                        : "angle linear in phi, slide quadratic in angle");
    std::mt19937 rng(curved ? 5 : 4);
    test::HingeTruth h = test::hinge_truth(rig, rng, curved);
    if (curved) {
      for (auto& v : h.v2) v.setZero();  // keep the slide inside the model's quadratic in φ
    }
    const std::vector<double> phis = {0.0, 23.0, 61.0, 80.0, 110.0, 142.0, 171.0, 200.0};
    CalibrateOptions options;
    options.method = CompletionMethod::kinematic;
    const HandModel model = calibrate(rig, hinge_examples(rig, h, phis, rng), options);
    for (int n = 1; n < 3; ++n) {
      ASSERT_EQ(model.completion.segments[n].method(), CompletionMethod::kinematic);
      double worst = 0.0;
      for (double phi = 1.5; phi < 200.0; phi += 3.9) {  // unseen values across the range
        const double x = n == 1 ? phi : 200.0 - phi;
        worst = std::max(worst,
                         marker_error_mm(rig, n, complete_segment(model.completion.segments[n], x),
                                         h.q(n, x), h.t(rig, n, x)));
      }
      EXPECT_LT(worst, 0.01) << "segment " << n;
    }
  }
}

TEST(FitKinematic, NegatedQuaternionsGiveTheSameCompletion) {
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(11);
  const test::HingeTruth h = test::hinge_truth(rig, rng, true);
  std::vector<PostureExample> examples =
      hinge_examples(rig, h, {0, 30, 55, 90, 120, 160, 200}, rng);
  const std::vector<SegmentExamples> tables = example_transforms(rig, examples);
  std::vector<SegmentExamples> flipped = tables;
  for (SegmentExamples& t : flipped) {
    for (std::size_t k = 0; k < t.examples.size(); k += 2)
      t.examples[k].motion.rotation.coeffs() *= -1.0;
  }
  for (CompletionMethod method : {CompletionMethod::kinematic, CompletionMethod::automatic}) {
    const CompletionModel a = build_completion_model(rig, tables, method);
    const CompletionModel b = build_completion_model(rig, flipped, method);
    for (int n = 1; n < 3; ++n) {
      for (double phi : {-20.0, 0.0, 42.0, 130.0, 250.0}) {
        const LocalMotion ma = complete_segment(a.segments[n], phi),
                          mb = complete_segment(b.segments[n], phi);
        EXPECT_LT(std::min((ma.rotation.coeffs() - mb.rotation.coeffs()).norm(),
                           (ma.rotation.coeffs() + mb.rotation.coeffs()).norm()),
                  1e-12)
            << method_name(method) << " segment " << n << " at " << phi;
        EXPECT_LT((ma.translation_mm - mb.translation_mm).norm(), 1e-9);
      }
    }
  }
}

TEST(FitKinematic, ExtrapolationClampHoldsAndExtendTurnsAtTheMeanRateWithTheSlideHeld) {
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(3);
  const test::HingeTruth h = test::hinge_truth(rig, rng, true);
  const std::vector<SegmentExamples> tables =
      example_transforms(rig, hinge_examples(rig, h, {10, 40, 70, 100, 130, 160, 190}, rng));
  const SegmentModel clamp =
      build_candidate_model(tables[1], 0, {CompletionMethod::kinematic, 1}, Extrapolation::clamp);
  const SegmentModel extend =
      build_candidate_model(tables[1], 0, {CompletionMethod::kinematic, 1}, Extrapolation::extend);
  EXPECT_EQ(clamp.phi_min, 10.0);
  EXPECT_EQ(clamp.phi_max, 190.0);
  for (double beyond : {191.0, 260.0}) {
    EXPECT_LT((complete_segment(clamp, beyond).translation_mm -
               complete_segment(clamp, 190.0).translation_mm)
                  .norm(),
              1e-12);
  }
  EXPECT_LT(
      (complete_segment(clamp, -50.0).translation_mm - complete_segment(clamp, 10.0).translation_mm)
          .norm(),
      1e-12);
  // Inside the range both agree; outside, extend turns at a constant rate about one axis.
  EXPECT_LT(
      (complete_segment(clamp, 77.0).translation_mm - complete_segment(extend, 77.0).translation_mm)
          .norm(),
      1e-12);
  const Eigen::Quaterniond q0 = complete_segment(extend, 190.0).rotation,
                           q1 = complete_segment(extend, 220.0).rotation,
                           q2 = complete_segment(extend, 250.0).rotation;
  const Eigen::Quaterniond step1 = q1 * q0.conjugate(), step2 = q2 * q1.conjugate();
  EXPECT_LT(step1.angularDistance(step2), 1e-9);
  EXPECT_GT(step1.angularDistance(Eigen::Quaterniond::Identity()), 0.05);  // it does keep turning
  // At the joint's mean rate over the range (the chord of its one-axis curve), not the end
  // tangent: 30 units of φ turn 30/180 of the turn from φ = 10 to 190 ...
  const Eigen::Quaterniond q_start = complete_segment(extend, 10.0).rotation;
  EXPECT_NEAR(step1.angularDistance(Eigen::Quaterniond::Identity()),
              30.0 / 180.0 * q0.angularDistance(q_start), 1e-9);
  // ... about the fitted centre, whose image the held slide keeps where the range's end put it.
  const Eigen::Vector3d centre = std::get<KinematicModel>(extend.fit).centre_mm;
  const auto image = [&](double phi) {
    const LocalMotion m = complete_segment(extend, phi);
    return Eigen::Vector3d(m.rotation * centre + m.translation_mm);
  };
  EXPECT_LT((image(250.0) - image(190.0)).norm(), 1e-9);
  EXPECT_LT((image(-60.0) - image(10.0)).norm(), 1e-9);
  EXPECT_GT((image(190.0) - image(100.0)).norm(), 0.1);  // inside the range it slides
}

TEST(FitKinematic, PoseTakeEqualsPoseFrameForTheNewMethods) {
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(8);
  const test::HingeTruth h = test::hinge_truth(rig, rng, false);
  const std::vector<PostureExample> examples =
      hinge_examples(rig, h, {0, 40, 80, 120, 160, 200}, rng);
  GloveTake take;
  take.name = "take";
  take.sensors = rig.sensors;
  const std::size_t frames = 37;  // two full blocks and a partial one
  for (std::size_t f = 0; f < frames; ++f) take.times_s.push_back(double(f) / 30.0);
  take.values.resize(frames * rig.sensors.size());
  for (std::size_t f = 0; f < frames; ++f) {
    take.channel(0)[f] = -30.0 + 7.0 * double(f);
    take.channel(1)[f] = 210.0 - 5.0 * double(f);
    take.channel(2)[f] = 0.0;
  }
  for (CompletionMethod method : {CompletionMethod::kinematic, CompletionMethod::automatic}) {
    for (Extrapolation e : {Extrapolation::extend, Extrapolation::clamp}) {
      CalibrateOptions options;
      options.method = method;
      options.extrapolation = e;
      const HandModel model = calibrate(rig, examples, options);
      const PoseTrack track = pose_take(rig, model.completion, take, 30.0);
      std::vector<RigidMotion> world(rig.segments.size());
      for (std::size_t f = 0; f < frames; ++f) {
        const std::vector<double> phi = {take.at(f, 0), take.at(f, 1), take.at(f, 2)};
        pose_frame(model.completion, phi, world);
        for (std::size_t n = 0; n < rig.segments.size(); ++n) {
          EXPECT_LT((track.at(f, n).translation_mm - world[n].translation_mm).norm(), 1e-9);
          EXPECT_LT(track.at(f, n).rotation.angularDistance(world[n].rotation), 1e-12);
        }
      }
    }
  }
}

TEST(FitKinematic, MethodNamesRoundTrip) {
  for (CompletionMethod m : {CompletionMethod::kinematic, CompletionMethod::automatic}) {
    EXPECT_EQ(parse_completion_method(method_name(m)), m);
  }
  EXPECT_EQ(method_name(CompletionMethod::automatic), "auto");
  EXPECT_EQ(parse_extrapolation("clamp"), Extrapolation::clamp);
  EXPECT_EQ(parse_extrapolation(extrapolation_name(Extrapolation::extend)), Extrapolation::extend);
  EXPECT_FALSE(parse_extrapolation("wrap").has_value());
}

}  // namespace
}  // namespace glovebake
