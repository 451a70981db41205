// The bake pipeline as a library (bake/): a bake read back moves every marker where posing the
// same prepared take puts it; progress reports every stage in order; a bad take leaves no file;
// a reduced bake keeps its bound; batches resume and isolate failures.

#include "bake/bake_takes.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bake/batch.h"
#include "bake/pose_hand.h"
#include "bake/predict_markers.h"
#include "bake/prepare_take.h"
#include "bake/range_check.h"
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
  EXPECT_EQ(stages, (std::vector<S>{S::reading, S::reducing, S::writing}));
  ASSERT_EQ(result.stage_seconds.size(), 3u);
  EXPECT_EQ(result.stage_seconds[1].first, "pose + reduce");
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
  BakeRequest request{{left, take("fist_to_open"), right}, out_ / "three.glb", {}, {}};
  const BakeResult result = bake_takes(*model_, *meshes_, request);
  EXPECT_EQ(result.takes, 3u);
  const GltfMotion motion = read_gltf_motion(out_ / "three.glb");
  ASSERT_EQ(motion.animations.size(), 3u);
  EXPECT_EQ(motion.animations[0].name, "left_take");
  EXPECT_EQ(motion.animations[1].name, "fist_to_open");
  EXPECT_EQ(motion.animations[2].name, "right_take");

  BakeRequest twice{{left, left}, out_ / "twice.glb", {}, {}};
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

// ---- inputs a user really has (issue 14) ----

// The sample take's text, split into its header and rows.
struct TakeText {
  std::vector<std::string> header;             // cells
  std::vector<std::vector<std::string>> rows;  // cells
};

TakeText read_take_text(const std::string& path) {
  std::ifstream in(path);
  TakeText text;
  std::string line;
  auto cells = [](const std::string& l) {
    std::vector<std::string> out;
    std::size_t start = 0;
    for (;;) {
      const std::size_t end = l.find(',', start);
      out.push_back(l.substr(start, end == std::string::npos ? end : end - start));
      if (end == std::string::npos) return out;
      start = end + 1;
    }
  };
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (text.header.empty()) {
      text.header = cells(line);
    } else {
      text.rows.push_back(cells(line));
    }
  }
  return text;
}

std::string write_take_text(const TempDir& dir, const std::string& name, const TakeText& text,
                            char separator = ',') {
  std::string out;
  auto line = [&](const std::vector<std::string>& cells) {
    for (std::size_t c = 0; c < cells.size(); ++c)
      out += (c ? std::string(1, separator) : "") + cells[c];
    out += "\n";
  };
  line(text.header);
  for (const auto& row : text.rows) line(row);
  return dir.write(name, out).string();
}

// Without the column of a sensor: drop it from the header and every row.
TakeText without(TakeText text, const std::string& sensor) {
  const auto at = std::find(text.header.begin(), text.header.end(), sensor) - text.header.begin();
  text.header.erase(text.header.begin() + at);
  for (auto& row : text.rows) row.erase(row.begin() + at);
  return text;
}

bool has_line(const std::vector<std::string>& lines, std::initializer_list<std::string> parts) {
  for (const std::string& line : lines) {
    bool all = true;
    for (const std::string& part : parts) all = all && line.find(part) != std::string::npos;
    if (all) return true;
  }
  return false;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  return text;
}

TEST_F(BakeTakesTest, AMissingSensorIsFatalOnlyWhenASegmentReadsIt) {
  BakeSettings linear;
  linear.method = CompletionMethod::linear;
  const HandModel model = apply_method(*model_, linear);
  const TakeText full = read_take_text(take("fist_to_open"));
  // wrist_abd drives no segment of the sample hand; with linear completion nothing reads it.
  const std::string no_abd = write_take_text(out_, "no_abd.csv", without(full, "wrist_abd"));
  const PreparedTake prepared = prepare_take(model, no_abd, {}, {});
  EXPECT_TRUE(has_line(prepared.notes, {"no_abd: no column for sensor 'wrist_abd'",
                                        "no segment of the model reads", "method linear"}))
      << joined(prepared.notes);
  EXPECT_FALSE(has_line(prepared.warnings, {"wrist_abd"})) << joined(prepared.warnings);
  const PreparedTake reference = prepare_take(model, take("fist_to_open"), {}, {});
  EXPECT_EQ(predict_markers(model, prepared).positions_mm,
            predict_markers(model, reference).positions_mm);
  // index_mcp drives index_prox: an error naming the file, the header line, sensor, segment.
  const std::string no_index = write_take_text(out_, "no_index.csv", without(full, "index_mcp"));
  EXPECT_INPUT_ERROR(prepare_take(model, no_index, {}, {}), "no_index.csv:line 1",
                     "no column for sensor 'index_mcp' (drives segment '", "--columns");
}

TEST_F(BakeTakesTest, AColumnMapNamesTheGlovesChannels) {
  TakeText renamed = read_take_text(take("fist_to_open"));
  std::string map = R"({"format": "glovebake-columns/1", "columns": {"T": "time")";
  for (std::size_t c = 0; c < renamed.header.size(); ++c) {
    const std::string theirs = c == 0 ? "T" : "ch" + std::to_string(c);
    if (c > 0) map += ", \"" + theirs + "\": \"" + renamed.header[c] + "\"";
    renamed.header[c] = theirs;
  }
  map += "}}";
  const std::string csv = write_take_text(out_, "renamed.csv", renamed, ';');
  TakeReading reading;
  reading.columns = read_column_map(out_.write("cols.json", map));
  const PreparedTake mapped = prepare_take(*model_, csv, {}, {}, 1, reading);
  EXPECT_EQ(mapped.form.separator, ';');
  EXPECT_EQ(mapped.form.renamed.size(), renamed.header.size());
  const PreparedTake reference = prepare_take(*model_, take("fist_to_open"), {}, {});
  EXPECT_EQ(mapped.take.uniform.values, reference.take.uniform.values);
  // Without the map every sensor is missing; the message says where to look.
  EXPECT_INPUT_ERROR(prepare_take(*model_, csv, {}, {}), "renamed.csv:line 1", "no 'time' column",
                     "separated by ';'");
  // A map whose name for a needed sensor the file lacks says so.
  TakeText lacking = renamed;
  lacking.header[4] = "typo";
  const std::string lacking_csv = write_take_text(out_, "lacking.csv", lacking, ';');
  const std::string which =
      "no column for sensor '" + read_take_text(take("fist_to_open")).header[4];
  EXPECT_INPUT_ERROR(prepare_take(*model_, lacking_csv, {}, {}, 1, reading), "lacking.csv:line 1",
                     which.c_str(), "cols.json maps 'ch4' to it");
}

TEST_F(BakeTakesTest, MillisecondTimesAreRefusedThenReadWithTheUnit) {
  TakeText ms = read_take_text(take("fist_to_open"));
  for (auto& row : ms.rows) row[0] = std::to_string(std::stod(row[0]) * 1000.0);
  const std::string csv = write_take_text(out_, "ms.csv", ms);
  EXPECT_INPUT_ERROR(prepare_take(*model_, csv, {}, {}), "ms.csv:line 1, column 'time'",
                     "0.12 Hz glove", "--time-unit ms");
  TakeReading reading;
  reading.time_unit = TimeUnit::ms;
  const PreparedTake prepared = prepare_take(*model_, csv, {}, {}, 1, reading);
  EXPECT_EQ(prepared.take.fps, 120.0);
  EXPECT_EQ(prepared.take.uniform.frame_count(),
            prepare_take(*model_, take("fist_to_open"), {}, {}).take.uniform.frame_count());
}

TEST_F(BakeTakesTest, ValuesOutsideTheExamplesAreANoteALittleAndAWarningFarOut) {
  // The sample take leaves the examples' range a little: one note, no warning.
  const PreparedTake sample = prepare_take(*model_, take("fist_to_open"), {}, {});
  EXPECT_TRUE(has_line(sample.notes, {"fist_to_open: slightly outside the examples' range"}))
      << joined(sample.notes);
  EXPECT_FALSE(has_line(sample.warnings, {"outside the examples' range"}))
      << joined(sample.warnings);
  // Counts ×4: a warning that names the sensors, counts, % of the span and frames.
  TakeText times_four = read_take_text(take("fist_to_open"));
  for (auto& row : times_four.rows) {
    for (std::size_t c = 1; c < row.size(); ++c) row[c] = std::to_string(std::stod(row[c]) * 4);
  }
  const PreparedTake four =
      prepare_take(*model_, write_take_text(out_, "x4.csv", times_four), {}, {});
  ASSERT_EQ(four.warnings.size(), 1u) << joined(four.warnings);
  const std::string& warning = four.warnings[0];
  EXPECT_NE(warning.find("x4: far outside the examples' range in 480 of 480 frames"),
            std::string::npos)
      << warning;
  EXPECT_NE(warning.find("counts above ("), std::string::npos) << warning;
  EXPECT_NE(warning.find(" % of the examples' span "), std::string::npos) << warning;
  EXPECT_NE(warning.find("and "), std::string::npos) << warning;  // more than four sensors
  EXPECT_NE(warning.find("scaled or zeroed otherwise"), std::string::npos) << warning;
  // The sensor named first is the one furthest out, with its numbers.
  const std::vector<SensorExcess> outside = outside_examples(*model_, four.take.uniform);
  ASSERT_FALSE(outside.empty());
  const SensorExcess& worst = outside.front();
  EXPECT_GT(worst.percent(), 100.0);
  EXPECT_NE(warning.find("sensors: " + model_->rig.sensors[worst.sensor] + " "), std::string::npos)
      << warning;
  EXPECT_NE(
      warning.find(excess_text(*model_, worst) + " in " + std::to_string(worst.frames) + " frames"),
      std::string::npos)
      << warning;
}

TEST_F(BakeTakesTest, RezeroOnAWindowWithoutTheReferencePoseWarns) {
  // fist_to_open starts as a fist: re-zeroing its first 0.2 s to the open hand moves the
  // fingers by most of their span.
  StreamOptions stream;
  stream.rezero = TimeWindow{0.0, 0.2};
  const PreparedTake wrong = prepare_take(*model_, take("fist_to_open"), stream, {});
  EXPECT_TRUE(has_line(wrong.warnings, {"fist_to_open: the re-zero moved", "index_mcp",
                                        "does the --rezero window hold the pose of example"}))
      << joined(wrong.warnings);
  EXPECT_TRUE(has_line(wrong.warnings, {"outside the examples' range"})) << joined(wrong.warnings);
  // On the open hand at the end the offsets are drift-sized: no re-zero warning.
  stream.rezero = TimeWindow{3.8, 3.99};
  const PreparedTake right = prepare_take(*model_, take("fist_to_open"), stream, {});
  EXPECT_FALSE(has_line(right.warnings, {"the re-zero moved"})) << joined(right.warnings);
}

// 90 Hz rows written with 5 decimals (0.01111, 0.02222, ...): the key rate is 90 Hz, not the
// 90.009 Hz of the median step, and --as-postures poses every row exactly as written.
TEST_F(BakeTakesTest, NinetyHertzWithFiveDecimalsAndRowsAsPostures) {
  TakeText ninety = read_take_text(take("fist_to_open"));
  char stamp[32];
  for (std::size_t r = 0; r < ninety.rows.size(); ++r) {
    std::snprintf(stamp, sizeof stamp, "%.5f", double(r) / 90.0);
    ninety.rows[r][0] = stamp;
  }
  ASSERT_EQ(ninety.rows[1][0], "0.01111");
  const std::string csv = write_take_text(out_, "ninety.csv", ninety);
  const PreparedTake keyed = prepare_take(*model_, csv, {}, {});
  EXPECT_EQ(keyed.take.fps, 90.0);
  EXPECT_EQ(keyed.take.uniform.frame_count(), ninety.rows.size());
  EXPECT_TRUE(has_line(keyed.notes,
                       {"ninety: key rate 90 Hz (median step", "snapped to 90 Hz", "step jitter"}))
      << joined(keyed.notes);

  const PreparedTake postures = prepare_postures(*model_, csv);
  const MarkerData predicted = predict_markers(*model_, postures);
  const GloveTake rows = read_take_for(*model_, csv);
  ASSERT_EQ(predicted.frame_count(), rows.frame_count());
  EXPECT_EQ(predicted.times_s, rows.times_s);
  // Each frame is its row posed alone: bit for bit through the same kernel (a one-row take),
  // and to the kernel's rounding through the scalar pose_frame (what pose --frame uses).
  std::vector<RigidMotion> world(model_->rig.segments.size());
  std::vector<double> phi(rows.sensor_count());
  std::size_t differ = 0;
  double worst_mm = 0.0;
  for (std::size_t f = 0; f < rows.frame_count(); ++f) {
    GloveTake one;
    one.name = "row";
    one.sensors = rows.sensors;
    one.times_s = {rows.times_s[f]};
    for (std::size_t s = 0; s < phi.size(); ++s) one.values.push_back(phi[s] = rows.at(f, s));
    const PoseTrack alone = pose_take(model_->rig, model_->completion, one, 1.0);
    for (std::size_t n = 0; n < world.size(); ++n) world[n] = alone.at(0, n);
    const std::vector<Eigen::Vector3d> kernel = posed_markers(model_->rig, world);
    pose_frame(model_->completion, phi, world);
    const std::vector<Eigen::Vector3d> scalar = posed_markers(model_->rig, world);
    for (std::size_t m = 0; m < scalar.size(); ++m) {
      if (std::isnan(scalar[m].x())) continue;
      differ += predicted.at(f, m) != kernel[m];
      worst_mm = std::max(worst_mm, (predicted.at(f, m) - scalar[m]).norm());
    }
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_LE(worst_mm, 1e-9);
  // A dropout is no posture: the row and sensor are named.
  ninety.rows[7][4] = "";
  const std::string hole = write_take_text(out_, "hole.csv", ninety);
  const std::string place = "hole.csv:row 7, sensor '" + ninety.header[4] + "'";
  EXPECT_INPUT_ERROR(prepare_postures(*model_, hole), place.c_str(), "--as-postures");
}

}  // namespace
}  // namespace glovebake
