// Completion + posing throughput: frames per second for an 18-segment hand, K = 16 examples.
//   complete_bench [--benchmark_filter=...]
// items_per_second is frames/s (one frame = complete and compose all 18 segments).

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/glove_take.h"
#include "core/hand.h"
#include "core/motion.h"
#include "posing/calibrate.h"
#include "posing/pose.h"

namespace {

using namespace glovebake;

constexpr int kExamples = 16;
constexpr int kSensors = 18;

// Palm (root) and five chains: thumb 3, index 3, middle 3, ring 4, little 4 = 18 segments.
// Three markers per finger segment, four on the palm; one sensor per non-root segment.
HandRig synthetic_rig() {
  HandRig rig;
  rig.name = "bench";
  for (int s = 0; s < kSensors; ++s) rig.sensors.push_back("s" + std::to_string(s));
  auto add_segment = [&](const std::string& name, int parent, const Eigen::Vector3d& at) {
    Segment seg;
    seg.name = name;
    seg.parent = parent;
    seg.sensor = parent < 0 ? -1 : int(rig.segments.size()) - 1;
    const int markers = parent < 0 ? 4 : 3;
    const Eigen::Vector3d offsets[4] = {{0, 0, 0}, {8, 2, 0}, {3, -1, 5}, {4, 6, 3}};
    for (int m = 0; m < markers; ++m) {
      seg.markers.push_back(int(rig.marker_names.size()));
      rig.marker_names.push_back(name + "_" + std::to_string(m));
      rig.reference_mm.push_back(at + offsets[m]);
    }
    rig.segments.push_back(seg);
    return int(rig.segments.size()) - 1;
  };
  add_segment("palm", -1, {0, 0, 0});
  const int chain_length[5] = {3, 3, 3, 4, 4};
  for (int f = 0; f < 5; ++f) {
    int parent = 0;
    for (int j = 0; j < chain_length[f]; ++j) {
      parent = add_segment("f" + std::to_string(f) + "_" + std::to_string(j), parent,
                           Eigen::Vector3d(40.0 + 25.0 * j, 20.0 * f - 40.0, 0.0));
    }
  }
  return rig;
}

Eigen::Isometry3d about(const Eigen::Quaterniond& q, const Eigen::Vector3d& t,
                        const Eigen::Vector3d& origin) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.translate(t + origin);
  m.rotate(q);
  m.translate(-origin);
  return m;
}

std::vector<PostureExample> synthetic_examples(const HandRig& rig, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0), angle(-0.8, 0.8), shift(-2.0, 2.0);
  std::vector<PostureExample> examples;
  for (int k = 0; k < kExamples; ++k) {
    PostureExample e;
    e.name = "k" + std::to_string(k);
    for (int s = 0; s < kSensors; ++s) e.phi.push_back(unit(rng));
    e.markers_mm.resize(rig.marker_names.size());
    std::vector<Eigen::Isometry3d> world(rig.segments.size());
    for (std::size_t n = 0; n < rig.segments.size(); ++n) {
      const Segment& s = rig.segments[n];
      if (s.parent < 0) {
        world[n] = Eigen::Isometry3d::Identity();
      } else {
        Eigen::Vector3d origin = Eigen::Vector3d::Zero();
        for (int m : rig.segments[s.parent].markers) origin += rig.reference_mm[m];
        origin /= double(rig.segments[s.parent].markers.size());
        const Eigen::Quaterniond q(
            Eigen::AngleAxisd(angle(rng), Eigen::Vector3d(0.1, 0.3, 1).normalized()));
        world[n] =
            world[s.parent] * about(q, Eigen::Vector3d(shift(rng), shift(rng), shift(rng)), origin);
      }
      for (int m : s.markers) e.markers_mm[m] = world[n] * rig.reference_mm[m];
    }
    examples.push_back(std::move(e));
  }
  return examples;
}

struct Setup {
  HandRig rig = synthetic_rig();
  std::vector<PostureExample> examples;
  std::vector<double> phis;  // 1024 glove vectors, frame-major, to keep the inputs varying
  static constexpr std::size_t kFrames = 1024;

  Setup() {
    std::mt19937 rng(2024);
    examples = synthetic_examples(rig, rng);
    std::uniform_real_distribution<double> unit(-0.1, 1.1);
    phis.resize(kFrames * kSensors);
    for (double& v : phis) v = unit(rng);
  }
};

const Setup& setup() {
  static const Setup s;
  return s;
}

void BM_PoseFrame(benchmark::State& state, CompletionMethod method) {
  const Setup& s = setup();
  CalibrateOptions options;
  options.method = method;
  const HandModel model = calibrate(s.rig, s.examples, options);
  std::vector<RigidMotion> world(model.rig.segments.size());
  std::size_t f = 0;
  for (auto _ : state) {
    pose_frame(model.completion, std::span(s.phis).subspan(f * kSensors, kSensors), world);
    benchmark::DoNotOptimize(world.data());
    benchmark::ClobberMemory();
    f = (f + 1) % Setup::kFrames;
  }
  state.SetItemsProcessed(state.iterations());
}

GloveTake bench_take(const HandModel& model, std::size_t frames) {
  const Setup& s = setup();
  GloveTake take;
  take.name = "bench";
  take.sensors = model.rig.sensors;
  for (std::size_t f = 0; f < frames; ++f) take.times_s.push_back(f / 120.0);
  take.values.resize(frames * kSensors);
  for (std::size_t sensor = 0; sensor < kSensors; ++sensor) {
    for (std::size_t f = 0; f < frames; ++f) {
      take.values[sensor * frames + f] = s.phis[(f % Setup::kFrames) * kSensors + sensor];
    }
  }
  return take;
}

// Completion + pose of every frame of a take, block by block, with the vector kernel named in
// the benchmark: into the poser's own structure-of-arrays block (TakePoser::pose_block, the
// posing throughput itself) or into RigidMotion rows (TakePoser::pose, a reused buffer that
// stays in cache).
enum class Into { block, rows };

void BM_Poser(benchmark::State& state, CompletionMethod method, std::string kernel, Into into) {
  if (!use_pose_kernel(kernel)) {
    state.SkipWithError(("no " + kernel + " kernel on this CPU").c_str());
    return;
  }
  CalibrateOptions options;
  options.method = method;
  const HandModel model = calibrate(setup().rig, setup().examples, options);
  const GloveTake take = bench_take(model, Setup::kFrames);
  TakePoser poser(model.rig, model.completion);
  std::vector<RigidMotion> rows(TakePoser::kBlockFrames * model.rig.segments.size());
  for (auto _ : state) {
    for (std::size_t begin = 0; begin < Setup::kFrames; begin += TakePoser::kBlockFrames) {
      if (into == Into::block) {
        poser.pose_block(take, begin);
        benchmark::DoNotOptimize(poser.block().data());
      } else {
        poser.pose(take, begin, rows);
        benchmark::DoNotOptimize(rows.data());
      }
      benchmark::ClobberMemory();
    }
  }
  state.SetItemsProcessed(state.iterations() * Setup::kFrames);
  use_pose_kernel(pose_kernel_names().front());
}

void BM_PoseBlock(benchmark::State& state, CompletionMethod method, std::string kernel) {
  BM_Poser(state, method, std::move(kernel), Into::block);
}

void BM_TakePoser(benchmark::State& state, CompletionMethod method, std::string kernel) {
  BM_Poser(state, method, std::move(kernel), Into::rows);
}

// pose_take on an 8192-frame take: the above plus allocating and filling the PoseTrack.
void BM_PoseTake(benchmark::State& state, CompletionMethod method) {
  CalibrateOptions options;
  options.method = method;
  const HandModel model = calibrate(setup().rig, setup().examples, options);
  const std::size_t frames = Setup::kFrames * 8;
  const GloveTake take = bench_take(model, frames);
  for (auto _ : state) {
    PoseTrack track = pose_take(model.rig, model.completion, take, 120.0);
    benchmark::DoNotOptimize(track.motions.data());
  }
  state.SetItemsProcessed(state.iterations() * frames);
  state.SetLabel(std::string(pose_kernel_name()));
}

BENCHMARK_CAPTURE(BM_PoseFrame, idw1, CompletionMethod::idw1);
BENCHMARK_CAPTURE(BM_PoseFrame, idw2, CompletionMethod::idw2);
BENCHMARK_CAPTURE(BM_PoseFrame, linear, CompletionMethod::linear);
BENCHMARK_CAPTURE(BM_PoseFrame, kinematic, CompletionMethod::kinematic);
BENCHMARK_CAPTURE(BM_PoseFrame, auto, CompletionMethod::automatic);
BENCHMARK_CAPTURE(BM_PoseBlock, idw1 / avx512, CompletionMethod::idw1, "avx512");
BENCHMARK_CAPTURE(BM_PoseBlock, idw2 / avx512, CompletionMethod::idw2, "avx512");
BENCHMARK_CAPTURE(BM_PoseBlock, linear / avx512, CompletionMethod::linear, "avx512");
BENCHMARK_CAPTURE(BM_PoseBlock, kinematic / avx512, CompletionMethod::kinematic, "avx512");
BENCHMARK_CAPTURE(BM_PoseBlock, auto / avx512, CompletionMethod::automatic, "avx512");
BENCHMARK_CAPTURE(BM_PoseBlock, idw1 / avx2, CompletionMethod::idw1, "avx2");
BENCHMARK_CAPTURE(BM_PoseBlock, kinematic / avx2, CompletionMethod::kinematic, "avx2");
BENCHMARK_CAPTURE(BM_PoseBlock, linear / avx2, CompletionMethod::linear, "avx2");
BENCHMARK_CAPTURE(BM_PoseBlock, idw1 / generic, CompletionMethod::idw1, "generic");
BENCHMARK_CAPTURE(BM_PoseBlock, linear / generic, CompletionMethod::linear, "generic");
BENCHMARK_CAPTURE(BM_PoseBlock, kinematic / generic, CompletionMethod::kinematic, "generic");
BENCHMARK_CAPTURE(BM_TakePoser, idw1 / avx512, CompletionMethod::idw1, "avx512");
BENCHMARK_CAPTURE(BM_TakePoser, idw2 / avx512, CompletionMethod::idw2, "avx512");
BENCHMARK_CAPTURE(BM_TakePoser, linear / avx512, CompletionMethod::linear, "avx512");
BENCHMARK_CAPTURE(BM_TakePoser, auto / avx512, CompletionMethod::automatic, "avx512");
BENCHMARK_CAPTURE(BM_TakePoser, idw1 / avx2, CompletionMethod::idw1, "avx2");
BENCHMARK_CAPTURE(BM_TakePoser, linear / avx2, CompletionMethod::linear, "avx2");
BENCHMARK_CAPTURE(BM_TakePoser, idw1 / generic, CompletionMethod::idw1, "generic");
BENCHMARK_CAPTURE(BM_TakePoser, linear / generic, CompletionMethod::linear, "generic");
BENCHMARK_CAPTURE(BM_PoseTake, idw1, CompletionMethod::idw1);
BENCHMARK_CAPTURE(BM_PoseTake, idw2, CompletionMethod::idw2);
BENCHMARK_CAPTURE(BM_PoseTake, linear, CompletionMethod::linear);

}  // namespace

BENCHMARK_MAIN();
