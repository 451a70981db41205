#include "posing/pose.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "core/errors.h"
#include "posing/example_transforms.h"
#include "posing/pose_kernel.h"
#include "tests/posing/coupled_truth.h"
#include "tests/posing/helpers.h"

namespace glovebake {
namespace {

using test::chain_rig;

RigidMotion to_motion(const Eigen::Isometry3d& m) {
  RigidMotion out;
  out.rotation = Eigen::Quaterniond(m.rotation());
  out.translation_mm = m.translation();
  return out;
}

// A model whose tables hold one example: completing anywhere returns that example.
CompletionModel single_example_model(const HandRig& rig,
                                     const std::vector<SegmentExamples>& tables) {
  return build_completion_model(rig, tables, CompletionMethod::linear);
}

TEST(Pose, KnownAnswerForRotationAboutParentCentroid) {
  const HandRig rig = chain_rig();
  CompletionModel model;
  model.sensor_count = 3;
  model.segments.resize(3);
  model.segments[1].parent = 0;
  model.segments[1].origin_mm = test::parent_centroid(rig, 1);  // (10, 12.5, 2)
  model.segments[2].parent = 1;
  model.segments[2].origin_mm = test::parent_centroid(rig, 2);
  std::vector<LocalMotion> local(3);
  local[1].rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  local[2].translation_mm =
      Eigen::Vector3d(0, 0, 1);  // a pure slide of the distal, in proximal's frame
  RigidMotion root;
  root.translation_mm = Eigen::Vector3d(100, 0, 0);
  std::vector<RigidMotion> world(3);
  pose(model, local, world, root);
  const std::vector<Eigen::Vector3d> markers = posed_markers(rig, world);
  // x0 = (50, 0, 0): (40, −12.5, −2) about O → (12.5, 40, −2) → + O + root = (122.5, 52.5, 0).
  EXPECT_LT((markers[4] - Eigen::Vector3d(122.5, 52.5, 0)).norm(), 1e-12);
  // d0 = (80, 0, 0): slid by z + 1 in the proximal frame, then turned with the proximal.
  EXPECT_LT((markers[7] - Eigen::Vector3d(122.5, 82.5, 1)).norm(), 1e-12);
  // The palm only follows the root.
  EXPECT_LT((markers[1] - Eigen::Vector3d(130, 0, 0)).norm(), 1e-12);
}

TEST(Pose, ExampleTransformsPoseTheExampleMarkersBack) {
  const HandRig rig = chain_rig();
  std::mt19937 rng(77);
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<Eigen::Quaterniond> q(3, Eigen::Quaterniond::Identity());
    std::vector<Eigen::Vector3d> t(3, Eigen::Vector3d::Zero());
    for (int n = 1; n < 3; ++n) {
      q[n] = test::random_rotation(rng, 1.5);
      t[n] = test::random_vector(rng, 3.0);
    }
    const Eigen::Isometry3d placement = test::random_placement(rng);
    const PostureExample example{"k", {0.4, 0.6, 0.0}, test::posed(rig, q, t, placement), {}};
    const std::vector<SegmentExamples> tables = example_transforms(rig, std::vector{example});

    std::vector<LocalMotion> local(3);
    for (int n = 0; n < 3; ++n) local[n] = tables[n].examples[0].motion;
    const CompletionModel model = single_example_model(rig, tables);
    std::vector<RigidMotion> world(3), world_frame(3);
    pose(model, local, world, to_motion(placement));
    pose_frame(model, example.phi, world_frame, to_motion(placement));
    const std::vector<Eigen::Vector3d> a = posed_markers(rig, world),
                                       b = posed_markers(rig, world_frame);
    for (std::size_t m = 0; m < a.size(); ++m) {
      EXPECT_LT((a[m] - example.markers_mm[m]).norm(), 1e-9)
          << "trial " << trial << " marker " << m;
      EXPECT_LT((b[m] - example.markers_mm[m]).norm(), 1e-9)
          << "trial " << trial << " marker " << m;
    }
  }
}

TEST(Pose, PosedMarkersLeavesUnsegmentedMarkersMissing) {
  HandRig rig = chain_rig();
  rig.marker_names.push_back("loose");
  rig.reference_mm.push_back({1, 1, 1});
  const std::vector<RigidMotion> world(3);
  const std::vector<Eigen::Vector3d> markers = posed_markers(rig, world);
  ASSERT_EQ(markers.size(), 11u);
  EXPECT_FALSE(markers[10].allFinite());
  EXPECT_EQ(markers[9], rig.reference_mm[9]);
}

struct TakeFixture {
  HandRig rig = chain_rig();
  std::vector<PostureExample> examples;
  GloveTake take;
  static constexpr int kFrames = 41;  // two full blocks of pose_take and a partial one

  explicit TakeFixture() {
    std::mt19937 rng(31);
    for (int k = 0; k < 4; ++k) {
      std::vector<Eigen::Quaterniond> q(3, Eigen::Quaterniond::Identity());
      std::vector<Eigen::Vector3d> t(3, Eigen::Vector3d::Zero());
      for (int n = 1; n < 3; ++n) {
        q[n] = test::random_rotation(rng, 1.0);
        t[n] = test::random_vector(rng, 2.0);
      }
      examples.push_back({"k" + std::to_string(k),
                          {0.3 * k, 1.0 - 0.2 * k, 0.0},
                          test::posed(rig, q, t, test::random_placement(rng)),
                          {}});
    }
    take.name = "take7";
    take.sensors = rig.sensors;
    for (int f = 0; f < kFrames; ++f) take.times_s.push_back(f / 30.0);
    take.values.resize(3 * kFrames);
    for (int f = 0; f < kFrames; ++f) {
      take.values[0 * kFrames + f] = -0.2 + 0.031 * f;
      take.values[1 * kFrames + f] = 1.1 - 0.027 * f;
      take.values[2 * kFrames + f] = std::numeric_limits<double>::quiet_NaN();  // drives nothing
    }
    take.values[0 * kFrames + 5] = examples[1].phi[0];  // exact hits, in a full block ...
    take.values[1 * kFrames + 5] = examples[2].phi[1];
    take.values[0 * kFrames + 40] = examples[3].phi[0];  // ... and in the partial one
  }
  CompletionModel model(CompletionMethod method) const {
    return build_completion_model(rig, example_transforms(rig, examples), method);
  }
};

// Runs the enclosing test body once per vector kernel this build and CPU have (widest first),
// and restores the default afterwards.
struct EachKernel {
  std::vector<std::string_view> names = pose_kernel_names();
  ~EachKernel() { use_pose_kernel(names.front()); }
};

TEST(Pose, KernelsIncludeTheBaselineAndTheDefaultIsTheWidest) {
  const std::vector<std::string_view> names = pose_kernel_names();
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names.back(), "generic");
  EXPECT_EQ(pose_kernel_name(), names.front());
  EXPECT_FALSE(use_pose_kernel("sse9"));
  EXPECT_EQ(pose_kernel_name(), names.front());
}

TEST(Pose, TakeMatchesFrameByFramePosing) {
  TakeFixture fx;
  std::vector<RigidMotion> roots(fx.take.frame_count());
  std::mt19937 rng(4);
  for (RigidMotion& r : roots) r = to_motion(test::random_placement(rng));
  EachKernel kernels;
  for (std::string_view kernel : kernels.names) {
    ASSERT_TRUE(use_pose_kernel(kernel));
    SCOPED_TRACE(std::string(kernel));
    for (CompletionMethod method :
         {CompletionMethod::idw1, CompletionMethod::idw2, CompletionMethod::linear}) {
      const CompletionModel model = fx.model(method);
      const PoseTrack track = pose_take(fx.rig, model, fx.take, 30.0, roots);
      EXPECT_EQ(track.name, "take7");
      EXPECT_EQ(track.fps, 30.0);
      ASSERT_EQ(track.segment_count, 3u);
      ASSERT_EQ(track.frame_count(), std::size_t(TakeFixture::kFrames));
      std::vector<RigidMotion> world(3);
      for (std::size_t f = 0; f < track.frame_count(); ++f) {
        const std::vector<double> phi = {fx.take.at(f, 0), fx.take.at(f, 1), 0.0};
        pose_frame(model, phi, world, roots[f]);
        for (std::size_t n = 0; n < 3; ++n) {
          EXPECT_LT(
              (track.at(f, n).rotation.coeffs() - world[n].rotation.coeffs()).cwiseAbs().maxCoeff(),
              1e-14)
              << method_name(method) << " frame " << f << " segment " << n;
          EXPECT_LT((track.at(f, n).translation_mm - world[n].translation_mm).cwiseAbs().maxCoeff(),
                    1e-11)
              << method_name(method) << " frame " << f << " segment " << n;
        }
      }
      // Frame 5 hits examples 1 (proximal) and 2 (distal) exactly.
      const std::vector<SegmentExamples> tables = example_transforms(fx.rig, fx.examples);
      std::vector<LocalMotion> local = {
          {}, tables[1].examples[1].motion, tables[2].examples[2].motion};
      pose(model, local, world, roots[5]);
      if (method != CompletionMethod::linear) {
        EXPECT_LT((track.at(5, 2).translation_mm - world[2].translation_mm).norm(), 1e-11);
      }
    }
  }
  // Without root motions the root stays put.
  const PoseTrack still = pose_take(fx.rig, fx.model(CompletionMethod::linear), fx.take, 30.0);
  EXPECT_EQ(still.at(3, 0).translation_mm, Eigen::Vector3d::Zero());
  EXPECT_EQ(still.at(3, 0).rotation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
}

// Every lane of the vector kernels against complete.cpp's scalar formulas where they branch:
// exact hits, nearest distances too small for the reciprocal path, values at the ±1e9 bound a
// take may hold (kMaxGloveMagnitude), and a linear q through zero (the examples' mean rotation
// instead).
TEST(Pose, KernelEdgeCasesMatchFrameByFramePosing) {
  TakeFixture fx;
  const double hit = fx.examples[2].phi[0];
  const double edge_phi[] = {
      hit, std::nextafter(hit, 2.0), hit + 1e-160, hit - 1e-149, 1e9, -1e9, 3e8, 0.5, 0.25, -0.75};
  for (std::size_t i = 0; i < std::size(edge_phi); ++i) {
    fx.take.values[0 * TakeFixture::kFrames + 17 + i] = edge_phi[i];  // the second block
    fx.take.values[1 * TakeFixture::kFrames + 30 - i] = edge_phi[i];
  }
  EachKernel kernels;
  for (std::string_view kernel : kernels.names) {
    ASSERT_TRUE(use_pose_kernel(kernel));
    for (CompletionMethod method :
         {CompletionMethod::idw1, CompletionMethod::idw2, CompletionMethod::linear}) {
      CompletionModel model = fx.model(method);
      if (method == CompletionMethod::linear) {  // q = (φ − 0.5, 0, 0, 0): zero length at φ = 0.5
        LinearModel& s = std::get<LinearModel>(model.segments[1].fit);
        s.slope = {1.0, 0.0, 0.0, 0.0, 0.1, 0.2, 0.3};
        s.intercept = {-0.5, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0};
        s.fallback_q = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
      }
      const PoseTrack track = pose_take(fx.rig, model, fx.take, 30.0);
      std::vector<RigidMotion> world(3);
      for (std::size_t f = 16; f < 32; ++f) {
        const std::vector<double> phi = {fx.take.at(f, 0), fx.take.at(f, 1), 0.0};
        pose_frame(model, phi, world);
        for (std::size_t n = 0; n < 3; ++n) {
          const RigidMotion& got = track.at(f, n);
          ASSERT_TRUE(got.rotation.coeffs().allFinite() && got.translation_mm.allFinite())
              << kernel << " " << method_name(method) << " frame " << f << " segment " << n;
          const double scale = std::max(1.0, world[n].translation_mm.norm());
          EXPECT_LT((got.rotation.coeffs() - world[n].rotation.coeffs()).cwiseAbs().maxCoeff(),
                    1e-14)
              << kernel << " " << method_name(method) << " frame " << f << " segment " << n;
          EXPECT_LT((got.translation_mm - world[n].translation_mm).cwiseAbs().maxCoeff(),
                    1e-11 * scale)
              << kernel << " " << method_name(method) << " frame " << f << " segment " << n;
        }
      }
    }
  }
}

// The fitted joints (kinematic and coupled, both coupled orders) in every kernel: inside the
// examples' range, far beyond it (the joints keep turning at their mean rate, angles of many
// turns), and with the coupled sensor missing (NaN, ±inf: its examples' centre).
TEST(Pose, JointModelKernelsMatchFrameByFramePosing) {
  const HandRig rig = test::chain_rig();
  struct Case {
    CompletionMethod method;
    bool outer;
  };
  GloveTake take;
  take.name = "joints";
  take.sensors = rig.sensors;
  const std::size_t frames = 53;  // three full blocks and a partial one
  for (std::size_t f = 0; f < frames; ++f) take.times_s.push_back(double(f) / 100.0);
  take.values.resize(3 * frames);
  for (std::size_t f = 0; f < frames; ++f) {
    take.values[0 * frames + f] = -30.0 + 5.0 * double(f);
    take.values[1 * frames + f] = 210.0 - 4.5 * double(f);
    take.values[2 * frames + f] = 20.0 + 3.5 * double(f);
  }
  const double far[] = {-4000.0, 2500.0, 9e4, -3e5};
  for (std::size_t i = 0; i < std::size(far); ++i) {
    take.values[0 * frames + 20 + i] = far[i];
    take.values[1 * frames + 40 - i] = far[i];
    take.values[2 * frames + 30 + i] = far[i];
  }
  take.values[2 * frames + 7] = NAN;
  take.values[2 * frames + 8] = 1e9;  // a coupled sensor at the bound a take may hold
  take.values[2 * frames + 50] = -1e9;
  EachKernel kernels;
  for (const Case c :
       {Case{CompletionMethod::kinematic, true}, Case{CompletionMethod::coupled, true},
        Case{CompletionMethod::coupled, false}}) {
    test::TwoAxisTruth truth;
    truth.outer = c.outer;
    truth.axis_a = Eigen::Vector3d(0.1, 1.0, 0.2);
    truth.axis_b = Eigen::Vector3d(0.0, 0.3, 1.0);
    std::mt19937 rng(11);
    std::vector<PostureExample> examples;
    for (int k = 0; k < 12; ++k) {
      examples.push_back(truth.example(rig, "e" + std::to_string(k), test::random_glove(rng),
                                       test::random_placement(rng)));
    }
    const CompletionModel model =
        build_completion_model(rig, example_transforms(rig, examples), c.method);
    ASSERT_EQ(model.segments[1].method(), c.method);
    ASSERT_EQ(model.segments[2].method(),
              c.method == CompletionMethod::coupled ? CompletionMethod::coupled : c.method);
    if (c.method == CompletionMethod::coupled) {
      ASSERT_EQ(model.segments[1].coupled()->outer, c.outer);
    }
    for (std::string_view kernel : kernels.names) {
      ASSERT_TRUE(use_pose_kernel(kernel));
      const std::string what = std::string(kernel) + " " + std::string(method_name(c.method)) +
                               (c.outer ? " outer" : " inner");
      const PoseTrack track = pose_take(rig, model, take, 100.0);
      std::vector<RigidMotion> world(3);
      for (std::size_t f = 0; f < frames; ++f) {
        const std::vector<double> phi = {take.at(f, 0), take.at(f, 1), take.at(f, 2)};
        pose_frame(model, phi, world);
        // Far outside, the angles are many turns: rounding grows with them (∝ φ / the examples'
        // span).
        double turns = 1.0;
        for (double p : phi)
          turns = std::isfinite(p) ? std::max(turns, std::abs(p) / 200.0) : turns;
        for (std::size_t n = 0; n < 3; ++n) {
          const RigidMotion& got = track.at(f, n);
          const double scale = std::max(1.0, world[n].translation_mm.norm());
          ASSERT_LT((got.rotation.coeffs() - world[n].rotation.coeffs()).cwiseAbs().maxCoeff(),
                    1e-14 * turns)
              << what << " frame " << f << " segment " << n;
          ASSERT_LT((got.translation_mm - world[n].translation_mm).cwiseAbs().maxCoeff(),
                    1e-11 * scale * turns)
              << what << " frame " << f << " segment " << n;
        }
      }
    }
  }
}

// The kernels' sin and cos against the library's, over the half angles a joint can have and
// beyond (multiples of π/2 and their neighbours, where the reduction matters most).
TEST(Pose, KernelSinCosMatchTheLibrary) {
  std::vector<double> x;
  for (int i = 0; i <= 20000; ++i) x.push_back(0.0005 * i);  // 0 .. 10 rad
  for (int k = 1; k < 2000; ++k) {
    const double m = k * M_PI / 2;
    for (double d : {-1e-9, 0.0, 1e-9}) x.push_back(m + d);
    x.push_back(std::nextafter(m, 0.0));
  }
  for (double big : {1e3, 12345.678, 9.9e5, 1e6, 1.0000001e6, 3e9, 1e300}) x.push_back(big);
  x.push_back(std::numeric_limits<double>::denorm_min());
  using SinCos = void (*)(const double*, double*, double*, std::size_t);
  std::vector<std::pair<std::string_view, SinCos>> kernels = {
      {"generic", pose_kernel::sincos_generic}};
  if (__builtin_cpu_supports("x86-64-v3")) kernels.push_back({"avx2", pose_kernel::sincos_avx2});
  if (__builtin_cpu_supports("x86-64-v4"))
    kernels.push_back({"avx512", pose_kernel::sincos_avx512});
  for (const auto& [name, sincos] : kernels) {
    std::vector<double> s(x.size()), c(x.size());
    sincos(x.data(), s.data(), c.data(), x.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      worst = std::max({worst, std::abs(s[i] - std::sin(x[i])), std::abs(c[i] - std::cos(x[i]))});
    }
    EXPECT_LT(worst, 4e-16) << name;
  }
}

TEST(Pose, PoseBlockHoldsWhatPoseWritesAndRepeatsTheLastFrameInThePartialBlock) {
  TakeFixture fx;
  const CompletionModel model = fx.model(CompletionMethod::idw2);
  TakePoser rows(fx.rig, model), blocks(fx.rig, model);
  std::vector<RigidMotion> world(TakePoser::kBlockFrames * 3);
  for (std::size_t begin = 0; begin < fx.take.frame_count(); begin += TakePoser::kBlockFrames) {
    const std::size_t n = rows.pose(fx.take, begin, world);
    ASSERT_EQ(blocks.pose_block(fx.take, begin), n);
    ASSERT_EQ(n, std::min<std::size_t>(16, fx.take.frame_count() - begin));
    const std::span<const BlockMotion> block = blocks.block();
    ASSERT_EQ(block.size(), 3u);
    for (std::size_t f = 0; f < TakePoser::kBlockFrames; ++f) {
      for (std::size_t s = 0; s < 3; ++s) {
        const RigidMotion& m = world[std::min(f, n - 1) * 3 + s];
        EXPECT_EQ(block[s].q[0][f], m.rotation.w());
        EXPECT_EQ(block[s].q[1][f], m.rotation.x());
        EXPECT_EQ(block[s].q[2][f], m.rotation.y());
        EXPECT_EQ(block[s].q[3][f], m.rotation.z());
        for (int i = 0; i < 3; ++i) EXPECT_EQ(block[s].t[i][f], m.translation_mm[i]);
      }
    }
  }
}

TEST(Pose, ThreadsPoseTheSameTrackAndReportTheFirstBadFrame) {
  TakeFixture fx;
  const CompletionModel model = fx.model(CompletionMethod::idw1);
  const PoseTrack one = pose_take(fx.rig, model, fx.take, 30.0);
  for (unsigned threads : {2u, 3u, 8u}) {  // 3 blocks: 8 threads are capped at 3
    const PoseTrack many = pose_take(fx.rig, model, fx.take, 30.0, {}, threads);
    ASSERT_EQ(many.motions.size(), one.motions.size());
    for (std::size_t i = 0; i < one.motions.size(); ++i) {
      EXPECT_EQ(many.motions[i].rotation.coeffs(), one.motions[i].rotation.coeffs())
          << threads << " threads, " << i;
      EXPECT_EQ(many.motions[i].translation_mm, one.motions[i].translation_mm)
          << threads << " threads, " << i;
    }
  }
  fx.take.values[1 * TakeFixture::kFrames + 38] =
      std::numeric_limits<double>::quiet_NaN();  // third block
  fx.take.values[1 * TakeFixture::kFrames + 20] =
      std::numeric_limits<double>::quiet_NaN();  // second
  try {
    pose_take(fx.rig, model, fx.take, 30.0, {}, 3);
    FAIL() << "dropout accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.place(), "frame 20");
  }
}

TEST(Pose, TakeDropoutOnADrivingSensorIsAnInputError) {
  TakeFixture fx;
  fx.take.values[1 * TakeFixture::kFrames + 35] = std::numeric_limits<double>::quiet_NaN();
  try {
    pose_take(fx.rig, fx.model(CompletionMethod::idw1), fx.take, 30.0);
    FAIL() << "dropout accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "take7");
    EXPECT_EQ(e.place(), "frame 35");
    EXPECT_NE(e.detail().find("s_dist"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace glovebake
