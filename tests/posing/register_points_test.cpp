#include "posing/register_points.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/errors.h"
#include "tests/posing/helpers.h"

namespace glovebake {
namespace {

using test::random_rotation;
using test::random_vector;

const RegisterLabels kLabels{"pose_k", "rig", "segment index2"};

Eigen::Matrix3d rotation_of(const RigidFit& fit) { return fit.motion.rotation.toRotationMatrix(); }

double rms_of(const Eigen::Matrix3d& r, const Eigen::Vector3d& t,
              const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to) {
  double sum = 0.0;
  for (std::size_t i = 0; i < from.size(); ++i) sum += (r * from[i] + t - to[i]).squaredNorm();
  return std::sqrt(sum / from.size());
}

TEST(RegisterPoints, RecoversRandomRigidMotions) {
  std::mt19937 rng(1234);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 3 + trial % 6;
    const Eigen::Matrix3d r = random_rotation(rng).toRotationMatrix();
    const Eigen::Vector3d t = random_vector(rng, 500.0);
    std::vector<Eigen::Vector3d> from, to;
    for (int i = 0; i < n; ++i) {
      from.push_back(random_vector(rng, 30.0));
      to.push_back(r * from.back() + t);
    }
    const RigidFit fit = register_points(from, to, kLabels);
    EXPECT_LT((rotation_of(fit) - r).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
    EXPECT_LT((fit.motion.translation_mm - t).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
    EXPECT_LT(fit.rms_mm, 1e-9);
    EXPECT_EQ(fit.point_count, n);
    EXPECT_NEAR(fit.motion.rotation.norm(), 1.0, 1e-15);
  }
}

TEST(RegisterPoints, SaddleOffsetsGiveExactResidualAndIdentity) {
  // ±δ out of plane on alternate corners of a square cancels in the cross-covariance, so the
  // best motion stays the identity and the rms is exactly δ.
  const double delta = 0.37;
  const std::vector<Eigen::Vector3d> from = {
      {10, 10, 0}, {-10, 10, 0}, {-10, -10, 0}, {10, -10, 0}};
  std::vector<Eigen::Vector3d> to = from;
  for (int i = 0; i < 4; ++i) to[i].z() = (i % 2 ? -delta : delta);
  const RigidFit fit = register_points(from, to, kLabels);
  EXPECT_LT((rotation_of(fit) - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(fit.motion.translation_mm.norm(), 1e-12);
  EXPECT_NEAR(fit.rms_mm, delta, 1e-12);
}

TEST(RegisterPoints, NoisyResidualMatchesNoiseLevel) {
  // Gaussian noise σ per coordinate, N points, 6 fitted parameters:
  // E[Σ|residual|²] = (3N − 6) σ², so rms ≈ σ √((3N − 6)/N).
  std::mt19937 rng(99);
  std::normal_distribution<double> noise(0.0, 0.5);
  const int n = 2000;
  const Eigen::Matrix3d r = random_rotation(rng).toRotationMatrix();
  const Eigen::Vector3d t = random_vector(rng, 100.0);
  std::vector<Eigen::Vector3d> from, to;
  for (int i = 0; i < n; ++i) {
    from.push_back(random_vector(rng, 40.0));
    to.push_back(r * from.back() + t + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  const RigidFit fit = register_points(from, to, kLabels);
  const double expected = 0.5 * std::sqrt((3.0 * n - 6.0) / n);
  EXPECT_NEAR(fit.rms_mm, expected, 0.03 * expected);
  EXPECT_LT(fit.motion.rotation.angularDistance(Eigen::Quaterniond(r)), 2e-3);
  // The reported rms is the rms of the returned motion.
  EXPECT_NEAR(fit.rms_mm, rms_of(rotation_of(fit), fit.motion.translation_mm, from, to), 1e-12);
}

TEST(RegisterPoints, PlanarMirrorImageIsAHalfTurn) {
  // Three points always lie in a plane; mirroring x → −x equals the half turn about y there.
  // An unguarded SVD would return the reflection diag(−1, 1, 1).
  const std::vector<Eigen::Vector3d> from = {{5, 0, 0}, {20, 3, 0}, {7, 15, 0}};
  std::vector<Eigen::Vector3d> to = from;
  for (Eigen::Vector3d& p : to) p.x() = -p.x();
  const RigidFit fit = register_points(from, to, kLabels);
  const Eigen::Matrix3d half_turn = Eigen::Vector3d(-1, 1, -1).asDiagonal();
  EXPECT_LT((rotation_of(fit) - half_turn).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(fit.rms_mm, 1e-12);
}

TEST(RegisterPoints, SolidMirrorImageGivesBestProperRotation) {
  const std::vector<Eigen::Vector3d> from = {
      {0, 0, 0}, {30, 0, 0}, {0, 20, 0}, {0, 0, 10}, {8, 9, 7}};
  std::vector<Eigen::Vector3d> to = from;
  for (Eigen::Vector3d& p : to) p.x() = -p.x();
  const RigidFit fit = register_points(from, to, kLabels);
  EXPECT_NEAR(fit.motion.rotation.norm(), 1.0, 1e-15);
  EXPECT_GT(fit.rms_mm, 1.0);  // a mirror image of a solid cannot be matched
  // Locally optimal: small rotations of the answer do not reduce the rms.
  std::mt19937 rng(5);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d r = random_rotation(rng, 0.05).toRotationMatrix() * rotation_of(fit);
    Eigen::Vector3d c_from = Eigen::Vector3d::Zero(), c_to = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < from.size(); ++j) {
      c_from += from[j] / from.size();
      c_to += to[j] / from.size();
    }
    EXPECT_GE(rms_of(r, c_to - r * c_from, from, to), fit.rms_mm - 1e-12);
  }
}

TEST(RegisterPoints, SkipsMissingMarkers) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(4, -5, 6);
  const std::vector<Eigen::Vector3d> from = {{0, 0, 0}, {30, 0, 0}, {0, 20, 0}, {1, 2, 9}};
  std::vector<Eigen::Vector3d> to;
  for (const Eigen::Vector3d& p : from) to.push_back(r * p + t);
  to[3] = Eigen::Vector3d(1e6, 1e6, 1e6);  // an outlier, but its `from` is missing below
  std::vector<Eigen::Vector3d> from_missing = from;
  from_missing[3] = Eigen::Vector3d::Constant(nan);
  const RigidFit fit = register_points(from_missing, to, kLabels);
  EXPECT_EQ(fit.point_count, 3);
  EXPECT_LT((rotation_of(fit) - r).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(fit.rms_mm, 1e-12);

  std::vector<Eigen::Vector3d> to_missing = to;
  to_missing[0] = Eigen::Vector3d::Constant(nan);
  try {
    register_points(from_missing, to_missing, kLabels);
    FAIL() << "two pairs accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "pose_k");
    EXPECT_EQ(e.place(), "segment index2");
    EXPECT_NE(e.detail().find("only 2"), std::string::npos) << e.what();
  }
}

void expect_rejected(const std::vector<Eigen::Vector3d>& from,
                     const std::vector<Eigen::Vector3d>& to, const std::string& source,
                     const std::string& word) {
  try {
    register_points(from, to, kLabels);
    FAIL() << "degenerate set accepted (" << word << ")";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), source);
    EXPECT_EQ(e.place(), "segment index2");
    EXPECT_NE(e.detail().find(word), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(source + ":segment index2: markers are ", 0), 0u)
        << e.what();
  }
}

TEST(RegisterPoints, RejectsCoincidentAndCollinearSets) {
  const std::vector<Eigen::Vector3d> good = {{0, 0, 0}, {30, 0, 0}, {0, 20, 0}};
  const std::vector<Eigen::Vector3d> same = {{7, 8, 9}, {7, 8, 9}, {7, 8, 9}};
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {10, 10, 10}, {25, 25, 25}, {-5, -5, -5}};
  const std::vector<Eigen::Vector3d> two_places = {{0, 0, 0}, {10, 0, 0}, {10, 0, 0}};
  // 0.05 mm off a 30 mm line: σ₂/σ₁ ≈ 0.002, below the 1 % limit.
  const std::vector<Eigen::Vector3d> nearly = {{0, 0, 0}, {15, 0.05, 0}, {30, 0, 0}};
  const std::vector<Eigen::Vector3d> bent = {{0, 0, 0}, {15, 3, 0}, {30, 0, 0}};
  expect_rejected(same, good, "pose_k", "coincident");
  expect_rejected(line, {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}}, "pose_k", "collinear");
  expect_rejected(two_places, good, "pose_k", "collinear");
  expect_rejected(nearly, good, "pose_k", "collinear");
  expect_rejected(good, same, "rig", "coincident");  // the `to` set is named by to_source
  EXPECT_NO_THROW(register_points(bent, good, kLabels));
}

}  // namespace
}  // namespace glovebake
