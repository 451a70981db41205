// `glovebake bake` stream and reduction options, and `glovebake batch`, end to end on the
// sample hand: a reduced file re-sampled at every original frame stays within its tolerance
// of the full bake; repairs are reported; batch isolates failures, resumes and reports.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "exporter/write_gltf.h"
#include "importers/read_gltf_motion.h"
#include "importers/read_model.h"
#include "tests/cli/run_glovebake.h"
#include "tests/external_tools.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using testing::blender_check_command;
using testing::blender_expectations;
using testing::ExpectedTake;
using testing::have_command;
using testing::have_validator;
using testing::kExternal;
using testing::run_command;
using testing::shell_quoted;
using testing::TempDir;

using testing::glovebake;
using testing::Invocation;

// The glove take's lines: header and rows.
struct Csv {
  std::string header;
  std::vector<std::string> rows;
  std::string text() const {
    std::string t = header + "\n";
    for (const std::string& r : rows) t += r + "\n";
    return t;
  }
};

Csv read_csv(const fs::path& path) {
  std::ifstream in(path);
  Csv csv;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (csv.header.empty()) {
      csv.header = line;
    } else {
      csv.rows.push_back(line);
    }
  }
  return csv;
}

// Empties column `column` (0 = time) of a row.
std::string without_cell(const std::string& row, std::size_t column) {
  std::size_t begin = 0;
  for (std::size_t c = 0; c < column; ++c) begin = row.find(',', begin) + 1;
  const std::size_t end = row.find(',', begin);
  return row.substr(0, begin) + (end == std::string::npos ? "" : row.substr(end));
}

class StreamAndBatchTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const Invocation data = testing::calibrated_sample(dir_->path());
    ASSERT_EQ(data.exit_code, 0) << data.output;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string path(const std::string& name) { return (*dir_ / name).string(); }
  static std::string take() { return path("s/takes/fist_to_open.csv"); }

  static TempDir* dir_;
};
TempDir* StreamAndBatchTest::dir_ = nullptr;

Eigen::Vector3d transform(const Eigen::Matrix4d& m, const Eigen::Vector3d& p) {
  return m.topLeftCorner<3, 3>() * p + m.topRightCorner<3, 1>();
}

// The JSON chunk of a .glb.
nlohmann::json glb_json(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 4);
  return nlohmann::json::parse(bytes.substr(20, length));
}

struct Resampled {
  std::size_t keys_full = 0, keys_reduced = 0;
  double max_error_mm = 0.0;
};

// Bakes the sample's fist_to_open with `options`, plain and with --tolerance-mm 0.5, reads both
// files back re-sampled at every original frame and measures the largest distance between
// them of any reference marker or mesh vertex; checks that the validator accepts the reduced one.
Resampled bake_and_resample(const fs::path& out, const std::string& model, const std::string& take,
                            const std::string& options) {
  Resampled r;
  const Invocation full =
      glovebake("bake " + model + " " + take + options + " -o " + (out / "full.glb").string());
  EXPECT_EQ(full.exit_code, 0) << full.output;
  const Invocation reduced = glovebake("bake " + model + " " + take + options +
                                       " --tolerance-mm 0.5 -o " + (out / "reduced.glb").string());
  EXPECT_EQ(reduced.exit_code, 0) << reduced.output;
  EXPECT_NE(reduced.output.find(" mm off)"), std::string::npos) << reduced.output;
  if (full.exit_code != 0 || reduced.exit_code != 0) return r;

  const GltfMotion a = read_gltf_motion(out / "full.glb", 120.0);
  const GltfMotion b = read_gltf_motion(out / "reduced.glb", 120.0);
  EXPECT_EQ(a.animations.size(), 1u);
  EXPECT_EQ(b.animations.size(), 1u);
  if (a.animations.size() != 1 || b.animations.size() != 1) return r;
  EXPECT_EQ(a.animations[0].times_s.size(), 480u);
  EXPECT_EQ(b.animations[0].times_s, a.animations[0].times_s);  // same frames, every one checked
  if (b.animations[0].times_s != a.animations[0].times_s || a.animations[0].times_s.size() != 480u)
    return r;

  for (const GltfChannel& c : a.animations[0].channels) r.keys_full += c.times_s.size();
  for (const GltfChannel& c : b.animations[0].channels) r.keys_reduced += c.times_s.size();

  // Every segment's reference markers and mesh vertices, as each file moves them.
  const HandModel hand = read_model(model);
  const Eigen::Matrix4d c = rig_to_gltf(GltfOptions::UpAxis::z_up);
  const std::size_t nodes = a.nodes.size();
  for (std::size_t n = 0; n < hand.rig.segments.size(); ++n) {
    const int node = a.find_node(hand.rig.segments[n].name);
    EXPECT_GE(node, 0);
    EXPECT_EQ(b.find_node(hand.rig.segments[n].name), node);
    if (node < 0) continue;
    std::vector<Eigen::Vector3d> points;  // glTF rest world, metres
    for (int m : hand.rig.segments[n].markers)
      points.push_back(transform(c, hand.rig.reference_mm[std::size_t(m)]));
    for (const Eigen::Vector3f& v : a.nodes[std::size_t(node)].positions) {
      points.push_back(transform(a.nodes[std::size_t(node)].rest_world, v.cast<double>()));
    }
    const Eigen::Matrix4d rest_inverse = a.nodes[std::size_t(node)].rest_world.inverse();
    for (std::size_t k = 0; k < 480; ++k) {
      const Eigen::Matrix4d ma =
          a.animations[0].world[k * nodes + std::size_t(node)] * rest_inverse;
      const Eigen::Matrix4d mb =
          b.animations[0].world[k * nodes + std::size_t(node)] * rest_inverse;
      for (const Eigen::Vector3d& p : points) {
        r.max_error_mm =
            std::max(r.max_error_mm, 1000.0 * (transform(ma, p) - transform(mb, p)).norm());
      }
    }
  }

  if (have_validator()) {
    std::string report;
    EXPECT_EQ(run_command("node " + shell_quoted(kExternal / "validate.mjs") + " " +
                              shell_quoted(out / "reduced.glb"),
                          report),
              0)
        << report;
    EXPECT_NE(report.find(": 0 errors, 0 warnings"), std::string::npos) << report;
  }
  return r;
}

// Blender imports a reduced file (its own key frames per channel, normalised-short rotations)
// and moves every segment's markers, at the first, middle and last frame, where our reading of
// the same file puts them (0.01 mm): both decode the keys and interpolate the same way.
void blender_shows_what_the_file_says(const fs::path& file, const HandRig& rig, std::size_t frames,
                                      double fps) {
  if (!have_command("blender")) return;  // REQUIRE_TOOL in the caller's test reports it
  const GltfMotion motion = read_gltf_motion(file, fps);
  ASSERT_EQ(motion.animations.size(), 1u);
  ASSERT_EQ(motion.animations[0].times_s.size(), frames);
  const Eigen::Matrix4d c = rig_to_gltf(GltfOptions::UpAxis::z_up), c_inverse = c.inverse();
  std::vector<Eigen::Vector3d> pivots;
  std::vector<std::size_t> vertex_counts;
  for (const Segment& s : rig.segments) {
    const int node = motion.find_node(s.name);
    ASSERT_GE(node, 0) << s.name;
    pivots.push_back(
        transform(c_inverse, motion.nodes[std::size_t(node)].rest_world.topRightCorner<3, 1>()));
    vertex_counts.push_back(motion.nodes[std::size_t(node)].positions.size());
  }
  ExpectedTake expected{motion.animations[0].name, fps, frames, {}};
  expected.markers_mm = [&](std::size_t key, std::size_t segment) {
    const std::size_t node = std::size_t(motion.find_node(rig.segments[segment].name));
    const Eigen::Matrix4d m = c_inverse *
                              motion.animations[0].world[key * motion.nodes.size() + node] *
                              motion.nodes[node].rest_world.inverse() * c;
    std::vector<Eigen::Vector3d> markers;
    for (int i : rig.segments[segment].markers)
      markers.push_back(transform(m, rig.reference_mm[std::size_t(i)]));
    return markers;
  };
  const nlohmann::json expectations =
      blender_expectations(rig, vertex_counts, std::span(&expected, 1), motion, pivots, false);
  const fs::path expected_file = file.string() + ".expected.json";
  std::ofstream(expected_file) << expectations.dump(1);
  std::string report;
  EXPECT_EQ(run_command(blender_check_command(file.string(), expected_file.string(),
                                              GLOVEBAKE_BLENDER_DRACO),
                        report),
            0)
      << report;
  const std::size_t markers = 3 * rig.marker_names.size();
  EXPECT_NE(report.find(": " + std::to_string(markers) + " marker checks, 0 failures"),
            std::string::npos)
      << report;
}

TEST_F(StreamAndBatchTest, ReducedFileResampledAtEveryFrameStaysWithinTheTolerance) {
  TempDir out;
  const Resampled r = bake_and_resample(out.path(), path("model.json"), take(), " --smooth 4,0.01");
  EXPECT_GE(r.keys_full, 5 * r.keys_reduced) << r.keys_full << " -> " << r.keys_reduced;
  // The bound; the reference file's own keys are floats of the full animation (1e-5 mm).
  EXPECT_LE(r.max_error_mm, 0.5 + 1e-4);
  EXPECT_GT(r.max_error_mm, 0.05);  // and the reduction did use it
  std::cout << "reduced smoothed fist_to_open: " << r.keys_full << " -> " << r.keys_reduced
            << " keys (" << double(r.keys_full) / double(r.keys_reduced) << "x), max "
            << r.max_error_mm << " mm\n";
  REQUIRE_TOOL(have_validator(), "node with tests/external/node_modules/gltf-validator (npm ci)");
}

// The raw take (8-bit glove counts with noise, no smoothing) at 0.5 mm, with normalised-short
// rotation keys, checked on the file as a viewer reads it, and in Blender. (3x, not the issue's
// 5x: the take's own jitter is above the tolerance; docs/animation.md.)
TEST_F(StreamAndBatchTest,
       RawTakeReducedWithShortRotationKeysStaysWithinTheToleranceResampledFromTheFile) {
  TempDir out;
  const Resampled r = bake_and_resample(out.path(), path("model.json"), take(), "");
  EXPECT_GE(r.keys_full, 3 * r.keys_reduced) << r.keys_full << " -> " << r.keys_reduced;
  EXPECT_LE(r.max_error_mm, 0.5 + 1e-4);
  EXPECT_GT(r.max_error_mm, 0.05);
  // Rotation keys are normalised shorts (glTF core: componentType 5122, normalized).
  const nlohmann::json gltf = glb_json(out / "reduced.glb");
  std::size_t shorts = 0, rotations = 0;
  for (const nlohmann::json& channel : gltf.at("animations").at(0).at("channels")) {
    if (channel.at("target").at("path") != "rotation") continue;
    ++rotations;
    const std::size_t sampler = channel.at("sampler");
    const std::size_t output = gltf.at("animations").at(0).at("samplers").at(sampler).at("output");
    const nlohmann::json& accessor = gltf.at("accessors").at(output);
    if (accessor.at("componentType") == 5122 && accessor.value("normalized", false)) ++shorts;
  }
  EXPECT_GT(rotations, 10u);
  EXPECT_EQ(shorts, rotations);
  blender_shows_what_the_file_says(out / "reduced.glb", read_model(path("model.json")).rig, 480,
                                   120.0);
  std::cout << "reduced raw fist_to_open: " << r.keys_full << " -> " << r.keys_reduced << " keys ("
            << double(r.keys_full) / double(r.keys_reduced) << "x), max " << r.max_error_mm
            << " mm, " << shorts << " of " << rotations << " rotation channels as shorts, "
            << fs::file_size(out / "full.glb") << " -> " << fs::file_size(out / "reduced.glb")
            << " bytes\n";
  REQUIRE_TOOL(have_validator(), "node with tests/external/node_modules/gltf-validator (npm ci)");
  REQUIRE_TOOL(have_command("blender"), "blender (Debian blender)");
}

TEST_F(StreamAndBatchTest, ShortDropoutIsFilledAndNotedLongOneIsAnErrorUnlessTrimmedOff) {
  TempDir out;
  Csv csv = read_csv(take());
  const std::string first_sensor = csv.header.substr(
      csv.header.find(',') + 1, csv.header.find(',', 5) - csv.header.find(',') - 1);
  csv.rows[10] = without_cell(csv.rows[10], 1);  // one sample: filled
  const fs::path one = out.write("one.csv", csv.text());
  const Invocation filled = glovebake("bake " + path("model.json") + " " + one.string() + " -o " +
                                      (out / "one.glb").string());
  EXPECT_EQ(filled.exit_code, 0) << filled.output;
  EXPECT_NE(filled.output.find("note: one: sensor '" + first_sensor +
                               "': dropout (filled) ×1 (1 sample) at"),
            std::string::npos)
      << filled.output;
  // Without repair the same hole is an error that names file, frame and sensor.
  const Invocation raw = glovebake("bake " + path("model.json") + " " + one.string() +
                                   " --no-repair -o " + (out / "raw.glb").string());
  EXPECT_EQ(raw.exit_code, 3) << raw.output;
  EXPECT_NE(raw.output.find("one.csv:frame 10, sensor '" + first_sensor + "'"), std::string::npos)
      << raw.output;
  EXPECT_FALSE(fs::exists(out / "raw.glb"));

  // A hole at the start (frames 0..59, 0.5 s): an error ...
  for (std::size_t r = 0; r < 60; ++r) csv.rows[r] = without_cell(csv.rows[r], 1);
  const fs::path start = out.write("start.csv", csv.text());
  const Invocation hole = glovebake("bake " + path("model.json") + " " + start.string() + " -o " +
                                    (out / "start.glb").string());
  EXPECT_EQ(hole.exit_code, 3) << hole.output;
  EXPECT_NE(hole.output.find("start.csv:frame 0, sensor '" + first_sensor + "'"), std::string::npos)
      << hole.output;
  EXPECT_NE(hole.output.find("--trim"), std::string::npos) << hole.output;
  EXPECT_FALSE(fs::exists(out / "start.glb"));
  // ... that --trim cuts off: 1 .. 3.5 s at 120 Hz is 301 frames.
  const Invocation trimmed = glovebake("bake " + path("model.json") + " " + start.string() +
                                       " --trim 1:3.5 -o " + (out / "start.glb").string());
  EXPECT_EQ(trimmed.exit_code, 0) << trimmed.output;
  EXPECT_NE(trimmed.output.find("1 take, 301 frames"), std::string::npos) << trimmed.output;
}

TEST_F(StreamAndBatchTest, RezeroAndSmoothAreReportedAndBadValuesAreUsageErrors) {
  TempDir out;
  const Invocation rezero =
      glovebake("bake " + path("model.json") + " " + take() +
                " --rezero 3.5:4 --rezero-example flat_hand -o " + (out / "r.glb").string());
  EXPECT_EQ(rezero.exit_code, 0) << rezero.output;
  EXPECT_NE(rezero.output.find("re-zeroed to example 'flat_hand'"), std::string::npos)
      << rezero.output;
  for (const char* bad :
       {"--smooth 0,1", "--smooth 1", "--trim 3:1", "--rezero 1:0", "--tolerance-mm 0",
        "--rezero-example flat_hand", "--adc 5:1", "--fps -1", "--method nope"}) {
    SCOPED_TRACE(bad);
    const Invocation r = glovebake("bake " + path("model.json") + " " + take() + " " +
                                   std::string(bad) + " -o " + (out / "x.glb").string());
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_FALSE(fs::exists(out / "x.glb"));
  }
  const Invocation unknown =
      glovebake("bake " + path("model.json") + " " + take() +
                " --rezero 3.5:4 --rezero-example nope -o " + (out / "x.glb").string());
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("no example 'nope'"), std::string::npos) << unknown.output;
}

nlohmann::json read_report(const fs::path& dir) {
  std::ifstream in(dir / "batch-report.json");
  return nlohmann::json::parse(in);
}

const nlohmann::json& entry(const nlohmann::json& report, const std::string& stem) {
  for (const nlohmann::json& e : report.at("takes")) {
    if (fs::path(e.at("take").get<std::string>()).stem() == stem) return e;
  }
  static const nlohmann::json none;
  ADD_FAILURE() << "no entry for " << stem << " in " << report.dump(1);
  return none;
}

TEST_F(StreamAndBatchTest, BatchIsolatesFailuresResumesAndReports) {
  TempDir out;
  const std::string text = testing::read_text(take());
  out.write("takes/a.csv", text);
  out.write("takes/b.csv", text);
  out.write("takes/c.csv", text);
  out.write("takes/broken.csv", "time,nothing\n0,1\n");
  out.write("takes/notes.txt", "not a take");
  const std::string batch = "batch " + path("model.json") + " " + (out / "takes").string() +
                            " -o " + (out / "baked").string() + " -j 2 --tolerance-mm 0.5";

  const Invocation first = glovebake(batch);
  EXPECT_EQ(first.exit_code, 3) << first.output;  // one failed
  EXPECT_NE(first.output.find("batch: 4 takes, 4 to bake, 0 up to date, 2 workers"),
            std::string::npos)
      << first.output;
  EXPECT_NE(first.output.find("batch: FAILED " + (out / "takes/broken.csv").string() + ": "),
            std::string::npos)
      << first.output;
  EXPECT_NE(first.output.find("batch: 3 baked, 0 up to date, 1 failed"), std::string::npos)
      << first.output;
  for (const char* stem : {"a", "b", "c"})
    EXPECT_TRUE(fs::exists(out / "baked" / (std::string(stem) + ".glb"))) << stem;
  EXPECT_FALSE(fs::exists(out / "baked/broken.glb"));
  nlohmann::json report = read_report(out / "baked");
  EXPECT_EQ(report.at("format"), "glovebake-batch-report/1");
  EXPECT_EQ(report.at("settings"), "--tolerance-mm 0.5");
  EXPECT_EQ(report.at("takes").size(), 4u);
  EXPECT_EQ(entry(report, "a").at("status"), "ok");
  EXPECT_EQ(entry(report, "a").at("frames"), 480);
  EXPECT_LT(entry(report, "a").at("keys").get<int>(),
            entry(report, "a").at("keys_full").get<int>());
  EXPECT_EQ(entry(report, "a").at("bytes").get<std::uintmax_t>(),
            fs::file_size(out / "baked/a.glb"));
  EXPECT_EQ(entry(report, "broken").at("status"), "failed");
  EXPECT_NE(entry(report, "broken")
                .at("error")
                .get<std::string>()
                .find("broken.csv:line 1: no column for sensor"),
            std::string::npos);

  // Run again: only the failed take is tried; the outputs are not rewritten.
  const auto a_time = fs::last_write_time(out / "baked/a.glb");
  const Invocation second = glovebake(batch);
  EXPECT_EQ(second.exit_code, 3) << second.output;
  EXPECT_NE(second.output.find("batch: 4 takes, 1 to bake, 3 up to date"), std::string::npos)
      << second.output;
  EXPECT_EQ(fs::last_write_time(out / "baked/a.glb"), a_time);
  report = read_report(out / "baked");
  EXPECT_EQ(entry(report, "a").at("status"), "up to date");
  EXPECT_EQ(entry(report, "a").at("frames"), 480);  // carried over

  // The broken take fixed and one take edited (newer than its output): those two are baked.
  fs::remove(out / "takes/broken.csv");
  out.write("takes/b.csv", text);
  fs::last_write_time(out / "takes/b.csv",
                      fs::last_write_time(out / "baked/b.glb") + std::chrono::seconds(2));
  const Invocation third = glovebake(batch);
  EXPECT_EQ(third.exit_code, 0) << third.output;
  EXPECT_NE(third.output.find("batch: 3 takes, 1 to bake, 2 up to date"), std::string::npos)
      << third.output;
  EXPECT_NE(third.output.find("batch: ok " + (out / "takes/b.csv").string()), std::string::npos)
      << third.output;

  // Other options: nothing is up to date.
  const Invocation other =
      glovebake("batch " + path("model.json") + " '" + (out / "takes").string() + "/[ab].csv' -o " +
                (out / "baked").string() + " -j 1");
  EXPECT_EQ(other.exit_code, 0) << other.output;
  EXPECT_NE(other.output.find("batch: 2 takes, 2 to bake, 0 up to date, 1 worker"),
            std::string::npos)
      << other.output;

  // Nothing to bake is an input error.
  const Invocation none =
      glovebake("batch " + path("model.json") + " '" + (out / "takes").string() + "/*.nope' -o " +
                (out / "baked").string());
  EXPECT_EQ(none.exit_code, 3) << none.output;
  EXPECT_NE(none.output.find("names no take"), std::string::npos) << none.output;
}

// A previous report that cannot be read (hand-edited: a figure of an up-to-date take mistyped)
// is ignored with a warning naming the place, and every take is baked again.
TEST_F(StreamAndBatchTest, BatchIgnoresAnUnreadableReportNamingThePlace) {
  TempDir out;
  out.write("takes/a.csv", testing::read_text(take()));
  const std::string batch = "batch " + path("model.json") + " " + (out / "takes").string() +
                            " -o " + (out / "baked").string() + " -j 1";
  ASSERT_EQ(glovebake(batch).exit_code, 0);
  nlohmann::json report = read_report(out / "baked");
  report["takes"][0]["frames"] = "many";
  out.write("baked/batch-report.json", report.dump(1));
  const Invocation again = glovebake(batch);
  EXPECT_EQ(again.exit_code, 0) << again.output;
  const std::string report_path = (out / "baked/batch-report.json").string();
  EXPECT_NE(again.output.find("ignoring " + report_path + ":/takes/0/frames: "), std::string::npos)
      << again.output;
  EXPECT_NE(again.output.find("; baking every take"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("batch: 1 take, 1 to bake, 0 up to date"), std::string::npos)
      << again.output;
  EXPECT_EQ(entry(read_report(out / "baked"), "a").at("frames"), 480);  // rewritten, whole
}

}  // namespace
}  // namespace glovebake
