#include "posing/complete.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "tests/posing/helpers.h"

namespace glovebake {
namespace {

using test::random_rotation;
using test::random_vector;

struct Row {
  double phi;
  Eigen::Quaterniond q;
  Eigen::Vector3d t;
};

SegmentExamples make_table(const std::vector<Row>& rows, int sensor = 0) {
  SegmentExamples table;
  table.sensor = sensor;
  table.origin_mm = Eigen::Vector3d(1, 2, 3);
  int k = 0;
  for (const Row& r : rows) {
    ExampleTransform e;
    e.name = "k" + std::to_string(k++);
    e.phi = r.phi;
    e.motion.rotation = r.q;
    e.motion.translation_mm = r.t;
    table.examples.push_back(e);
  }
  return table;
}

Eigen::Quaterniond from_vector(const Eigen::Vector4d& v) { return {v[0], v[1], v[2], v[3]}; }

// Same rotation, sign-blind, to `tol` in the coefficients.
void expect_same_rotation(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double tol) {
  const double d = std::min((a.coeffs() - b.coeffs()).cwiseAbs().maxCoeff(),
                            (a.coeffs() + b.coeffs()).cwiseAbs().maxCoeff());
  EXPECT_LE(d, tol) << "a = " << a.coeffs().transpose() << ", b = " << b.coeffs().transpose();
}

TEST(Complete, LinearReproducesExactlyLinearComponents) {
  std::mt19937 rng(21);
  const Eigen::Vector4d a(0.1, -0.2, 0.05, 0.3), b(0.9, 0.1, -0.2, 0.05);
  const Eigen::Vector3d c(2.0, -1.0, 0.5), d(-3.0, 4.0, 1.0);
  std::vector<Row> rows;
  for (double phi : {0.1, 0.35, 0.4, 0.8, 1.3})
    rows.push_back({phi, from_vector(a * phi + b), c * phi + d});
  const SegmentModel model = build_segment_model(make_table(rows), 0, CompletionMethod::linear);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(std::get<LinearModel>(model.fit).slope[i], a[i], 1e-12);
    EXPECT_NEAR(std::get<LinearModel>(model.fit).intercept[i], b[i], 1e-12);
  }
  for (double phi : {-0.5, 0.0, 0.22, 0.6, 1.0, 2.5}) {  // unseen, inside and outside the range
    const LocalMotion m = complete_segment(model, phi);
    expect_same_rotation(m.rotation, from_vector((a * phi + b).normalized()), 1e-12);
    EXPECT_LT((m.translation_mm - (c * phi + d)).norm(), 1e-9);
    EXPECT_NEAR(m.rotation.norm(), 1.0, 1e-15);
  }
}

TEST(Complete, LinearDegenerateCasesGiveTheMean) {
  const Eigen::Quaterniond q1 =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));
  const Eigen::Quaterniond q2 =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()));
  const SegmentModel same_phi = build_segment_model(
      make_table({{0.5, q1, {1, 0, 0}}, {0.5, q2, {3, 0, 0}}}), 0, CompletionMethod::linear);
  for (double phi : {-10.0, 0.5, 7.0}) {
    const LocalMotion m = complete_segment(same_phi, phi);
    expect_same_rotation(
        m.rotation, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())), 1e-15);
    EXPECT_LT((m.translation_mm - Eigen::Vector3d(2, 0, 0)).norm(), 1e-15);
  }
  const SegmentModel single =
      build_segment_model(make_table({{0.5, q2, {3, 1, 2}}}), 0, CompletionMethod::linear);
  for (double phi : {-10.0, 0.5, 7.0}) {
    const LocalMotion m = complete_segment(single, phi);
    expect_same_rotation(m.rotation, q2, 1e-15);
    EXPECT_EQ(m.translation_mm, Eigen::Vector3d(3, 1, 2));
  }
}

std::vector<Row> random_rows(std::mt19937& rng, const std::vector<double>& phis) {
  std::vector<Row> rows;
  for (double phi : phis) rows.push_back({phi, random_rotation(rng, 1.0), random_vector(rng, 5.0)});
  return rows;
}

TEST(Complete, IdwExactHitReturnsThatExample) {
  std::mt19937 rng(8);
  const std::vector<Row> rows = random_rows(rng, {0.9, 0.1, 0.5, 0.3});  // unsorted on purpose
  for (CompletionMethod method : {CompletionMethod::idw1, CompletionMethod::idw2}) {
    const SegmentModel model = build_segment_model(make_table(rows), 0, method);
    for (const Row& r : rows) {
      const LocalMotion m = complete_segment(model, r.phi);
      expect_same_rotation(m.rotation, r.q, 1e-15);
      EXPECT_LT((m.translation_mm - r.t).cwiseAbs().maxCoeff(), 1e-15);
    }
  }
}

TEST(Complete, IdwNearHitDoesNotOverflow) {
  std::mt19937 rng(9);
  const std::vector<Row> rows = random_rows(rng, {0.2, 0.6});
  for (CompletionMethod method : {CompletionMethod::idw1, CompletionMethod::idw2}) {
    const SegmentModel model = build_segment_model(make_table(rows), 0, method);
    const LocalMotion m = complete_segment(model, 0.6 + 1e-15);  // 1/d² ≈ 1e30, (d/d_min)² fine
    ASSERT_TRUE(m.translation_mm.allFinite());
    expect_same_rotation(m.rotation, rows[1].q, 1e-12);
    EXPECT_LT((m.translation_mm - rows[1].t).norm(), 1e-12);
    const SegmentModel tiny = build_segment_model(
        make_table({{0.0, rows[0].q, rows[0].t}, {1e-300, rows[1].q, rows[1].t}}), 0, method);
    EXPECT_TRUE(
        complete_segment(tiny, 5e-301).translation_mm.allFinite());  // 1/d² alone would be inf
  }
}

TEST(Complete, TiesReturnTheirMeanAndWeighAsTheirCount) {
  const Eigen::Quaterniond q1(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()));
  const Eigen::Quaterniond q2(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()));
  const Eigen::Quaterniond q3(Eigen::AngleAxisd(0.9, Eigen::Vector3d::UnitY()));
  const std::vector<Row> rows = {{0.5, q1, {1, 0, 0}}, {1.0, q3, {0, 0, 9}}, {0.5, q2, {0, 3, 0}}};
  for (CompletionMethod method : {CompletionMethod::idw1, CompletionMethod::idw2}) {
    const SegmentModel model = build_segment_model(make_table(rows), 0, method);
    const WeightedMeanModel& table = std::get<WeightedMeanModel>(model.fit);
    ASSERT_EQ(table.distinct, 2);  // the two at 0.5 merged
    EXPECT_EQ(table.phi.size() % WeightedMeanModel::kChunk, 0u);
    const LocalMotion hit = complete_segment(model, 0.5);
    expect_same_rotation(
        hit.rotation, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())), 1e-15);
    EXPECT_LT((hit.translation_mm - Eigen::Vector3d(0.5, 1.5, 0)).norm(), 1e-15);
    // At 0.75 all three are 0.25 away: equal weights 1/3 each, for either power.
    const LocalMotion mid = complete_segment(model, 0.75);
    EXPECT_LT((mid.translation_mm - Eigen::Vector3d(1.0 / 3, 1.0, 3.0)).norm(), 1e-14);
    expect_same_rotation(mid.rotation,
                         Eigen::Quaterniond((q1.coeffs() + q2.coeffs() + q3.coeffs()).normalized()),
                         1e-15);
  }
}

TEST(Complete, IdwWeightsForTwoExamples) {
  const Eigen::Quaterniond q1(Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 1, 0).normalized()));
  const Eigen::Quaterniond q2(Eigen::AngleAxisd(0.8, Eigen::Vector3d(0, 1, 1).normalized()));
  const Eigen::Vector3d t1(1, 2, 3), t2(5, -2, 7);
  const std::vector<Row> rows = {{2.0, q1, t1}, {4.0, q2, t2}};
  const SegmentModel idw1 = build_segment_model(make_table(rows), 0, CompletionMethod::idw1);
  const SegmentModel idw2 = build_segment_model(make_table(rows), 0, CompletionMethod::idw2);
  auto mix = [&](double w1) {
    return Eigen::Quaterniond((w1 * q1.coeffs() + (1 - w1) * q2.coeffs()).normalized());
  };
  // Midpoint: 1/1 : 1/1 for both powers.
  for (const SegmentModel* m : {&idw1, &idw2}) {
    const LocalMotion mid = complete_segment(*m, 3.0);
    EXPECT_LT((mid.translation_mm - 0.5 * (t1 + t2)).norm(), 1e-14);
    expect_same_rotation(mid.rotation, mix(0.5), 1e-15);
  }
  // A quarter of the way: distances 0.5, 1.5 → idw1 3:1 (0.75, 0.25), idw2 9:1 (0.9, 0.1).
  const LocalMotion a = complete_segment(idw1, 2.5), b = complete_segment(idw2, 2.5);
  EXPECT_LT((a.translation_mm - (0.75 * t1 + 0.25 * t2)).norm(), 1e-14);
  EXPECT_LT((b.translation_mm - (0.9 * t1 + 0.1 * t2)).norm(), 1e-14);
  expect_same_rotation(a.rotation, mix(0.75), 1e-15);
  expect_same_rotation(b.rotation, mix(0.9), 1e-15);
  // Far outside the examples the weights even out.
  EXPECT_LT((complete_segment(idw1, 1e12).translation_mm - 0.5 * (t1 + t2)).norm(), 1e-9);
}

TEST(Complete, NegatedQuaternionInputsGiveTheSameRotation) {
  std::mt19937 rng(14);
  std::vector<Row> rows = random_rows(rng, {0.0, 0.2, 0.45, 0.7, 1.0});
  std::vector<Row> flipped = rows;
  flipped[1].q.coeffs() = -flipped[1].q.coeffs();
  flipped[4].q.coeffs() = -flipped[4].q.coeffs();
  for (CompletionMethod method :
       {CompletionMethod::idw1, CompletionMethod::idw2, CompletionMethod::linear}) {
    const SegmentModel a = build_segment_model(make_table(rows), 0, method);
    const SegmentModel b = build_segment_model(make_table(flipped), 0, method);
    for (double phi : {-0.3, 0.1, 0.2, 0.33, 0.9, 1.4}) {
      const LocalMotion ma = complete_segment(a, phi), mb = complete_segment(b, phi);
      EXPECT_LT((ma.rotation.coeffs() - mb.rotation.coeffs()).cwiseAbs().maxCoeff(), 1e-15)
          << method_name(method) << " at " << phi;
      EXPECT_LT((ma.translation_mm - mb.translation_mm).cwiseAbs().maxCoeff(), 1e-15);
    }
  }
}

TEST(Complete, WholeModelUsesEachSegmentsSensorAndRootIdentity) {
  const HandRig rig = test::chain_rig();
  std::mt19937 rng(2);
  std::vector<SegmentExamples> tables(3);
  tables[0].sensor = -1;
  tables[1] = make_table(random_rows(rng, {0.0, 1.0, 2.0}), 0);
  tables[2] = make_table(random_rows(rng, {0.0, 1.0, 2.0}), 1);
  const CompletionModel model = build_completion_model(rig, tables, CompletionMethod::idw2);
  EXPECT_EQ(model.sensor_count, 3u);
  ASSERT_EQ(model.segments.size(), 3u);
  EXPECT_EQ(model.segments[2].parent, 1);
  const std::vector<double> phi = {0.3, 1.7, -100.0};
  std::vector<LocalMotion> local(3);
  complete(model, phi, local);
  EXPECT_EQ(local[0].rotation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  EXPECT_EQ(local[0].translation_mm, Eigen::Vector3d::Zero());
  EXPECT_EQ(local[1].translation_mm, complete_segment(model.segments[1], 0.3).translation_mm);
  EXPECT_EQ(local[2].translation_mm, complete_segment(model.segments[2], 1.7).translation_mm);
}

TEST(Complete, MethodNamesRoundTrip) {
  for (CompletionMethod m :
       {CompletionMethod::idw1, CompletionMethod::idw2, CompletionMethod::linear}) {
    EXPECT_EQ(parse_completion_method(method_name(m)), m);
  }
  EXPECT_FALSE(parse_completion_method("idw3").has_value());
}

}  // namespace
}  // namespace glovebake
