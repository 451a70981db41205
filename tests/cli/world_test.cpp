// World placement end to end: a known forearm motion — a rotation about a tilted axis and a
// swinging translation — recorded by the root segment's markers (metres, 100 Hz, starting 1.5 s
// before the glove, one marker lost for a few frames) or as a rigid body, places predict's
// markers and bake's nodes where that motion puts the at-rest hand.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/motion.h"
#include "exporter/write_gltf.h"
#include "importers/read_glove_csv.h"
#include "importers/read_gltf_motion.h"
#include "importers/read_markers.h"
#include "importers/read_mesh.h"
#include "importers/read_model.h"
#include "tests/cli/run_glovebake.h"
#include "tests/external_tools.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using testing::glovebake;
using testing::Invocation;
using testing::shell_quoted;
using testing::TempDir;

constexpr double kOffsetS = 1.5;  // root-file time = take time + 1.5 s
constexpr double kRootHz = 100.0;
// Root-file frames where the first root marker is lost: 0.05 s, under the 0.1 s default gap.
constexpr std::size_t kGapFirst = 300, kGapLast = 304;

// The known forearm motion at root-file time tau: identity at tau = 0 (the rest moment of the
// rigid-body variant), then turning about a tilted axis through the forearm's centroid `c` while
// the centroid swings and drifts.
RigidMotion known_root(double tau, const Eigen::Vector3d& c) {
  // Several frequencies, so that the angular speed pins the time offset (--root-sync auto).
  const double angle =
      0.6 * std::sin(0.7 * tau) + 0.15 * std::sin(3.1 * tau) + 0.08 * std::sin(7.3 * tau);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(angle, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Vector3d d(120.0 * std::sin(M_PI * tau), 80.0 * tau, 40.0 * (1.0 - std::cos(tau)));
  RigidMotion m;
  m.rotation = q;
  m.translation_mm = c + d - (q * c);
  return m;
}

class WorldTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const Invocation data = testing::calibrated_sample(dir_->path());
    ASSERT_EQ(data.exit_code, 0) << data.output;
    rig_ = new HandRig(read_model(path("model.json")).rig);
    const GloveTake glove = read_glove_csv(path("s/takes/fist_to_open.csv"));
    take_start_s_ = glove.times_s.front();
    take_end_s_ = glove.times_s.back();
    const Eigen::Vector3d c = pivot();
    write_marker_root(*dir_ / "root.csv", take_end_s_ + kOffsetS + 0.5, c);
    write_body_root(*dir_ / "body.csv", take_end_s_ + kOffsetS + 0.5, c);
    const Invocation rest =
        glovebake("predict " + path("model.json") + " " + take() + " -o " + path("rest.trc"));
    ASSERT_EQ(rest.exit_code, 0) << rest.output;
  }
  static void TearDownTestSuite() {
    delete rig_;
    delete dir_;
  }
  static std::string path(const std::string& name) { return (*dir_ / name).string(); }
  static std::string take() { return path("s/takes/fist_to_open.csv"); }

  static Eigen::Vector3d pivot() {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int m : rig_->segments[0].markers) sum += rig_->reference_mm[m];
    return sum / double(rig_->segments[0].markers.size());
  }

  // The root segment's markers under known_root, in metres, 100 Hz from root time 0 to `end_s`.
  static void write_marker_root(const fs::path& file, double end_s, const Eigen::Vector3d& c) {
    std::ofstream out(file);
    out << "# units: m\ntime";
    for (int m : rig_->segments[0].markers) {
      const std::string& label = rig_->marker_names[m];
      out << "," << label << "_x," << label << "_y," << label << "_z";
    }
    out << "\n";
    char cell[64];
    for (std::size_t f = 0; double(f) / kRootHz <= end_s; ++f) {
      const double tau = double(f) / kRootHz;
      std::snprintf(cell, sizeof cell, "%.6f", tau);
      out << cell;
      const RigidMotion m = known_root(tau, c);
      bool first = true;
      for (int i : rig_->segments[0].markers) {
        if (first && f >= kGapFirst && f <= kGapLast) {
          out << ",,,";
        } else {
          const Eigen::Vector3d p = 0.001 * m.apply(rig_->reference_mm[i]);
          std::snprintf(cell, sizeof cell, ",%.9f,%.9f,%.9f", p.x(), p.y(), p.z());
          out << cell;
        }
        first = false;
      }
      out << "\n";
    }
  }

  // A rigid body on the forearm: its pose B(tau) = known_root(tau) ∘ B0, B0 a pose the mocap
  // software chose (another origin and orientation than the rig's), millimetres from the header.
  static void write_body_root(const fs::path& file, double end_s, const Eigen::Vector3d& c) {
    RigidMotion b0;
    b0.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(2.0, Eigen::Vector3d(0, 1, 1).normalized()));
    b0.translation_mm = Eigen::Vector3d(350.0, -20.0, 75.0);
    std::ofstream out(file);
    out << "# units: mm\ntime,x,y,z,qw,qx,qy,qz\n";
    char row[256];
    for (std::size_t f = 0; double(f) / kRootHz <= end_s; ++f) {
      const double tau = double(f) / kRootHz;
      const RigidMotion m = known_root(tau, c);
      const Eigen::Quaterniond q = m.rotation * b0.rotation;
      const Eigen::Vector3d p = m.apply(b0.translation_mm);
      std::snprintf(row, sizeof row, "%.6f,%.9f,%.9f,%.9f,%.12f,%.12f,%.12f,%.12f\n", tau, p.x(),
                    p.y(), p.z(), q.w(), q.x(), q.y(), q.z());
      out << row;
    }
  }

  // |placed − known_root(t + offset)(rest)| per marker sample: every frame, and the frames
  // whose root time falls into the marker gap.
  struct Errors {
    std::vector<double> all, in_gap;
    double median() const {
      std::vector<double> s = all;
      std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
      return s[s.size() / 2];
    }
    double max_in_gap() const { return *std::max_element(in_gap.begin(), in_gap.end()); }
  };
  static Errors errors_against_known(const MarkerData& placed, const MarkerData& rest) {
    Errors e;
    const Eigen::Vector3d c = pivot();
    for (std::size_t f = 0; f < rest.frame_count(); ++f) {
      const double tau = take_start_s_ + rest.times_s[f] + kOffsetS;
      const RigidMotion m = known_root(tau, c);
      const bool gap =
          tau >= double(kGapFirst - 1) / kRootHz && tau <= double(kGapLast + 1) / kRootHz;
      for (std::size_t j = 0; j < rest.marker_count(); ++j) {
        if (!rest.at(f, j).allFinite()) continue;
        const double d = (placed.at(f, j) - m.apply(rest.at(f, j))).norm();
        e.all.push_back(d);
        if (gap) e.in_gap.push_back(d);
      }
    }
    return e;
  }

  static TempDir* dir_;
  static HandRig* rig_;
  static double take_start_s_, take_end_s_;
};
TempDir* WorldTest::dir_ = nullptr;
HandRig* WorldTest::rig_ = nullptr;
double WorldTest::take_start_s_ = 0.0, WorldTest::take_end_s_ = 0.0;

TEST_F(WorldTest, PredictWithRootMarkersMovesTheAtRestHandByTheKnownMotion) {
  TempDir out;
  const Invocation placed =
      glovebake("predict " + path("model.json") + " " + take() + " --root " + path("root.csv") +
                " --root-offset 1.5 -o " + (out / "placed.trc").string());
  ASSERT_EQ(placed.exit_code, 0) << placed.output;
  EXPECT_NE(placed.output.find("marker fit residual"), std::string::npos) << placed.output;
  EXPECT_NE(placed.output.find("interpolated over 1 gap of"), std::string::npos) << placed.output;
  const MarkerData rest = read_markers(path("rest.trc"));
  const Errors e = errors_against_known(read_markers(out / "placed.trc"), rest);
  ASSERT_EQ(e.all.size(), rest.frame_count() * rest.marker_count());
  ASSERT_FALSE(e.in_gap.empty());
  EXPECT_LE(e.median(), 0.1);
  EXPECT_LE(e.max_in_gap(), 1.0);
  std::cout << "root markers: median " << e.median() << " mm, max in the gap " << e.max_in_gap()
            << " mm\n";
}

TEST_F(WorldTest, PredictWithARigidBodyRestingAtTimeZeroGivesTheSamePlacement) {
  TempDir out;
  const Invocation placed =
      glovebake("predict " + path("model.json") + " " + take() + " --root " + path("body.csv") +
                " --root-rest 0 --root-offset 1.5 -o " + (out / "placed.trc").string());
  ASSERT_EQ(placed.exit_code, 0) << placed.output;
  const Errors e =
      errors_against_known(read_markers(out / "placed.trc"), read_markers(path("rest.trc")));
  EXPECT_LE(e.median(), 0.1);
  EXPECT_LE(*std::max_element(e.all.begin(), e.all.end()), 0.1);  // a body has no gap here

  // Without the rest moment the body's offset to the forearm is unknown: a usage error.
  const Invocation no_rest = glovebake("predict " + path("model.json") + " " + take() + " --root " +
                                       path("body.csv") + " -o " + (out / "x.trc").string());
  EXPECT_EQ(no_rest.exit_code, 2) << no_rest.output;
  EXPECT_NE(no_rest.output.find("--root-rest"), std::string::npos) << no_rest.output;
  EXPECT_FALSE(fs::exists(out / "x.trc"));
}

// The baked nodes carry the same world motion as predict's markers (in our reader of the file,
// and in headless Blender's world matrices), for the plain, the skinned and the Draco file.
TEST_F(WorldTest, BakedFileReadBackPutsTheMarkersWherePredictDoes) {
  TempDir out;
  const std::string root = " --root " + path("root.csv") + " --root-offset 1.5";
  const Invocation predicted = glovebake("predict " + path("model.json") + " " + take() + root +
                                         " -o " + (out / "placed.trc").string());
  ASSERT_EQ(predicted.exit_code, 0) << predicted.output;
  const MarkerData placed = read_markers(out / "placed.trc");
  for (const std::string rig_option : {"", " --rig skin", " --draco"}) {
    const fs::path file = out / (rig_option.empty()         ? "nodes.glb"
                                 : rig_option == " --draco" ? "draco.glb"
                                                            : "skin.glb");
    const Invocation baked = glovebake("bake " + path("model.json") + " " + take() + root +
                                       rig_option + " -o " + file.string());
    ASSERT_EQ(baked.exit_code, 0) << baked.output;
    const GltfMotion motion = read_gltf_motion(file);
    ASSERT_EQ(motion.animations.size(), 1u);
    const GltfAnimationSamples& a = motion.animations[0];
    ASSERT_EQ(a.times_s.size(), placed.frame_count());
    const Eigen::Matrix4d c = rig_to_gltf(GltfOptions::UpAxis::z_up), c_inverse = c.inverse();
    double max_mm = 0.0;
    for (std::size_t k = 0; k < placed.frame_count(); ++k) {
      for (const Segment& s : rig_->segments) {
        const int node = motion.find_node(s.name);
        ASSERT_GE(node, 0) << s.name;
        const Eigen::Matrix4d m = c_inverse * a.world[k * motion.nodes.size() + std::size_t(node)] *
                                  motion.nodes[std::size_t(node)].rest_world.inverse() * c;
        for (int i : s.markers) {
          const Eigen::Vector3d p = (m * rig_->reference_mm[i].homogeneous()).head<3>();
          max_mm = std::max(max_mm, (p - placed.at(k, std::size_t(i))).norm());
        }
      }
    }
    EXPECT_LE(max_mm, 0.01) << rig_option;  // float keys in metres
    if (testing::have_validator()) {
      std::string report;
      EXPECT_EQ(testing::run_command("node " + shell_quoted(testing::kExternal / "validate.mjs") +
                                         " " + shell_quoted(file),
                                     report),
                0)
          << report;
      EXPECT_NE(report.find(": 0 errors, 0 warnings"), std::string::npos) << report;
    }
    if (rig_option.empty() && testing::have_command("blender")) {
      // Blender's world matrices put the markers there too (first, middle and last key).
      std::vector<Eigen::Vector3d> pivots;
      std::vector<std::size_t> vertex_counts;
      for (const Segment& s : rig_->segments) {
        const auto& node = motion.nodes[std::size_t(motion.find_node(s.name))];
        pivots.push_back((c_inverse * node.rest_world.col(3)).head<3>());
        vertex_counts.push_back(node.positions.size());
      }
      testing::ExpectedTake expected{a.name, 120.0, placed.frame_count(), {}};
      expected.markers_mm = [&](std::size_t key, std::size_t segment) {
        std::vector<Eigen::Vector3d> markers;
        for (int i : rig_->segments[segment].markers)
          markers.push_back(placed.at(key, std::size_t(i)));
        return markers;
      };
      const fs::path expected_file = file.string() + ".expected.json";
      std::ofstream(expected_file)
          << testing::blender_expectations(*rig_, vertex_counts, std::span(&expected, 1), motion,
                                           pivots, false)
                 .dump(1);
      std::string report;
      EXPECT_EQ(
          testing::run_command(
              testing::blender_check_command(file, expected_file, GLOVEBAKE_BLENDER_DRACO), report),
          0)
          << report;
      EXPECT_NE(report.find(": " + std::to_string(3 * rig_->marker_names.size()) +
                            " marker checks, 0 failures"),
                std::string::npos)
          << report;
    }
  }
  REQUIRE_TOOL(testing::have_validator(), "node with tests/external/node_modules/gltf-validator");
  REQUIRE_TOOL(testing::have_command("blender"), "blender (Debian blender)");
}

TEST_F(WorldTest, RootFileWithoutTheRootMarkersOrTooShortIsRefusedAndNothingIsWritten) {
  TempDir out;
  const std::string output = (out / "p.trc").string();
  // Labels the file does not have.
  const Invocation labels = glovebake("predict " + path("model.json") + " " + take() + " --root " +
                                      path("root.csv") + " --root-markers a,b,c -o " + output);
  EXPECT_EQ(labels.exit_code, 3) << labels.output;
  EXPECT_NE(labels.output.find(path("root.csv")), std::string::npos) << labels.output;
  EXPECT_NE(labels.output.find("no marker a, b, c"), std::string::npos) << labels.output;
  // The take runs past the root file's end without the offset.
  const Invocation late = glovebake("predict " + path("model.json") + " " + take() + " --root " +
                                    path("root.csv") + " --root-offset 5 -o " + output);
  EXPECT_EQ(late.exit_code, 3) << late.output;
  EXPECT_NE(late.output.find("tracked only from 0.000 s to"), std::string::npos) << late.output;
  // A gap longer than --root-max-gap: an error naming the frames, or held with --root-hold.
  const Invocation gap =
      glovebake("predict " + path("model.json") + " " + take() + " --root " + path("root.csv") +
                " --root-offset 1.5 --root-max-gap 0.02 -o " + output);
  EXPECT_EQ(gap.exit_code, 3) << gap.output;
  EXPECT_NE(gap.output.find("frames 300..304"), std::string::npos) << gap.output;
  EXPECT_FALSE(fs::exists(output));
  const Invocation held =
      glovebake("predict " + path("model.json") + " " + take() + " --root " + path("root.csv") +
                " --root-offset 1.5 --root-max-gap 0.02 --root-hold -o " + output);
  EXPECT_EQ(held.exit_code, 0) << held.output;
  EXPECT_NE(held.output.find("holds the last tracked pose"), std::string::npos) << held.output;
}

// The sample's tracked forearm (roots/fist_to_open.trc: 100 Hz, 1.25 s ahead, noisy, a marker
// occluded): placed predictions are as far from the true world markers as the at-rest ones are
// from the true markers at rest — the placement adds only the forearm markers' noise.
TEST_F(WorldTest, TheSamplesTrackedForearmPlacesTheHandWhereItsTruthIs) {
  TempDir out;
  const Invocation placed = glovebake("predict " + path("model.json") + " " + take() + " --root " +
                                      path("s/roots/fist_to_open.trc") + " --root-offset 1.25 -o " +
                                      (out / "placed.trc").string());
  ASSERT_EQ(placed.exit_code, 0) << placed.output;
  const auto mean_distance = [](const MarkerData& a, const MarkerData& b) {
    double sum = 0.0;
    for (std::size_t i = 0; i < a.positions_mm.size(); ++i)
      sum += (a.positions_mm[i] - b.positions_mm[i]).norm();
    return sum / double(a.positions_mm.size());
  };
  const double at_rest =
      mean_distance(read_markers(path("rest.trc")), read_markers(path("s/truth/fist_to_open.trc")));
  const double in_world = mean_distance(read_markers(out / "placed.trc"),
                                        read_markers(path("s/truth/fist_to_open_world.trc")));
  EXPECT_NEAR(in_world, at_rest, 0.5) << "at rest " << at_rest << " mm, placed " << in_world;
  EXPECT_LT(in_world, 25.0);
}

// pose --frame with --root: the row's posed meshes moved by the forearm's motion at that row's
// root-file time (row 240 at 2 s, root time 3.5 s: a root sample, so no interpolation).
TEST_F(WorldTest, PoseFrameWithARootMovesThePosedMeshByTheForearmAtThatRowsTime) {
  TempDir out;
  const std::string frame = " --frame " + take() + ":240 ";
  const Invocation rest =
      glovebake("pose " + path("model.json") + frame + "-o " + (out / "rest.ply").string());
  ASSERT_EQ(rest.exit_code, 0) << rest.output;
  const Invocation placed =
      glovebake("pose " + path("model.json") + frame + "--root " + path("root.csv") +
                " --root-offset 1.5 -o " + (out / "placed.ply").string());
  ASSERT_EQ(placed.exit_code, 0) << placed.output;
  const TriangleMesh a = read_mesh(out / "rest.ply", 1.0), b = read_mesh(out / "placed.ply", 1.0);
  ASSERT_EQ(a.positions_mm.size(), b.positions_mm.size());
  const RigidMotion m = known_root(take_start_s_ + 2.0 + kOffsetS, pivot());
  double max_mm = 0.0;
  for (std::size_t v = 0; v < a.positions_mm.size(); ++v)
    max_mm = std::max(
        max_mm,
        (b.positions_mm[v].cast<double>() - m.apply(a.positions_mm[v].cast<double>())).norm());
  EXPECT_LE(max_mm, 1e-3);  // binary PLY floats
  // --glove has no time to place it at.
  EXPECT_EQ(glovebake("pose " + path("model.json") + " --glove 1,2 --root " + path("root.csv") +
                      " -o " + (out / "x.ply").string())
                .exit_code,
            2);
}

// inspect on a root file: its rate, span, gaps and, for markers of a model's root, the
// registration residual.
TEST_F(WorldTest, InspectReportsARootFilesGapsAndResidual) {
  const Invocation markers =
      glovebake("inspect " + path("root.csv") + " --model " + path("model.json") + " --json");
  ASSERT_EQ(markers.exit_code, 0) << markers.output;
  const nlohmann::json m = nlohmann::json::parse(markers.output);
  EXPECT_EQ(m["kind"], "root markers");
  EXPECT_NEAR(m["rate_hz"].get<double>(), kRootHz, 1e-6);
  ASSERT_EQ(m["gaps"].size(), 1u);
  EXPECT_EQ(m["gaps"][0]["first"], kGapFirst);
  EXPECT_EQ(m["gaps"][0]["last"], kGapLast);
  EXPECT_LT(m["residual_max_mm"].get<double>(), 1e-3);  // exact markers, 9 decimals of a metre
  EXPECT_TRUE(m["bad_fit_frames"].empty());

  const Invocation body = glovebake("inspect " + path("body.csv"));
  ASSERT_EQ(body.exit_code, 0) << body.output;
  EXPECT_NE(body.output.find("rigid body"), std::string::npos) << body.output;
  EXPECT_NE(body.output.find("0 gaps"), std::string::npos) << body.output;
}

// The take's own lines with IMU columns qw,qx,qy,qz appended: the orientation E · R(t + shift)
// of a sensor whose axes are the rig's at the reference pose (E: the IMU's earth frame).
std::string with_imu(const std::string& take_file, double shift_s, bool still,
                     const Eigen::Vector3d& c) {
  std::ifstream in(take_file);
  std::string line, out;
  const Eigen::Quaterniond earth(
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.2, 0.9, -0.4).normalized()));
  char cells[128];
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') {
      out += line + "\n";
    } else if (line.rfind("time", 0) == 0) {
      out += line + ",qw,qx,qy,qz\n";
    } else {
      const double t = std::stod(line.substr(0, line.find(',')));
      const Eigen::Quaterniond q = earth * known_root(still ? 0.0 : t + shift_s, c).rotation;
      std::snprintf(cells, sizeof cells, ",%.9f,%.9f,%.9f,%.9f", q.w(), q.x(), q.y(), q.z());
      out += line + cells + "\n";
    }
  }
  return out;
}

TEST_F(WorldTest, RootSyncAutoFindsTheOffsetFromTheGlovesImuAndRefusesATakeWithoutMotion) {
  TempDir out;
  std::ofstream(out / "imu.csv") << with_imu(take(), kOffsetS, false, pivot());
  const std::string common = "predict " + path("model.json") + " " + (out / "imu.csv").string() +
                             " --root " + path("root.csv") + " --root-columns qw,qx,qy,qz";
  const Invocation synced =
      glovebake(common + " --root-sync auto -o " + (out / "synced.trc").string());
  ASSERT_EQ(synced.exit_code, 0) << synced.output;
  const std::size_t at = synced.output.find("root-file time = take time + ");
  ASSERT_NE(at, std::string::npos) << synced.output;
  const double offset = std::stod(synced.output.substr(at + 29));
  EXPECT_NEAR(offset, kOffsetS, 1.0 / 120.0) << synced.output;  // within one glove frame
  const Errors e =
      errors_against_known(read_markers(out / "synced.trc"), read_markers(path("rest.trc")));
  EXPECT_LE(e.median(), 1.0);

  std::ofstream(out / "still.csv") << with_imu(take(), 0.0, true, pivot());
  const Invocation still =
      glovebake("predict " + path("model.json") + " " + (out / "still.csv").string() + " --root " +
                path("root.csv") + " --root-columns qw,qx,qy,qz --root-sync auto -o " +
                (out / "still.trc").string());
  EXPECT_EQ(still.exit_code, 3) << still.output;
  EXPECT_NE(still.output.find("no wrist motion to sync on"), std::string::npos) << still.output;
  EXPECT_NE(still.output.find("--root-offset"), std::string::npos) << still.output;
  EXPECT_FALSE(fs::exists(out / "still.trc"));
}

// Without a root file the IMU is the root: orientation only, about the forearm's centroid,
// aligned to the rig frame at --root-rest (take time 0, where the known motion is at rest).
TEST_F(WorldTest, TheGlovesImuAloneTurnsTheHandAboutTheForearm) {
  TempDir out;
  std::ofstream(out / "imu.csv") << with_imu(take(), 0.0, false, pivot());
  const Invocation placed =
      glovebake("predict " + path("model.json") + " " + (out / "imu.csv").string() +
                " --root-columns qw,qx,qy,qz --root-rest 0 -o " + (out / "imu.trc").string());
  ASSERT_EQ(placed.exit_code, 0) << placed.output;
  EXPECT_NE(placed.output.find("root from the glove's IMU"), std::string::npos) << placed.output;
  const MarkerData rest = read_markers(path("rest.trc")), turned = read_markers(out / "imu.trc");
  const Eigen::Vector3d c = pivot();
  double max_mm = 0.0;
  for (std::size_t f = 0; f < rest.frame_count(); ++f) {
    const Eigen::Quaterniond q = known_root(take_start_s_ + rest.times_s[f], c).rotation;
    for (std::size_t j = 0; j < rest.marker_count(); ++j) {
      const Eigen::Vector3d expected = q * (rest.at(f, j) - c) + c;
      max_mm = std::max(max_mm, (turned.at(f, j) - expected).norm());
    }
  }
  EXPECT_LE(max_mm, 0.01);
  const Invocation no_rest =
      glovebake("predict " + path("model.json") + " " + (out / "imu.csv").string() +
                " --root-columns qw,qx,qy,qz -o " + (out / "x.trc").string());
  EXPECT_EQ(no_rest.exit_code, 2) << no_rest.output;
}

// batch --root-dir: each take with the root file of its own name; a take without one fails,
// naming what was looked for, and the others are baked as bake --root bakes them.
TEST_F(WorldTest, BatchPairsEachTakeWithTheRootFileOfItsName) {
  TempDir out;
  fs::create_directories(out / "takes");
  fs::create_directories(out / "roots");
  fs::copy_file(take(), out / "takes/a.csv");
  fs::copy_file(take(), out / "takes/b.csv");
  fs::copy_file(path("root.csv"), out / "roots/a.csv");
  const Invocation batch = glovebake(
      "batch " + path("model.json") + " " + (out / "takes").string() + " --root-dir " +
      (out / "roots").string() + " --root-offset 1.5 -j 1 -o " + (out / "baked").string());
  EXPECT_EQ(batch.exit_code, 3) << batch.output;
  EXPECT_NE(batch.output.find("no root file for it in " + (out / "roots").string() +
                              " (looked for b.trc, b.c3d, b.csv)"),
            std::string::npos)
      << batch.output;
  EXPECT_FALSE(fs::exists(out / "baked/b.glb"));
  const nlohmann::json report =
      nlohmann::json::parse(std::ifstream(out / "baked/batch-report.json"));
  EXPECT_EQ(report["takes"][0]["root"], (out / "roots/a.csv").string());
  EXPECT_EQ(report["takes"][0]["status"], "ok");

  const Invocation bake = glovebake(
      "bake " + path("model.json") + " " + (out / "takes/a.csv").string() + " --root " +
      (out / "roots/a.csv").string() + " --root-offset 1.5 -o " + (out / "a.glb").string());
  ASSERT_EQ(bake.exit_code, 0) << bake.output;
  EXPECT_EQ(testing::read_text(out / "a.glb"), testing::read_text(out / "baked/a.glb"));

  // The same command again: a is up to date (its root file is older than its output).
  const Invocation again = glovebake(
      "batch " + path("model.json") + " " + (out / "takes").string() + " --root-dir " +
      (out / "roots").string() + " --root-offset 1.5 -j 1 -o " + (out / "baked").string());
  EXPECT_NE(again.output.find("1 up to date"), std::string::npos) << again.output;
}

}  // namespace
}  // namespace glovebake
