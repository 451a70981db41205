#include "core/node_local.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace glovebake {
namespace {

Eigen::Quaterniond random_unit(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  return q.normalized();
}

Eigen::Vector3d random_mm(std::mt19937& rng) {
  std::uniform_real_distribution<double> mm(-200.0, 200.0);
  return {mm(rng), mm(rng), mm(rng)};
}

using node_local::eigen;
using node_local::plain;

// The node's world transform W = M · Translation(pivot) as an Eigen isometry.
Eigen::Isometry3d node_world(const Eigen::Quaterniond& q, const Eigen::Vector3d& t_mm,
                             const Eigen::Vector3d& pivot_mm) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.linear() = q.normalized().toRotationMatrix();
  m.translation() = t_mm;
  return m * Eigen::Translation3d(pivot_mm);
}

TEST(NodeLocal, WorldAndLocalAreTheNodeTransformsOfTheMotions) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 100; ++trial) {
    // Rotations a little off unit length, as posed motions may be (within 1e-6).
    const Eigen::Quaterniond qp(random_unit(rng).coeffs() * (1.0 + 1e-7));
    const Eigen::Quaterniond qn(random_unit(rng).coeffs() * (1.0 - 1e-7));
    const Eigen::Vector3d tp = random_mm(rng), tn = random_mm(rng);
    const Eigen::Vector3d pivot_p = random_mm(rng), pivot_n = random_mm(rng);

    const node_local::Node parent = node_local::world(plain(qp), plain(tp), plain(pivot_p));
    const node_local::Node node = node_local::world(plain(qn), plain(tn), plain(pivot_n));
    const node_local::Node local = node_local::local(parent, node);

    const Eigen::Isometry3d wp = node_world(qp, tp, pivot_p), wn = node_world(qn, tn, pivot_n);
    EXPECT_LT((eigen(node.origin_mm) - wn.translation()).norm(), 1e-12) << trial;
    EXPECT_NEAR(eigen(node.rotation).norm(), 1.0, 1e-15);
    EXPECT_LT((eigen(node.rotation).toRotationMatrix() - wn.linear()).cwiseAbs().maxCoeff(), 1e-14);

    const Eigen::Isometry3d expected = wp.inverse() * wn;
    EXPECT_NEAR(eigen(local.rotation).norm(), 1.0, 1e-15);  // unit to rounding
    EXPECT_LT((eigen(local.rotation).toRotationMatrix() - expected.linear()).cwiseAbs().maxCoeff(),
              1e-14)
        << trial;
    EXPECT_LT((eigen(local.origin_mm) - expected.translation()).norm(), 1e-11) << trial;
  }
}

TEST(NodeLocal, AQuarterTurnParentGivesTheKnownLocalTranslation) {
  // Parent turned 90° about z at the origin, child at (0, 10, 0) in the world with the same
  // rotation: locally it is unrotated, 10 mm along the parent's x.
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const node_local::Node parent{plain(turn), {0, 0, 0}};
  const node_local::Node child{plain(turn), {0, 10, 0}};
  const node_local::Node local = node_local::local(parent, child);
  EXPECT_NEAR(local.rotation.w, 1.0, 1e-15);
  EXPECT_NEAR(local.rotation.x, 0.0, 1e-15);
  EXPECT_NEAR(local.rotation.y, 0.0, 1e-15);
  EXPECT_NEAR(local.rotation.z, 0.0, 1e-15);
  EXPECT_NEAR(local.origin_mm.x, 10.0, 1e-14);
  EXPECT_NEAR(local.origin_mm.y, 0.0, 1e-14);
  EXPECT_NEAR(local.origin_mm.z, 0.0, 1e-14);
}

}  // namespace
}  // namespace glovebake
