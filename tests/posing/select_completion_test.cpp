#include "posing/select_completion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "evaluation/evaluate.h"
#include "posing/calibrate.h"
#include "tests/posing/hinge_truth.h"

namespace glovebake {
namespace {

// Noisy capture of a hinge-with-slide chain: markers jittered by 0.3 mm (sd), and every
// example's joint reproduced ±2° differently, as a marker session does.
std::vector<PostureExample> noisy_examples(const HandRig& rig, const test::HingeTruth& h, int count,
                                           std::mt19937& rng) {
  std::uniform_real_distribution<double> phi(0.0, 200.0);
  std::normal_distribution<double> noise(0.0, 0.3), reproduction(0.0, 0.035);
  std::vector<PostureExample> out;
  for (int k = 0; k < count; ++k) {
    const double a = phi(rng), b = phi(rng);
    PostureExample e =
        test::hinge_example(rig, h, "e" + std::to_string(k), {a, b, 0.0},
                            test::random_placement(rng), 1 + k % 2, reproduction(rng));
    for (Eigen::Vector3d& p : e.markers_mm)
      p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    out.push_back(e);
  }
  return out;
}

TEST(SelectCompletion, AutoIsNoWorseThanTheBestSingleMethodOnTheHeldOutFold) {
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(17);
  const test::HingeTruth h = test::hinge_truth(rig, rng, true);
  const std::vector<PostureExample> all = noisy_examples(rig, h, 28, rng);
  const std::vector<PostureExample> fit(all.begin(), all.begin() + 16),
      held(all.begin() + 16, all.end());
  EvaluateOptions options;
  options.methods = {CompletionMethod::idw1, CompletionMethod::idw2, CompletionMethod::linear,
                     CompletionMethod::kinematic, CompletionMethod::automatic};
  const std::vector<MethodEvaluation> result = evaluate(rig, fit, held, options);
  const double automatic = result[4].error.mean_mm;
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_LE(automatic, result[i].error.mean_mm + 1e-9) << method_name(result[i].method);
  }
  EXPECT_LT(automatic,
            0.8 * result[2].error.mean_mm);  // and clearly better than the paper's best here
}

TEST(SelectCompletion, LeaveOneOutErrorsOfExactDataVanishForTheKinematicModel) {
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(2);
  const test::HingeTruth h = test::hinge_truth(rig, rng, false);
  std::vector<PostureExample> examples;
  for (double phi : {0.0, 35.0, 70.0, 100.0, 150.0, 180.0, 200.0}) {
    examples.push_back(
        test::hinge_example(rig, h, "e", {phi, phi, 0.0}, test::random_placement(rng)));
  }
  const std::vector<SegmentExamples> tables = example_transforms(rig, examples);
  const std::vector<Eigen::Vector3d> probes = {rig.reference_mm[4], rig.reference_mm[5],
                                               rig.reference_mm[6]};
  const std::vector<double> kinematic =
      leave_one_out_errors(tables[1], {CompletionMethod::kinematic, 3}, probes);
  const std::vector<double> linear =
      leave_one_out_errors(tables[1], {CompletionMethod::linear, -1}, probes);
  for (std::size_t k = 1; k + 1 < kinematic.size();
       ++k) {  // the ends extrapolate the slide's curve
    EXPECT_LT(kinematic[k], 1e-3) << k;
  }
  double linear_sum = 0.0;
  for (double e : linear) linear_sum += e;
  EXPECT_GT(linear_sum, 1.0);
  // A weight-0 example gets no error and does not count.
  SegmentExamples table = tables[1];
  table.examples[2].weight = 0.0;
  EXPECT_TRUE(std::isnan(leave_one_out_errors(table, {CompletionMethod::linear, -1}, probes)[2]));
}

TEST(SelectCompletion, MotionDistanceIsTheRmsOverProbes) {
  LocalMotion a, b;
  b.translation_mm = Eigen::Vector3d(3, 4, 0);
  const std::vector<Eigen::Vector3d> probes = {{0, 0, 0}, {10, 0, 0}};
  EXPECT_DOUBLE_EQ(motion_distance_mm(a, b, Eigen::Vector3d::Zero(), probes), 5.0);
  b = {Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ())),
       Eigen::Vector3d::Zero()};
  // Probe at the origin does not move, the one 10 mm away moves 20 mm: rms = sqrt(400 / 2).
  EXPECT_NEAR(motion_distance_mm(a, b, Eigen::Vector3d::Zero(), probes), std::sqrt(200.0), 1e-12);
}

}  // namespace
}  // namespace glovebake
