// The bake pipeline as a library (bake/): a bake read back moves every marker where posing the
// same prepared take puts it; progress reports every stage in order; a bad take leaves no file;
// a reduced bake keeps its bound; batches resume and isolate failures.

#include "bake/bake_takes.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bake/batch.h"
#include "bake/pose_hand.h"
#include "bake/predict_markers.h"
#include "bake/prepare_take.h"
#include "core/errors.h"
#include "importers/read_gltf_motion.h"
#include "importers/read_hand.h"
#include "posing/pose.h"
#include "samples/sample_hand.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

// The sample hand on disk, calibrated once for the whole suite (calibration takes a moment).
class BakeTakesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    write_sample_hand(dir_->path() / "hand", SampleOptions{});
    const HandRig rig = read_hand(dir_->path() / "hand/hand.json");
    const ExampleSet examples = read_examples(dir_->path() / "hand/examples.json", rig);
    model_ = new HandModel(calibrate(rig, examples.examples));
    meshes_ = new std::vector<TriangleMesh>(read_meshes(rig));
  }
  static void TearDownTestSuite() {
    delete meshes_;
    delete model_;
    delete dir_;
  }
  static std::string take(const std::string& name) {
    return (dir_->path() / "hand/takes" / (name + ".csv")).string();
  }

  static TempDir* dir_;
  static HandModel* model_;
  static std::vector<TriangleMesh>* meshes_;
  TempDir out_;
};
TempDir* BakeTakesTest::dir_ = nullptr;
HandModel* BakeTakesTest::model_ = nullptr;
std::vector<TriangleMesh>* BakeTakesTest::meshes_ = nullptr;

// The rig-frame motion of node `node` at key `k`: M = C⁻¹ · W_k · W_rest⁻¹ · C.
Eigen::Matrix4d rig_motion(const GltfMotion& motion, std::size_t k, int node) {
  const Eigen::Matrix4d c = rig_to_gltf(GltfOptions::UpAxis::z_up);
  const GltfAnimationSamples& a = motion.animations[0];
  const Eigen::Matrix4d& w = a.world[k * motion.nodes.size() + std::size_t(node)];
  return c.inverse() * w * motion.nodes[std::size_t(node)].rest_world.inverse() * c;
}

TEST_F(BakeTakesTest, BakedMarkersAreWherePosingPutsThem) {
  BakeRequest request{{take("fist_to_open")}, out_ / "hand.glb", {}, {}};
  request.settings.threads = 2;
  const BakeResult result = bake_takes(*model_, *meshes_, request);
  const PreparedTake prepared = prepare_take(*model_, take("fist_to_open"), {}, {});
  const MarkerData predicted = predict_markers(*model_, prepared);
  ASSERT_EQ(result.frames, predicted.frame_count());
  EXPECT_EQ(result.takes, 1u);
  EXPECT_EQ(result.keys, result.keys_full);
  EXPECT_EQ(result.bytes, fs::file_size(out_ / "hand.glb"));

  const GltfMotion motion = read_gltf_motion(out_ / "hand.glb", prepared.take.fps);
  ASSERT_EQ(motion.animations.size(), 1u);
  EXPECT_EQ(motion.animations[0].name, "fist_to_open");
  ASSERT_EQ(motion.animations[0].times_s.size(), predicted.frame_count());
  const HandRig& rig = model_->rig;
  double worst_mm = 0.0;
  std::size_t checked = 0;
  for (std::size_t f = 0; f < predicted.frame_count(); f += 7) {
    for (const Segment& segment : rig.segments) {
      const int node = motion.find_node(segment.name);
      ASSERT_GE(node, 0) << segment.name;
      const Eigen::Matrix4d a = rig_motion(motion, f, node);
      for (const int m : segment.markers) {
        const Eigen::Vector3d p =
            a.topLeftCorner<3, 3>() * rig.reference_mm[std::size_t(m)] + a.col(3).head<3>();
        worst_mm = std::max(worst_mm, (p - predicted.at(f, std::size_t(m))).norm());
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_LT(worst_mm, 1e-3) << "float keys of a hand-sized motion";
}

TEST_F(BakeTakesTest, ProgressReportsEveryStageInOrder) {
  fs::copy_file(take("fist_to_open"), out_ / "second.csv");
  BakeRequest request{
      {take("fist_to_open"), (out_ / "second.csv").string()}, out_ / "two.glb", {}, {}};
  std::vector<BakeProgress> seen;
  const BakeResult result =
      bake_takes(*model_, *meshes_, request, [&](const BakeProgress& p) { seen.push_back(p); });
  ASSERT_GE(seen.size(), 3u);
  EXPECT_EQ(seen[0].stage, BakeProgress::Stage::reading);
  EXPECT_EQ(seen[0].take, 1u);
  EXPECT_EQ(seen[1].stage, BakeProgress::Stage::reading);
  EXPECT_EQ(seen[1].take, 2u);
  EXPECT_EQ(seen[1].takes, 2u);
  std::size_t done = 0;
  for (std::size_t i = 2; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].stage, BakeProgress::Stage::writing);
    EXPECT_EQ(seen[i].subject, (out_ / "two.glb").string());
    EXPECT_GE(seen[i].done, done);
    done = seen[i].done;
    if (seen[i].total) {
      EXPECT_EQ(seen[i].total, result.frames);
    }
  }
  EXPECT_EQ(done, result.frames) << "the last report counts every frame";
  EXPECT_EQ(result.takes, 2u);
}

TEST_F(BakeTakesTest, ReducedBakeKeepsItsBoundAndReportsTheReduction) {
  BakeRequest request{{take("fist_to_open")}, out_ / "small.glb", {}, {}};
  request.settings.tolerance_mm = 0.5;
  request.settings.stream.smooth = OneEuroOptions{4.0, 0.01, 1.0};
  std::vector<BakeProgress::Stage> stages;
  const BakeResult result = bake_takes(*model_, *meshes_, request, [&](const BakeProgress& p) {
    if (stages.empty() || stages.back() != p.stage) stages.push_back(p.stage);
  });
  EXPECT_LT(result.keys, result.keys_full);
  EXPECT_GT(result.max_reduction_error_mm, 0.0);
  EXPECT_LE(result.max_reduction_error_mm, 0.5);
  using S = BakeProgress::Stage;
  EXPECT_EQ(stages, (std::vector<S>{S::reading, S::posing, S::reducing, S::writing}));
  ASSERT_EQ(result.stage_seconds.size(), 4u);
  EXPECT_EQ(result.stage_seconds[2].first, "reduce");
}

TEST_F(BakeTakesTest, ABadTakeLeavesNoFileAndNamesTheTake) {
  const fs::path bad = out_.write("bad.csv", "time,thumb_rotate\n0,1\n0.01,x\n");
  BakeRequest request{{take("fist_to_open"), bad.string()}, out_ / "hand.glb", {}, {}};
  try {
    bake_takes(*model_, *meshes_, request);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), bad.string());
  }
  EXPECT_FALSE(fs::exists(out_ / "hand.glb"));
}

// Takes that share a file name get their folder's name in front; the others keep theirs; the
// same file twice is refused before anything is written.
TEST_F(BakeTakesTest, TakesWithTheSameStemGetTheirFolderAsPrefix) {
  for (const char* folder : {"left", "right"}) {
    fs::create_directories(out_ / folder);
    fs::copy_file(take("fist_to_open"), out_ / folder / "take.csv");
  }
  const std::string left = (out_ / "left/take.csv").string();
  const std::string right = (out_ / "right/take.csv").string();
  BakeRequest request{{left, take("fist_to_open"), right}, out_ / "three.glb", {}};
  const BakeResult result = bake_takes(*model_, *meshes_, request);
  EXPECT_EQ(result.takes, 3u);
  const GltfMotion motion = read_gltf_motion(out_ / "three.glb");
  ASSERT_EQ(motion.animations.size(), 3u);
  EXPECT_EQ(motion.animations[0].name, "left_take");
  EXPECT_EQ(motion.animations[1].name, "fist_to_open");
  EXPECT_EQ(motion.animations[2].name, "right_take");

  BakeRequest twice{{left, left}, out_ / "twice.glb", {}};
  EXPECT_THROW(bake_takes(*model_, *meshes_, twice), SettingsError);
  EXPECT_FALSE(fs::exists(out_ / "twice.glb"));
}

TEST_F(BakeTakesTest, UnknownRezeroExampleIsASettingsError) {
  BakeRequest request{{take("fist_to_open")}, out_ / "hand.glb", {}, {}};
  request.settings.stream.rezero = TimeWindow{0.0, 0.5};
  request.settings.rezero_example = "no such grasp";
  EXPECT_THROW(bake_takes(*model_, *meshes_, request), SettingsError);
  EXPECT_FALSE(fs::exists(out_ / "hand.glb"));
}

TEST_F(BakeTakesTest, ApplyMethodRebuildsTheCompletion) {
  BakeSettings settings;
  settings.method = CompletionMethod::linear;
  const HandModel linear = apply_method(*model_, settings);
  EXPECT_EQ(linear.method, CompletionMethod::linear);
  EXPECT_NE(model_->method, CompletionMethod::linear);
  EXPECT_EQ(apply_method(*model_, {}).method, model_->method);
}

TEST_F(BakeTakesTest, StaticPoseMeshIsTheMeshesMovedByTheirMotions) {
  std::vector<RigidMotion> world(model_->rig.segments.size());
  std::vector<double> phi(model_->rig.sensors.size(), 0.0);
  pose_frame(model_->completion, phi, world);
  const TriangleMesh posed = posed_mesh(*meshes_, world);
  std::size_t vertices = 0, triangles = 0;
  for (const TriangleMesh& m : *meshes_)
    vertices += m.vertex_count(), triangles += m.triangles.size();
  EXPECT_EQ(posed.vertex_count(), vertices);
  EXPECT_EQ(posed.triangles.size(), triangles);
  const TriangleMesh& last = meshes_->back();
  const Eigen::Vector3d expected = world.back().apply(last.positions_mm[0].cast<double>());
  EXPECT_LT((posed.positions_mm[vertices - last.vertex_count()].cast<double>() - expected).norm(),
            1e-4);
  EXPECT_EQ(example_pivots_mm(*model_).size(), model_->rig.segments.size());
}

TEST_F(BakeTakesTest, BatchResumesAndIsolatesAFailedTake) {
  const fs::path takes = out_ / "takes";
  fs::create_directories(takes);
  fs::copy_file(take("fist_to_open"), takes / "a.csv");
  fs::copy_file(take("fist_to_open"), takes / "b.csv");
  std::ofstream(takes / "broken.csv") << "time,thumb_rotate\n0,1\n0.01,x\n";
  BatchRequest request;
  request.model_path = (dir_->path() / "hand/hand.json").string();  // any file: its time stamp
  request.takes = find_takes(takes.string());
  request.out_dir = out_ / "baked";
  request.jobs = 2;
  request.signature = "test";
  std::size_t finished_events = 0;
  BatchEvents events;
  events.finished = [&](const BatchEntry&, std::size_t, std::size_t, std::size_t, double) {
    ++finished_events;
  };
  const BatchResult first = run_batch(*model_, *meshes_, request, events);
  EXPECT_EQ(first.baked, 2u);
  EXPECT_EQ(first.failed, 1u);
  EXPECT_EQ(finished_events, 3u);
  ASSERT_EQ(first.entries.size(), 3u);
  EXPECT_EQ(first.entries[2].status, "failed");
  EXPECT_NE(first.entries[2].error.find("broken.csv"), std::string::npos) << first.entries[2].error;
  EXPECT_TRUE(fs::exists(out_ / "baked/a.glb"));
  EXPECT_FALSE(fs::exists(out_ / "baked/broken.glb"));

  const BatchResult second = run_batch(*model_, *meshes_, request);
  EXPECT_EQ(second.up_to_date, 2u);
  EXPECT_EQ(second.baked, 0u);
  EXPECT_EQ(second.failed, 1u) << "a failed take is tried again";
  EXPECT_EQ(second.entries[0].frames, first.entries[0].frames) << "figures kept from the report";

  request.signature = "other settings";
  EXPECT_EQ(run_batch(*model_, *meshes_, request).baked, 2u);
}

}  // namespace
}  // namespace glovebake
