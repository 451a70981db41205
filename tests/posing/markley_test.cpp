// The Markley-blended idw methods: known answers about one axis (the circular mean of the
// angles), blindness to the signs of the examples' quaternions, exact hits.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

#include "posing/complete.h"
#include "posing/example_transforms.h"

namespace glovebake {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

SegmentExamples about_z(const std::vector<double>& phi, const std::vector<double>& angle_deg) {
  SegmentExamples table;
  table.sensor = 0;
  for (std::size_t k = 0; k < phi.size(); ++k) {
    ExampleTransform e;
    e.name = "e" + std::to_string(k);
    e.phi = phi[k];
    e.motion.rotation =
        Eigen::Quaterniond(Eigen::AngleAxisd(angle_deg[k] * kDeg, Eigen::Vector3d::UnitZ()));
    e.motion.translation_mm = Eigen::Vector3d(double(k), 2.0 * double(k), 0.0);
    table.examples.push_back(e);
  }
  return table;
}

double angle_about_z(const Eigen::Quaterniond& q) { return 2.0 * std::atan2(q.z(), q.w()); }

TEST(Markley, AboutOneAxisItIsTheCircularMeanOfTheAngles) {
  // Widely spread angles, where the normalised component sum is not the circular mean.
  const std::vector<double> phi = {0.0, 40.0, 100.0};
  const std::vector<double> angles = {10.0, 80.0, 170.0};
  const SegmentExamples table = about_z(phi, angles);
  for (CompletionMethod method : {CompletionMethod::markley1, CompletionMethod::markley2}) {
    const SegmentModel model = build_segment_model(table, -1, method);
    for (double phi_s : {5.0, 30.0, 55.0, 90.0, 130.0}) {
      double s = 0, c = 0, wt = 0;
      Eigen::Vector3d t = Eigen::Vector3d::Zero();
      for (std::size_t k = 0; k < phi.size(); ++k) {
        const double d = std::fabs(phi_s - phi[k]);
        const double w = method == CompletionMethod::markley1 ? 1.0 / d : 1.0 / (d * d);
        s += w * std::sin(angles[k] * kDeg);
        c += w * std::cos(angles[k] * kDeg);
        t += w * table.examples[k].motion.translation_mm;
        wt += w;
      }
      const LocalMotion got = complete_segment(model, phi_s);
      EXPECT_NEAR(angle_about_z(got.rotation), std::atan2(s, c), 1e-9)
          << method_name(method) << " at " << phi_s;
      EXPECT_NEAR((got.rotation.vec() - got.rotation.vec().z() * Eigen::Vector3d::UnitZ()).norm(),
                  0.0, 1e-12);
      EXPECT_LT((got.translation_mm - t / wt).norm(), 1e-9);
    }
  }
}

TEST(Markley, SignsOfTheExamplesQuaternionsDoNotMatter) {
  const SegmentExamples table = about_z({0.0, 30.0, 60.0, 90.0}, {0.0, 60.0, 120.0, 175.0});
  SegmentExamples flipped = table;
  flipped.examples[1].motion.rotation.coeffs() *= -1.0;
  flipped.examples[3].motion.rotation.coeffs() *= -1.0;
  const SegmentModel a = build_segment_model(table, -1, CompletionMethod::markley2);
  const SegmentModel b = build_segment_model(flipped, -1, CompletionMethod::markley2);
  for (double phi_s = -20.0; phi_s <= 110.0; phi_s += 3.7) {
    const LocalMotion qa = complete_segment(a, phi_s), qb = complete_segment(b, phi_s);
    EXPECT_NEAR(std::abs(qa.rotation.dot(qb.rotation)), 1.0, 1e-12) << phi_s;
  }
}

TEST(Markley, AnExamplesOwnSensorValueGivesThatExample) {
  const SegmentExamples table = about_z({0.0, 30.0, 60.0}, {5.0, 45.0, 90.0});
  const SegmentModel model = build_segment_model(table, -1, CompletionMethod::markley1);
  for (const ExampleTransform& e : table.examples) {
    const LocalMotion got = complete_segment(model, e.phi);
    EXPECT_NEAR(std::abs(got.rotation.dot(e.motion.rotation)), 1.0, 1e-12);
    EXPECT_LT((got.translation_mm - e.motion.translation_mm).norm(), 1e-12);
  }
  EXPECT_EQ(parse_completion_method("markley1"), CompletionMethod::markley1);
  EXPECT_EQ(method_name(CompletionMethod::markley2), "markley2");
}

}  // namespace
}  // namespace glovebake
