#include "posing/example_transforms.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/errors.h"
#include "tests/posing/helpers.h"

namespace glovebake {
namespace {

using test::angle_between;
using test::chain_rig;
using test::parent_centroid;
using test::posed;

struct KnownPose {
  std::vector<Eigen::Quaterniond> q;
  std::vector<Eigen::Vector3d> t;
};

// A flexion with a slide: the motion is not a rotation about any point of the parent.
KnownPose known_pose() {
  KnownPose p;
  p.q = {Eigen::Quaterniond::Identity(),
         Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Eigen::Vector3d(0.1, 0.2, 1).normalized())),
         Eigen::Quaterniond(Eigen::AngleAxisd(0.9, Eigen::Vector3d(0, 0.3, 1).normalized()))};
  p.t = {Eigen::Vector3d::Zero(), Eigen::Vector3d(1.5, -0.7, 0.3), Eigen::Vector3d(-2.0, 0.4, 1.1)};
  return p;
}

Eigen::Isometry3d placement(double angle, const Eigen::Vector3d& shift) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.translate(shift);
  m.rotate(Eigen::AngleAxisd(angle, Eigen::Vector3d(1, -1, 0.5).normalized()));
  return m;
}

TEST(ExampleTransforms, RecoversKnownSlideAboutParentCentroid) {
  const HandRig rig = chain_rig();
  const KnownPose truth = known_pose();
  const PostureExample example{
      "grip", {0.25, 0.75, 9.0}, posed(rig, truth.q, truth.t, placement(1.1, {100, -40, 250})), {}};
  for (int n = 1; n < 3; ++n) {
    const ExampleTransform e = example_transform(rig, n, example);
    EXPECT_EQ(e.name, "grip");
    EXPECT_EQ(e.phi, example.phi[rig.segments[n].sensor]);
    EXPECT_LT(angle_between(e.motion.rotation, truth.q[n]), 1e-9) << "segment " << n;
    EXPECT_LT((e.motion.translation_mm - truth.t[n]).norm(), 1e-9) << "segment " << n;
    EXPECT_LT(e.residual_mm, 1e-9);
    EXPECT_NEAR(e.motion.rotation.norm(), 1.0, 1e-15);
    EXPECT_GE(e.motion.rotation.w(), 0.0);
  }
  // The origin O_n is the parent's reference centroid: the same rotation about the segment's
  // own centroid would need a different t, so check the table's origin explicitly.
  const std::vector<SegmentExamples> tables = example_transforms(rig, std::vector{example});
  ASSERT_EQ(tables.size(), 3u);
  EXPECT_LT((tables[1].origin_mm - Eigen::Vector3d(10, 12.5, 2)).norm(), 1e-12);  // palm centroid
  EXPECT_LT((tables[2].origin_mm - parent_centroid(rig, 2)).norm(), 1e-12);
  EXPECT_EQ(tables[1].sensor, 0);
  EXPECT_EQ(tables[2].sensor, 1);
}

TEST(ExampleTransforms, RootIsIdentity) {
  const HandRig rig = chain_rig();
  const KnownPose truth = known_pose();
  const PostureExample example{
      "grip", {0.25, 0.75, 9.0}, posed(rig, truth.q, truth.t, placement(2.0, {5, 5, 5})), {}};
  const ExampleTransform root = example_transform(rig, 0, example);
  EXPECT_EQ(root.motion.rotation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  EXPECT_EQ(root.motion.translation_mm, Eigen::Vector3d::Zero());
  EXPECT_TRUE(std::isnan(root.phi));
  EXPECT_EQ(root.residual_mm, 0.0);
}

TEST(ExampleTransforms, IndependentOfWherePostureWasCaptured) {
  const HandRig rig = chain_rig();
  const KnownPose truth = known_pose();
  const PostureExample a{
      "a", {0.1, 0.2, 0.0}, posed(rig, truth.q, truth.t, placement(0.3, {0, 0, 0})), {}};
  const PostureExample b{
      "b", {0.1, 0.2, 0.0}, posed(rig, truth.q, truth.t, placement(-2.5, {300, 1, -7})), {}};
  for (int n = 1; n < 3; ++n) {
    const ExampleTransform ea = example_transform(rig, n, a), eb = example_transform(rig, n, b);
    EXPECT_LT(angle_between(ea.motion.rotation, eb.motion.rotation), 1e-9);
    EXPECT_LT((ea.motion.translation_mm - eb.motion.translation_mm).norm(), 1e-9);
  }
}

TEST(ExampleTransforms, ResidualReportsNoiseOnSegmentMarkers) {
  const HandRig rig = chain_rig();
  const KnownPose truth = known_pose();
  PostureExample example{
      "noisy", {0.1, 0.2, 0.0}, posed(rig, truth.q, truth.t, Eigen::Isometry3d::Identity()), {}};
  // Distal markers d0..d2 moved: the distal fit has a residual, the proximal one none.
  example.markers_mm[7] += Eigen::Vector3d(0, 0, 0.5);
  example.markers_mm[8] += Eigen::Vector3d(0, 0, -0.5);
  EXPECT_LT(example_transform(rig, 1, example).residual_mm, 1e-9);
  EXPECT_GT(example_transform(rig, 2, example).residual_mm, 0.05);
}

TEST(ExampleTransforms, MissingMarkerOfAFourMarkerParentIsSkipped) {
  const HandRig rig = chain_rig();
  const KnownPose truth = known_pose();
  PostureExample example{
      "gap", {0.1, 0.2, 0.0}, posed(rig, truth.q, truth.t, placement(0.7, {1, 2, 3})), {}};
  example.markers_mm[3] = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  const ExampleTransform e = example_transform(rig, 1, example);
  EXPECT_LT(angle_between(e.motion.rotation, truth.q[1]), 1e-9);
  EXPECT_LT((e.motion.translation_mm - truth.t[1]).norm(), 1e-9);
}

template <class F>
void expect_input_error(F f, const std::string& source, const std::string& place,
                        const std::string& word) {
  try {
    f();
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), source);
    EXPECT_EQ(e.place(), place);
    EXPECT_NE(e.detail().find(word), std::string::npos) << e.what();
  }
}

TEST(ExampleTransforms, RejectsBadPostures) {
  const HandRig rig = chain_rig();
  const KnownPose truth = known_pose();
  const PostureExample good{
      "p7", {0.1, 0.2, 0.0}, posed(rig, truth.q, truth.t, Eigen::Isometry3d::Identity()), {}};

  PostureExample collinear = good;  // distal markers squashed onto a line
  collinear.markers_mm[8] = 0.5 * (collinear.markers_mm[7] + collinear.markers_mm[9]);
  expect_input_error([&] { example_transform(rig, 2, collinear); }, "p7", "segment distal",
                     "collinear");
  // Read from a file: the error names the marker file and the example.
  collinear.markers_file = "session/p7.trc";
  expect_input_error([&] { example_transform(rig, 2, collinear); }, "session/p7.trc",
                     "example p7, segment distal", "collinear");

  PostureExample coincident = good;  // proximal markers all at one spot: fails as distal's parent
  for (int m : {4, 5, 6}) coincident.markers_mm[m] = Eigen::Vector3d(1, 2, 3);
  expect_input_error([&] { example_transform(rig, 2, coincident); }, "p7", "segment proximal",
                     "coincident");

  PostureExample missing = good;
  missing.markers_mm[9] = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  expect_input_error([&] { example_transform(rig, 2, missing); }, "p7", "segment distal", "only 2");

  PostureExample dropout = good;
  dropout.phi[1] = std::numeric_limits<double>::quiet_NaN();
  expect_input_error([&] { example_transform(rig, 2, dropout); }, "p7", "sensor s_dist",
                     "not finite");
  EXPECT_NO_THROW(example_transform(rig, 1, dropout));  // s_dist does not drive the proximal

  PostureExample short_phi = good;
  short_phi.phi.pop_back();
  expect_input_error([&] { example_transform(rig, 1, short_phi); }, "p7", "", "2 values");

  HandRig bad_rig = rig;  // collinear reference markers: the rig is named
  bad_rig.reference_mm[5] = 0.5 * (bad_rig.reference_mm[4] + bad_rig.reference_mm[6]);
  expect_input_error([&] { example_transform(bad_rig, 1, good); }, "chain", "segment proximal",
                     "collinear");
}

Eigen::Quaterniond about_z(double angle) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
}

TEST(AlignHemisphere, PutsOneSegmentInOneHemisphereWhateverTheInputSigns) {
  std::mt19937 rng(3);
  std::vector<Eigen::Quaterniond> q;
  const Eigen::Quaterniond centre = test::random_rotation(rng);
  for (int i = 0; i < 9; ++i) q.push_back(test::random_rotation(rng, 0.9) * centre);
  std::vector<Eigen::Quaterniond> flipped = q;
  for (std::size_t i = 0; i < q.size(); i += 2) flipped[i].coeffs() = -flipped[i].coeffs();
  align_hemisphere(q);
  align_hemisphere(flipped);
  for (std::size_t i = 0; i < q.size(); ++i) {
    EXPECT_EQ(q[i].coeffs(), flipped[i].coeffs()) << i;
    for (std::size_t j = 0; j < q.size(); ++j) EXPECT_GT(q[i].coeffs().dot(q[j].coeffs()), 0.0);
  }
}

TEST(AlignHemisphere, StaysConsistentAcrossTheHalfTurn) {
  // 170° and 190° about z are 20° apart; a plain w ≥ 0 rule would put them 340° apart.
  std::vector<Eigen::Quaterniond> q = {about_z(170 * M_PI / 180), about_z(190 * M_PI / 180)};
  align_hemisphere(q);
  EXPECT_GT(q[0].coeffs().dot(q[1].coeffs()), 0.98);
  // Small rotations keep w ≥ 0.
  std::vector<Eigen::Quaterniond> small = {about_z(0.3),
                                           Eigen::Quaterniond(-about_z(-0.2).coeffs())};
  align_hemisphere(small);
  EXPECT_GT(small[0].w(), 0.0);
  EXPECT_GT(small[1].w(), 0.0);
}

TEST(ExampleTransforms, TableQuaternionsShareAHemisphere) {
  const HandRig rig = chain_rig();
  std::mt19937 rng(11);
  std::vector<PostureExample> examples;
  for (int k = 0; k < 6; ++k) {
    std::vector<Eigen::Quaterniond> q(3, Eigen::Quaterniond::Identity());
    std::vector<Eigen::Vector3d> t(3, Eigen::Vector3d::Zero());
    for (int n = 1; n < 3; ++n) {
      q[n] = test::random_rotation(rng, 1.2);
      t[n] = test::random_vector(rng, 2.0);
    }
    examples.push_back({"k" + std::to_string(k),
                        {0.1 * k, 0.2 * k, 0.0},
                        posed(rig, q, t, test::random_placement(rng)),
                        {}});
  }
  const std::vector<SegmentExamples> tables = example_transforms(rig, examples);
  for (int n = 1; n < 3; ++n) {
    for (const ExampleTransform& a : tables[n].examples) {
      for (const ExampleTransform& b : tables[n].examples) {
        EXPECT_GT(a.motion.rotation.coeffs().dot(b.motion.rotation.coeffs()), 0.0);
      }
    }
  }
}

}  // namespace
}  // namespace glovebake
