// Numeric edge cases of calibration and completion, for every completion method: what a
// degenerate set of posture examples or an extreme value gives (docs/method.md, "Edge cases").

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/glove_take.h"
#include "posing/calibrate.h"
#include "posing/pose.h"
#include "tests/posing/helpers.h"

namespace glovebake {
namespace {

const CompletionMethod kMethods[] = {CompletionMethod::idw1,      CompletionMethod::idw2,
                                     CompletionMethod::linear,    CompletionMethod::kinematic,
                                     CompletionMethod::automatic, CompletionMethod::coupled,
                                     CompletionMethod::markley1,  CompletionMethod::markley2};

std::string name_of(const testing::TestParamInfo<CompletionMethod>& info) {
  return info.param == CompletionMethod::automatic ? "automatic"
                                                   : std::string(method_name(info.param));
}

// The fitted joints (kinematic, coupled, auto's candidates) solve ridge-regularised least
// squares, so they reproduce an example up to the ridge's bias, not to rounding.
bool fitted(CompletionMethod method) {
  return method == CompletionMethod::kinematic || method == CompletionMethod::coupled ||
         method == CompletionMethod::automatic;
}

// Posture `name` from fixed motions of both segments (identity placement): the proximal segment
// turns `angle_rad` about z, the distal 0.7 of it about a tilted axis.
PostureExample posture(const HandRig& rig, const std::string& name, std::vector<double> glove,
                       double angle_rad, Eigen::Vector3d t_mm) {
  std::vector<Eigen::Quaterniond> q(3, Eigen::Quaterniond::Identity());
  std::vector<Eigen::Vector3d> t(3, Eigen::Vector3d::Zero());
  q[1] = Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitZ());
  q[2] = Eigen::AngleAxisd(0.7 * angle_rad, Eigen::Vector3d(0, 0.2, 1).normalized());
  t[1] = t_mm;
  t[2] = 0.5 * t_mm;
  return {name, std::move(glove), test::posed(rig, q, t, Eigen::Isometry3d::Identity()), {}};
}

// Four examples spread over the sensors' range.
std::vector<PostureExample> spread_examples(const HandRig& rig) {
  return {posture(rig, "open", {0.0, 0.1, 0.0}, 0.0, {0, 0, 0}),
          posture(rig, "half", {0.4, 0.5, 0.1}, 0.5, {1, 0.5, 0}),
          posture(rig, "most", {0.7, 0.8, 0.2}, 0.9, {1.5, 1, 0.2}),
          posture(rig, "fist", {1.0, 1.0, 0.3}, 1.3, {2, 1.2, 0.3})};
}

// Glove values to pose at: inside, just and far outside the examples' range, up to the bound
// posing accepts, and denormal ones.
const double kProbes[] = {0.3,  0.31, -0.5, 2.0,      1e3,       -1e3,   1e6,
                          -1e6, 1e9,  -1e9, 4.9e-324, -2.2e-308, 1e-310, 0.0};

class NumericEdges : public testing::TestWithParam<CompletionMethod> {
 protected:
  HandRig rig = test::chain_rig();

  HandModel calibrated(const std::vector<PostureExample>& examples,
                       Extrapolation extrapolation = Extrapolation::extend) const {
    CalibrateOptions options;
    options.method = GetParam();
    options.extrapolation = extrapolation;
    return calibrate(rig, examples, options);
  }

  static std::vector<RigidMotion> world_at(const HandModel& model, double phi) {
    std::vector<RigidMotion> world(model.rig.segments.size());
    pose_frame(model.completion, std::vector<double>{phi, phi, 0.1}, world);
    return world;
  }

  std::vector<Eigen::Vector3d> markers_at(const HandModel& model, double phi) const {
    return posed_markers(rig, world_at(model, phi));
  }
};

void expect_markers_near(const std::vector<Eigen::Vector3d>& got,
                         const std::vector<Eigen::Vector3d>& want, double tolerance_mm,
                         double phi) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t m = 0; m < got.size(); ++m) {
    ASSERT_TRUE(got[m].allFinite()) << "phi " << phi << ", marker " << m;
    EXPECT_LT((got[m] - want[m]).norm(), tolerance_mm) << "phi " << phi << ", marker " << m;
  }
}

// One example: every method poses that example, whatever the glove says.
TEST_P(NumericEdges, SingleExamplePosesThatExampleEverywhere) {
  const PostureExample only = posture(rig, "only", {0.3, 0.6, 0.0}, 0.4, {1, 2, 0.5});
  const HandModel model = calibrated({only});
  const double tolerance_mm = fitted(GetParam()) ? 1e-6 : 1e-9;
  for (double phi : kProbes)
    expect_markers_near(markers_at(model, phi), only.markers_mm, tolerance_mm, phi);
}

// Copies of one example (same glove vector, same markers, other names): the same as one.
TEST_P(NumericEdges, IdenticalExamplesPoseAsOne) {
  std::vector<PostureExample> copies;
  for (const char* name : {"a", "b", "c", "d", "e"}) {
    copies.push_back(posture(rig, name, {0.3, 0.6, 0.1}, 0.4, {1, 2, 0.5}));
  }
  const HandModel model = calibrated(copies);
  const double tolerance_mm = fitted(GetParam()) ? 1e-6 : 1e-9;
  for (double phi : kProbes)
    expect_markers_near(markers_at(model, phi), copies[0].markers_mm, tolerance_mm, phi);
}

// Examples that differ in pose but share one value of the driving sensor: the sensor cannot
// tell them apart, so every method poses one constant motion per segment whose rotation is the
// examples' mean (angles 0.2 and 0.6 about one axis: 0.4). The paper's methods and Markley's
// take the mean translation too; the fitted joints the translation of their joint at that
// rotation (a rotation about the fitted centre, which the mean of two chords is not).
TEST_P(NumericEdges, SharedSensorValueGivesOneMeanPose) {
  const std::vector<PostureExample> examples = {
      posture(rig, "low", {0.5, 0.5, 0.0}, 0.2, {1, 0, 0}),
      posture(rig, "high", {0.5, 0.5, 0.0}, 0.6, {3, 0, 0})};
  const HandModel model = calibrated(examples);
  const std::vector<RigidMotion> at_examples = world_at(model, 0.5);
  const Eigen::Quaterniond mean_proximal(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
  EXPECT_LT(at_examples[1].rotation.angularDistance(mean_proximal), 1e-9);
  if (!fitted(GetParam())) {
    const PostureExample mean = posture(rig, "mean", {0.5, 0.5, 0.0}, 0.4, {2, 0, 0});
    // The distal mean composed with the proximal mean equals the "mean" posture's chain: both
    // segments' motions are means of the same pairs.
    expect_markers_near(posed_markers(rig, at_examples), mean.markers_mm, 1e-9, 0.5);
  }
  const std::vector<Eigen::Vector3d> constant = posed_markers(rig, at_examples);
  for (double phi : kProbes) expect_markers_near(markers_at(model, phi), constant, 1e-9, phi);
}

// Far outside the examples' range, up to the ±1e9 bound: `extend` continues each method (a
// line, a tangent, weights evening out) and stays finite with unit rotations; `clamp` holds
// the pose of the range's end exactly.
TEST_P(NumericEdges, FarOutsideTheExamplesStaysFinite) {
  const HandModel extended = calibrated(spread_examples(rig));
  const HandModel clamped = calibrated(spread_examples(rig), Extrapolation::clamp);
  const auto markers_of = [&](const std::vector<double>& glove) {
    std::vector<RigidMotion> world(rig.segments.size());
    pose_frame(clamped.completion, glove, world);
    return posed_markers(rig, world);
  };
  const std::vector<Eigen::Vector3d> low_end = markers_of({0.0, 0.1, 0.1});   // the ranges'
  const std::vector<Eigen::Vector3d> high_end = markers_of({1.0, 1.0, 0.1});  // ends
  for (double phi : {2.0, -1.0, 1e3, -1e3, 1e6, -1e6, 1e9, -1e9}) {
    for (const RigidMotion& m : world_at(extended, phi)) {
      ASSERT_TRUE(m.rotation.coeffs().allFinite() && m.translation_mm.allFinite()) << phi;
      EXPECT_NEAR(m.rotation.norm(), 1.0, 1e-12) << phi;
    }
    expect_markers_near(markers_at(clamped, phi), phi > 0 ? high_end : low_end, 1e-9, phi);
  }
}

// Denormal numbers are ordinary numbers: example sensor values a denormal apart are distinct
// values (the regression stays finite), and denormal coordinates pose as zeros do.
TEST_P(NumericEdges, DenormalsAreOrdinaryNumbers) {
  const std::vector<PostureExample> close = {
      posture(rig, "low", {0.0, 0.0, 0.0}, 0.2, {1, 0, 0}),
      posture(rig, "high", {1e-310, 1e-310, 0.0}, 0.6, {3, 0, 0}),
      posture(rig, "far", {1.0, 1.0, 0.0}, 0.9, {3, 1, 0})};
  const HandModel model = calibrated(close);
  for (double phi : kProbes) {
    for (const Eigen::Vector3d& p : markers_at(model, phi)) ASSERT_TRUE(p.allFinite()) << phi;
  }

  std::vector<PostureExample> examples = spread_examples(rig);
  const HandModel clean = calibrated(examples);
  HandRig denormal_rig = rig;
  for (Eigen::Vector3d& p : denormal_rig.reference_mm) {
    for (int i = 0; i < 3; ++i)
      if (p[i] == 0.0) p[i] = 4.9e-324;
  }
  for (PostureExample& e : examples) {
    for (Eigen::Vector3d& p : e.markers_mm) {
      for (int i = 0; i < 3; ++i)
        if (p[i] == 0.0) p[i] = -4.9e-324;
    }
  }
  CalibrateOptions options;
  options.method = GetParam();
  const HandModel denormal = calibrate(denormal_rig, examples, options);
  for (double phi : kProbes) {
    std::vector<RigidMotion> world(3);
    pose_frame(denormal.completion, std::vector<double>{phi, phi, 0.1}, world);
    expect_markers_near(posed_markers(denormal_rig, world), markers_at(clean, phi), 1e-9, phi);
  }
}

// A studio frame far from the origin (1 km) poses the same hand, moved: registration works on
// differences, so nothing is lost but the last digits.
TEST_P(NumericEdges, FarStudioOffsetPosesTheSameHand) {
  std::vector<PostureExample> examples = spread_examples(rig);
  const HandModel near_origin = calibrated(examples);
  const Eigen::Vector3d offset_mm(1e6, -2e6, 5e5);
  for (PostureExample& e : examples) {
    for (Eigen::Vector3d& p : e.markers_mm) p += offset_mm;
  }
  const HandModel far = calibrated(examples);  // the rig stays at the origin: only examples move
  for (double phi : {0.0, 0.3, 0.55, 1.0, 2.0}) {
    expect_markers_near(markers_at(far, phi), markers_at(near_origin, phi), 1e-6, phi);
  }
}

INSTANTIATE_TEST_SUITE_P(EveryMethod, NumericEdges, testing::ValuesIn(kMethods), name_of);

// Beyond the bounds: refused with the file (or example) and the place, before any arithmetic.
TEST(NumericBounds, CoordinatesBeyondAThousandKilometresAreRefused) {
  const HandRig rig = test::chain_rig();
  std::vector<PostureExample> examples = spread_examples(rig);
  examples[2].markers_mm[5].y() = 1e308;
  examples[2].markers_file = "takes/most.trc";
  try {
    calibrate(rig, examples);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "takes/most.trc");
    EXPECT_EQ(e.place(), "example most, marker x1");
    EXPECT_NE(std::string(e.what()).find("y = 1e+308 mm is beyond ±1e9 mm"), std::string::npos)
        << e.what();
  }
  examples[2].markers_mm[5].y() = 2e9;
  EXPECT_THROW(calibrate(rig, examples), InputError);
  examples = spread_examples(rig);
  for (Eigen::Vector3d& p : examples[2].markers_mm) p.y() += 0.9e9;  // inside the bound: far,
  EXPECT_NO_THROW(calibrate(rig, examples));                         // but a position

  HandRig far_rig = rig;
  far_rig.reference_mm[8].z() = -1e300;
  try {
    calibrate(far_rig, spread_examples(rig));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "chain");
    EXPECT_EQ(e.place(), "reference marker d1");
  }
}

TEST(NumericBounds, GloveValuesBeyondTheBoundAreRefused) {
  const HandRig rig = test::chain_rig();
  std::vector<PostureExample> examples = spread_examples(rig);
  examples[1].phi[2] = -1e300;  // a sensor that drives nothing: still not a reading
  try {
    calibrate(rig, examples);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "half");
    EXPECT_EQ(e.place(), "sensor s_spare");
  }

  const HandModel model = calibrate(rig, spread_examples(rig));
  GloveTake take;
  take.name = "take";
  take.sensors = rig.sensors;
  take.times_s = {0.0, 0.01, 0.02};
  take.values = {0.1, 0.2,   0.3,   // s_prox
                 0.2, 1e300, 0.4,   // s_dist: frame 1 is not a reading
                 NAN, NAN,   NAN};  // s_spare drives nothing
  try {
    pose_take(rig, model.completion, take, 100.0);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "take");
    EXPECT_EQ(e.place(), "frame 1");
    EXPECT_NE(std::string(e.what()).find("sensor s_dist = 1e+300 is beyond ±1e9"),
              std::string::npos)
        << e.what();
  }
  take.values[4] = kMaxGloveMagnitude;  // the bound itself is a value
  const PoseTrack track = pose_take(rig, model.completion, take, 100.0);
  for (const RigidMotion& m : track.motions) EXPECT_TRUE(m.translation_mm.allFinite());
}

}  // namespace
}  // namespace glovebake
