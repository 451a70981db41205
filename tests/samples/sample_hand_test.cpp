#include "samples/sample_hand.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "core/hand_template.h"
#include "importers/check_mesh.h"
#include "importers/read_glove_csv.h"
#include "importers/read_hand.h"
#include "importers/read_markers.h"
#include "importers/read_mesh.h"
#include "tests/samples/motion_checks.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;

// One generator shared by the tests that only read it (building it takes a moment).
const SampleHand& sample() {
  static const SampleHand hand{SampleOptions{}};
  return hand;
}

std::vector<std::string> files_under(const fs::path& dir) {
  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) files.push_back(fs::relative(entry.path(), dir).string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(SampleHand, RigHasTheEighteenSegmentsMarkersAndSensorsOfThePaper) {
  const HandRig& rig = sample().rig();
  ASSERT_EQ(rig.segments.size(), 18u);
  ASSERT_EQ(rig.marker_names.size(), 54u);
  ASSERT_EQ(rig.reference_mm.size(), 54u);
  const std::vector<std::string> sensors = {
      "thumb_roll", "thumb_mcp",       "thumb_ip",         "index_mcp",       "index_pip",
      "middle_mcp", "middle_pip",      "ring_mcp",         "ring_pip",        "little_mcp",
      "little_pip", "thumb_index_abd", "index_middle_abd", "middle_ring_abd", "ring_little_abd",
      "palm_arch",  "wrist_flex",      "wrist_abd"};
  EXPECT_EQ(rig.sensors, sensors);

  // A valid tree: one root first, parents before children, every marker used once.
  EXPECT_EQ(rig.segments[0].name, "forearm");
  EXPECT_EQ(rig.segments[0].parent, -1);
  EXPECT_EQ(rig.segments[0].sensor, -1);
  std::set<int> used;
  for (std::size_t i = 0; i < rig.segments.size(); ++i) {
    const Segment& s = rig.segments[i];
    if (i > 0) {
      EXPECT_GE(s.parent, 0) << s.name;
      EXPECT_LT(s.parent, static_cast<int>(i)) << s.name;
      EXPECT_GE(s.sensor, 0) << s.name;
    }
    ASSERT_EQ(s.markers.size(), 3u);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(rig.marker_names[s.markers[k]], s.name + "_" + std::to_string(k + 1));
      EXPECT_TRUE(used.insert(s.markers[k]).second);
    }
  }
  EXPECT_EQ(used.size(), 54u);

  auto parent_of = [&](const char* name) {
    return rig.segments[rig.segments[rig.find_segment(name)].parent].name;
  };
  auto sensor_of = [&](const char* name) {
    return rig.sensors[rig.segments[rig.find_segment(name)].sensor];
  };
  EXPECT_EQ(parent_of("palm"), "forearm");
  EXPECT_EQ(parent_of("palm_ulnar"), "palm");
  EXPECT_EQ(parent_of("index_prox"), "palm");
  EXPECT_EQ(parent_of("middle_prox"), "palm");
  EXPECT_EQ(parent_of("ring_prox"), "palm_ulnar");
  EXPECT_EQ(parent_of("little_prox"), "palm_ulnar");
  EXPECT_EQ(parent_of("thumb_meta"), "palm");
  EXPECT_EQ(parent_of("thumb_dist"), "thumb_prox");
  EXPECT_EQ(parent_of("little_dist"), "little_mid");
  EXPECT_EQ(sensor_of("palm"), "wrist_flex");
  EXPECT_EQ(sensor_of("palm_ulnar"), "palm_arch");
  EXPECT_EQ(sensor_of("thumb_meta"), "thumb_roll");
  EXPECT_EQ(sensor_of("thumb_prox"), "thumb_mcp");
  EXPECT_EQ(sensor_of("thumb_dist"), "thumb_ip");
  EXPECT_EQ(sensor_of("middle_prox"), "middle_mcp");
  EXPECT_EQ(sensor_of("middle_mid"), "middle_pip");
  EXPECT_EQ(sensor_of("middle_dist"), "middle_pip");  // no DIP sensor
}

TEST(SampleHand, HandHasAdultDimensions) {
  const auto p0 = sample().true_markers_mm(HandPosture{});
  const HandRig& rig = sample().rig();
  // Wrist (origin) to the middle fingertip marker and the hand's breadth over the knuckles.
  const Vector3d tip = p0[rig.find_marker("middle_dist_3")];
  EXPECT_GT(tip.y(), 170.0);
  EXPECT_LT(tip.y(), 200.0);
  const double breadth =
      p0[rig.find_marker("palm_ulnar_2")].x() - p0[rig.find_marker("palm_1")].x();
  EXPECT_GT(breadth, 45.0);
  EXPECT_LT(breadth, 75.0);
}

TEST(SampleHand, MarkersAreWellSpreadAndSitOnTheDorsalSkin) {
  const HandRig& rig = sample().rig();
  const auto p0 = sample().true_markers_mm(HandPosture{});
  for (std::size_t s = 0; s < rig.segments.size(); ++s) {
    const auto& m = rig.segments[s].markers;
    const Vector3d a = p0[m[0]], b = p0[m[1]], c = p0[m[2]];
    const double min_side = std::min({(a - b).norm(), (b - c).norm(), (c - a).norm()});
    const double max_side = std::max({(a - b).norm(), (b - c).norm(), (c - a).norm()});
    const double height = (b - a).cross(c - a).norm() / max_side;  // smallest altitude
    EXPECT_GE(min_side, 7.0) << rig.segments[s].name;
    EXPECT_GE(height, 5.0) << rig.segments[s].name;
    // Each marker is lifted 2.5 mm off its own mesh: the nearest vertex is about that far.
    const TriangleMesh& mesh = sample().meshes()[s];
    for (int k : m) {
      double nearest = 1e9;
      for (const auto& v : mesh.positions_mm)
        nearest = std::min(nearest, (v.cast<double>() - p0[k]).norm());
      EXPECT_GT(nearest, 1.5) << rig.marker_names[k];
      EXPECT_LT(nearest, 4.5) << rig.marker_names[k];
    }
  }
  // The rig's reference is the averaged static capture: within the averaged noise of the truth.
  for (std::size_t m = 0; m < p0.size(); ++m) EXPECT_LT((rig.reference_mm[m] - p0[m]).norm(), 0.2);
}

TEST(SampleHand, MeshesAreClosedOrientedAndClean) {
  const HandRig& rig = sample().rig();
  ASSERT_EQ(sample().meshes().size(), 18u);
  for (std::size_t s = 0; s < rig.segments.size(); ++s) {
    const TriangleMesh& mesh = sample().meshes()[s];
    SCOPED_TRACE(rig.segments[s].name);
    EXPECT_GE(mesh.triangles.size(), 300u);
    EXPECT_LE(mesh.triangles.size(), 5000u);
    ASSERT_EQ(mesh.normals.size(), mesh.vertex_count());
    // Every directed edge once and its reverse once: closed, manifold, consistently oriented.
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
    double volume = 0.0;
    for (const auto& t : mesh.triangles) {
      for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
      const Vector3d a = mesh.positions_mm[t[0]].cast<double>(),
                     b = mesh.positions_mm[t[1]].cast<double>(),
                     c = mesh.positions_mm[t[2]].cast<double>();
      volume += a.dot(b.cross(c)) / 6.0;
      EXPECT_GT((b - a).cross(c - a).norm(), 1e-6);
    }
    std::size_t unmatched = 0;
    for (const auto& [edge, count] : directed) {
      if (count != 1 || !directed.count({edge.second, edge.first})) ++unmatched;
    }
    EXPECT_EQ(unmatched, 0u);
    // Euler characteristic of a sphere: V - E + F = 2.
    const long euler = static_cast<long>(mesh.vertex_count()) -
                       static_cast<long>(directed.size() / 2) +
                       static_cast<long>(mesh.triangles.size());
    EXPECT_EQ(euler, 2);
    EXPECT_GT(volume, 0.0);

    const MeshReport report = check_mesh(mesh);
    EXPECT_TRUE(report.closed);
    EXPECT_TRUE(report.outward);
    EXPECT_FALSE(report.self_intersecting);
    EXPECT_EQ(report.degenerate_triangles, 0u);
    EXPECT_NEAR(report.volume_mm3, volume, 1e-6 * volume);
  }
  // Plausible volumes: a distal phalanx is a few cm³, the forearm stub a few hundred.
  auto volume_of = [&](const char* name) {
    return check_mesh(sample().meshes()[rig.find_segment(name)]).volume_mm3;
  };
  EXPECT_GT(volume_of("index_dist"), 1500.0);
  EXPECT_LT(volume_of("index_dist"), 6000.0);
  EXPECT_GT(volume_of("palm"), 40000.0);
  EXPECT_LT(volume_of("palm"), 120000.0);
  EXPECT_GT(volume_of("forearm"), 150000.0);
}

TEST(SampleHand, GloveCountsAreBytes) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 200; ++i) {
    const auto counts = sample().glove_counts(sample().random_posture(rng), rng);
    ASSERT_EQ(counts.size(), 18u);
    for (double v : counts) {
      EXPECT_EQ(v, std::round(v));
      EXPECT_GE(v, 0.0);
      EXPECT_LE(v, 255.0);
    }
  }
  for (const SampleExample& ex : sample().examples()) {
    ASSERT_EQ(ex.glove.sensors, sample().rig().sensors);
    for (double v : ex.glove.values) {
      EXPECT_EQ(v, std::round(v));
      EXPECT_GE(v, 0.0);
      EXPECT_LE(v, 255.0);
    }
  }
}

TEST(SampleHand, GloveIsNonLinearCrossCoupledAndNoisy) {
  const SampleHand& hand = sample();
  const int index_mcp = hand.rig().find_sensor("index_mcp");
  const int index_pip = hand.rig().find_sensor("index_pip");
  auto phi_at = [&](int dof, double deg) {
    HandPosture p;
    p.angles_deg[dof] = deg;
    return hand.true_phi(p);
  };
  // Monotone but not linear in its own joint.
  const double v0 = phi_at(kIndexMcp, 0)[index_mcp], v45 = phi_at(kIndexMcp, 45)[index_mcp],
               v90 = phi_at(kIndexMcp, 90)[index_mcp];
  EXPECT_GT(std::abs(v90 - v0), 60.0);
  EXPECT_GT(std::abs((v90 - v45) - (v45 - v0)), 1.0);
  // The PIP sensor reads a little of the MCP joint.
  EXPECT_GT(std::abs(phi_at(kIndexMcp, 90)[index_pip] - phi_at(kIndexMcp, 0)[index_pip]), 3.0);
  // Repeated readings of one posture differ (noise), but only by a few counts.
  std::mt19937_64 rng(3);
  const HandPosture p = hand.examples()[1].glove_posture;
  std::set<std::vector<double>> readings;
  for (int i = 0; i < 20; ++i) {
    const auto counts = hand.glove_counts(p, rng);
    const auto truth = hand.true_phi(p);
    for (std::size_t s = 0; s < counts.size(); ++s) EXPECT_LE(std::abs(counts[s] - truth[s]), 4.0);
    readings.insert(counts);
  }
  EXPECT_GT(readings.size(), 1u);
}

TEST(SampleHand, SameSeedGivesTheSameDataAndOtherSeedsOtherData) {
  SampleOptions options;
  options.seed = 42;
  const SampleHand a(options), b(options);
  options.seed = 43;
  const SampleHand c(options);
  ASSERT_EQ(a.examples().size(), 16u);
  for (std::size_t k = 0; k < a.examples().size(); ++k) {
    EXPECT_EQ(a.examples()[k].example.phi, b.examples()[k].example.phi);
    EXPECT_EQ(a.examples()[k].example.markers_mm, b.examples()[k].example.markers_mm);
    EXPECT_EQ(a.examples()[k].glove.values, b.examples()[k].glove.values);
  }
  EXPECT_NE(a.examples()[0].example.markers_mm, c.examples()[0].example.markers_mm);
  EXPECT_NE(a.examples()[0].glove.values, c.examples()[0].glove.values);
  EXPECT_NE(a.rig().reference_mm, c.rig().reference_mm);
}

TEST(SampleHand, WrittenFilesAreByteIdenticalForTheSameSeed) {
  testing::TempDir dir;
  SampleOptions options;
  options.seed = 5;
  options.long_take_seconds = 3.0;
  write_sample_hand(dir / "a", options);
  write_sample_hand(dir / "b", options);
  options.seed = 6;
  write_sample_hand(dir / "c", options);

  const auto files = files_under(dir / "a");
  EXPECT_EQ(files, files_under(dir / "b"));
  EXPECT_EQ(files, files_under(dir / "c"));
  for (const char* expected :
       {"hand.json", "camera.json", "reference.trc", "examples.json", "meshes/forearm.ply",
        "meshes/little_dist.ply", "examples/cylinder_50_power.glove.csv",
        "examples/cylinder_50_power.trc", "eval/eval.json", "eval/bottle_60.glove.csv",
        "eval/bottle_60.trc", "takes/fist_to_open.csv", "takes/long_3s.csv",
        "truth/fist_to_open.trc", "truth/truth.json", "roots/fist_to_open.trc",
        "truth/fist_to_open_world.trc"}) {
    EXPECT_TRUE(std::find(files.begin(), files.end(), expected) != files.end()) << expected;
  }
  // ... + root and world truth, + the studio camera
  EXPECT_EQ(files.size(), 3u + 18u + 2u * 16u + 3u + 2u + 2u + 2u + 1u);
  std::size_t differing = 0;
  for (const std::string& file : files) {
    const std::string text = testing::read_text(dir / "a" / file);
    EXPECT_EQ(text, testing::read_text(dir / "b" / file)) << file;
    if (text != testing::read_text(dir / "c" / file)) ++differing;
  }
  // Another seed changes every capture and take; only the meshes, the rig JSON, the
  // manifests (names and paths) and the camera stay the same.
  EXPECT_EQ(differing, files.size() - 18u - 3u - 1u);
}

TEST(SampleHand, SegmentMarkersAreRigidAcrossPostures) {
  const SampleHand& hand = sample();
  const auto p0 = hand.true_markers_mm(HandPosture{});
  std::mt19937_64 rng(11);
  std::vector<HandPosture> postures;
  for (int i = 0; i < 20; ++i) postures.push_back(hand.random_posture(rng));
  for (const auto& ex : hand.examples()) postures.push_back(ex.marker_posture);
  for (const HandPosture& posture : postures) {
    const auto p = hand.true_markers_mm(posture);
    const auto motions = hand.segment_motions(posture);
    for (std::size_t s = 0; s < hand.rig().segments.size(); ++s) {
      const auto& m = hand.rig().segments[s].markers;
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR((p[m[i]] - p[m[(i + 1) % 3]]).norm(), (p0[m[i]] - p0[m[(i + 1) % 3]]).norm(),
                    1e-9);
        EXPECT_LT((motions[s].apply(p0[m[i]]) - p[m[i]]).norm(), 1e-9);
      }
    }
  }
  const auto root = hand.segment_motions(postures[0])[0];
  EXPECT_LT(root.translation_mm.norm(), 1e-12);
  EXPECT_NEAR(std::abs(root.rotation.w()), 1.0, 1e-12);
}

TEST(SampleHand, JointsSlideSoNoFixedPointExplainsTheFlexion) {
  const SampleHand& hand = sample();
  struct Case {
    const char* segment;
    int dof;
    double from_deg, to_deg;
    double min_residual_mm;  // the big joints slide most; DIP, IP and the palm arch glide less
  };
  const Case cases[] = {
      {"palm", kWristFlex, -60, 60, 1.0},      {"palm_ulnar", kPalmArch, 0, 30, 0.25},
      {"thumb_meta", kThumbRoll, 0, 70, 1.0},  {"thumb_prox", kThumbMcp, 0, 60, 1.0},
      {"thumb_dist", kThumbIp, 0, 80, 0.25},   {"index_prox", kIndexMcp, 0, 90, 1.0},
      {"index_mid", kIndexPip, 0, 100, 1.0},   {"index_dist", kIndexDip, 0, 70, 0.25},
      {"middle_prox", kMiddleMcp, 0, 90, 1.0}, {"ring_prox", kRingMcp, 0, 90, 1.0},
      {"little_prox", kLittleMcp, 0, 90, 1.0}, {"little_mid", kLittlePip, 0, 100, 1.0}};
  for (const Case& c : cases) {
    const int s = hand.rig().find_segment(c.segment);
    const int parent = hand.rig().segments[s].parent;
    std::vector<Eigen::Isometry3d> relative;
    for (int i = 0; i <= 10; ++i) {
      HandPosture p;
      p.angles_deg[c.dof] = c.from_deg + (c.to_deg - c.from_deg) * i / 10.0;
      const auto motions = hand.segment_motions(p);
      relative.push_back(isometry(motions[parent]).inverse() * isometry(motions[s]));
    }
    EXPECT_GT(fixed_point_residual_mm(relative), c.min_residual_mm) << c.segment;
  }
  // The measure itself: rotations about one fixed point leave no residual.
  std::vector<Eigen::Isometry3d> point_joint;
  const Vector3d centre(3, 90, -1);
  for (int i = 0; i <= 10; ++i) {
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    m.linear() = Eigen::AngleAxisd(0.15 * i, Vector3d(-1, 0.1, 0).normalized()).matrix();
    m.translation() = centre - m.linear() * centre;
    point_joint.push_back(m);
  }
  EXPECT_LT(fixed_point_residual_mm(point_joint), 1e-9);
}

TEST(SampleHand, SegmentsAlsoMoveWithDofsOfOtherSensors) {
  // index_prox is driven by index_mcp, but abduction (read by the abduction sensors) moves it.
  const SampleHand& hand = sample();
  HandPosture abducted;
  abducted.angles_deg[kIndexAbd] = 15.0;
  const int s = hand.rig().find_segment("index_prox");
  const auto moved = hand.true_markers_mm(abducted);
  const auto still = hand.true_markers_mm(HandPosture{});
  EXPECT_GT(
      (moved[hand.rig().segments[s].markers[2]] - still[hand.rig().segments[s].markers[2]]).norm(),
      5.0);
  const auto phi_moved = hand.true_phi(abducted), phi_still = hand.true_phi(HandPosture{});
  EXPECT_LT(std::abs(phi_moved[hand.rig().find_sensor("index_mcp")] -
                     phi_still[hand.rig().find_sensor("index_mcp")]),
            1e-9);
  EXPECT_GT(std::abs(phi_moved[hand.rig().find_sensor("index_middle_abd")] -
                     phi_still[hand.rig().find_sensor("index_middle_abd")]),
            5.0);
}

TEST(SampleHand, ExamplesAgreeWithTheirTruth) {
  const SampleHand& hand = sample();
  ASSERT_EQ(hand.examples().size(), 16u);
  std::set<std::string> names;
  for (const SampleExample* ex : [&] {
         std::vector<const SampleExample*> all;
         for (const auto& e : hand.examples()) all.push_back(&e);
         all.push_back(&hand.evaluation());
         return all;
       }()) {
    SCOPED_TRACE(ex->example.name);
    EXPECT_TRUE(names.insert(ex->example.name).second);
    ASSERT_EQ(ex->example.phi.size(), 18u);
    ASSERT_EQ(ex->example.markers_mm.size(), 54u);
    EXPECT_EQ(ex->glove.frame_count(), 201u);
    EXPECT_DOUBLE_EQ(ex->glove.times_s.back(), 2.0);
    EXPECT_EQ(ex->markers.frame_count(), 100u);
    EXPECT_EQ(ex->markers.rate_hz, 100.0);
    for (std::size_t s = 0; s < 18; ++s)
      EXPECT_LE(std::abs(ex->example.phi[s] - ex->true_phi[s]), 3.0);
    // The capture is the reproduced posture plus tremor and its slow drift (which does not
    // average out in 1 s), placed in the capture volume, plus marker noise.
    const auto truth = hand.true_markers_mm(ex->marker_posture);
    double sum = 0.0;
    for (std::size_t m = 0; m < 54; ++m) {
      const double error = (ex->example.markers_mm[m] - ex->placement.apply(truth[m])).norm();
      EXPECT_LT(error, 2.5);
      sum += error;
    }
    EXPECT_LT(sum / 54.0, 1.0);
    // Reproduction error: a few degrees, never more than 2.5 sd except on a negative finger.
    double worst = 0.0;
    for (int d = 0; d < kDofCount; ++d) {
      worst = std::max(
          worst, std::abs(ex->marker_posture.angles_deg[d] - ex->glove_posture.angles_deg[d]));
    }
    EXPECT_GT(worst, 0.5);
    if (!ex->negative) {
      EXPECT_LE(worst, 2.5 * hand.options().reproduction_error_deg + 1e-9);
    }
  }
  EXPECT_TRUE(names.count("lateral_pinch") && names.count("tripod") && names.count("hook") &&
              names.count("flat_hand") && names.count("fist"));
  EXPECT_FALSE(hand.evaluation().negative);
}

TEST(SampleHand, DipFollowsPipOnlyLoosely) {
  int varied = 0;
  for (const auto& ex : sample().examples()) {
    for (int abd : {kIndexAbd, kMiddleAbd, kRingAbd, kLittleAbd}) {
      const double pip = ex.glove_posture.angles_deg[abd + 2],
                   dip = ex.glove_posture.angles_deg[abd + 3];
      if (std::abs(dip - 2.0 / 3.0 * pip) > 1.0) ++varied;
      EXPECT_LT(std::abs(dip - 2.0 / 3.0 * pip), 40.0);
    }
  }
  EXPECT_GT(varied, 16);
}

// Per finger, the worst error of its phalanges' markers when the palm part it hangs from is
// aligned with the glove-consistent posture (the paper registers each segment to its parent);
// the worst of the four fingers, mm. (The thumb is left out: a negative example is a finger,
// and the thumb's four-DOF chain carries the most ordinary reproduction error.)
double worst_finger_error_mm(const SampleHand& hand, const SampleExample& ex) {
  const HandRig& rig = hand.rig();
  const auto truth = hand.true_markers_mm(ex.glove_posture);
  double worst = 0.0;
  for (const std::string finger : {"index", "middle", "ring", "little"}) {
    const int base = rig.find_segment(finger + "_prox");
    const auto& parent = rig.segments[rig.segments[base].parent].markers;
    const auto align = fit_rigid(pick(ex.example.markers_mm, parent), pick(truth, parent));
    for (const Segment& seg : rig.segments) {
      if (seg.name.rfind(finger + "_", 0) != 0) continue;
      for (int m : seg.markers)
        worst = std::max(worst, (align * ex.example.markers_mm[m] - truth[m]).norm());
    }
  }
  return worst;
}

TEST(SampleHand, NegativeExamplesAreClearlyOff) {
  for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
    SampleOptions options;
    options.seed = seed;
    const SampleHand hand(options);
    double worst_positive = 0.0, least_negative = 1e9;
    int negatives = 0;
    for (const SampleExample& ex : hand.examples()) {
      const double error = worst_finger_error_mm(hand, ex);
      if (ex.negative) {
        ++negatives;
        least_negative = std::min(least_negative, error);
        EXPECT_GE(std::abs(ex.negative_mcp_deg), options.negative_min_deg);
        EXPECT_LE(std::abs(ex.negative_pip_deg), options.negative_max_deg);
      } else {
        worst_positive = std::max(worst_positive, error);
      }
    }
    EXPECT_EQ(negatives, 2);
    EXPECT_GT(least_negative, 2.0 * worst_positive) << "seed " << seed;
    EXPECT_GT(worst_positive, 1.0) << "seed " << seed;  // reproduction error is there too
  }
  SampleOptions none;
  none.negative_examples = 0;
  const SampleHand clean(none);
  for (const auto& ex : clean.examples()) EXPECT_FALSE(ex.negative);
}

TEST(SampleHand, RandomPosturesStayWithinTheExamples) {
  const SampleHand& hand = sample();
  std::mt19937_64 rng(19), again(19);
  for (int i = 0; i < 100; ++i) {
    const HandPosture p = hand.random_posture(rng);
    EXPECT_EQ(p.angles_deg, hand.random_posture(again).angles_deg);
    for (int d = 0; d < kDofCount; ++d) {
      double lo = 1e9, hi = -1e9;
      for (const auto& ex : hand.examples()) {
        lo = std::min(lo, ex.glove_posture.angles_deg[d]);
        hi = std::max(hi, ex.glove_posture.angles_deg[d]);
      }
      EXPECT_GE(p.angles_deg[d], lo) << dof_name(d);
      EXPECT_LE(p.angles_deg[d], hi) << dof_name(d);
    }
  }
}

TEST(SampleHand, FistToOpenTakeMovesSmoothlyFromFistToPoseZero) {
  const SampleHand& hand = sample();
  const SampleTake& take = hand.fist_to_open();
  ASSERT_EQ(take.glove.frame_count(), 480u);
  ASSERT_EQ(take.postures.size(), 480u);
  ASSERT_EQ(take.true_markers.frame_count(), 480u);
  EXPECT_EQ(take.glove.name, "fist_to_open");
  EXPECT_DOUBLE_EQ(take.glove.times_s[120], 1.0);
  EXPECT_EQ(take.true_markers.times_s, take.glove.times_s);
  EXPECT_GT(take.postures.front().angles_deg[kMiddleMcp], 80.0);
  EXPECT_LT(std::abs(take.postures.back().angles_deg[kMiddleMcp]), 2.0);
  const auto tip_of = [&](std::size_t f) {
    return take.true_markers.at(f, hand.rig().find_marker("index_dist_3"));
  };
  double biggest_step = 0.0;
  for (std::size_t f = 0; f < 480; ++f) {
    const auto truth = hand.true_markers_mm(take.postures[f]);
    for (std::size_t m = 0; m < 54; ++m) ASSERT_EQ(take.true_markers.at(f, m), truth[m]);
    if (f > 0) biggest_step = std::max(biggest_step, (tip_of(f) - tip_of(f - 1)).norm());
  }
  EXPECT_LT(biggest_step, 3.0);  // mm per 1/120 s: smooth
  EXPECT_GT((tip_of(0) - tip_of(479)).norm(), 80.0);
}

TEST(SampleHand, LongTakeHasTheAskedLength) {
  SampleOptions options;
  options.long_take_rate_hz = 60.0;
  const SampleHand hand(options);
  const SampleTake take = hand.long_take(10.0);
  EXPECT_EQ(take.glove.name, "long_10s");
  ASSERT_EQ(take.glove.frame_count(), 600u);
  EXPECT_EQ(take.glove.values, hand.long_take(10.0).glove.values);
  // It moves: the index MCP sensor spans a good part of its range.
  const auto channel = take.glove.channel(hand.rig().find_sensor("index_mcp"));
  const auto [lo, hi] = std::minmax_element(channel.begin(), channel.end());
  EXPECT_GT(*hi - *lo, 20.0);
}

TEST(SampleHand, WrittenFilesReadBackAsTheSameRigAndExamples) {
  testing::TempDir dir;
  const SampleHand& hand = sample();
  const HandRig written = write_sample_hand(dir.path(), hand);

  const HandRig rig = read_hand(dir / "hand.json");
  EXPECT_EQ(rig.name, hand.rig().name);
  EXPECT_EQ(rig.sensors, hand.rig().sensors);
  EXPECT_EQ(rig.marker_names, hand.rig().marker_names);
  EXPECT_EQ(rig.reference_mm, hand.rig().reference_mm);
  EXPECT_EQ(rig.mesh_units_to_mm, 1.0);
  ASSERT_EQ(rig.segments.size(), hand.rig().segments.size());
  for (std::size_t s = 0; s < rig.segments.size(); ++s) {
    EXPECT_EQ(rig.segments[s].name, hand.rig().segments[s].name);
    EXPECT_EQ(rig.segments[s].parent, hand.rig().segments[s].parent);
    EXPECT_EQ(rig.segments[s].sensor, hand.rig().segments[s].sensor);
    EXPECT_EQ(rig.segments[s].markers, hand.rig().segments[s].markers);
    EXPECT_TRUE(fs::equivalent(rig.segments[s].mesh_path, written.segments[s].mesh_path));
    const TriangleMesh mesh = read_mesh(rig.segments[s].mesh_path);
    EXPECT_EQ(mesh.positions_mm, hand.meshes()[s].positions_mm);
    EXPECT_EQ(mesh.triangles, hand.meshes()[s].triangles);
  }

  const ExampleSet set = read_examples(dir / "examples.json", rig);
  EXPECT_TRUE(fs::equivalent(set.hand_path, dir / "hand.json"));
  ASSERT_EQ(set.examples.size(), 16u);
  for (std::size_t k = 0; k < 16; ++k) {
    EXPECT_EQ(set.examples[k].name, hand.examples()[k].example.name);
    EXPECT_EQ(set.examples[k].phi, hand.examples()[k].example.phi);
    EXPECT_EQ(set.examples[k].markers_mm, hand.examples()[k].example.markers_mm);
  }
  const ExampleSet eval = read_examples(dir / "eval" / "eval.json", rig);
  ASSERT_EQ(eval.examples.size(), 1u);
  EXPECT_EQ(eval.examples[0].name, hand.evaluation().example.name);
  EXPECT_EQ(eval.examples[0].phi, hand.evaluation().example.phi);
  EXPECT_EQ(eval.examples[0].markers_mm, hand.evaluation().example.markers_mm);

  const GloveTake take = read_glove_csv(dir / "takes" / "fist_to_open.csv");
  EXPECT_EQ(take.sensors, hand.fist_to_open().glove.sensors);
  EXPECT_EQ(take.times_s, hand.fist_to_open().glove.times_s);
  EXPECT_EQ(take.values, hand.fist_to_open().glove.values);
  const MarkerData truth = read_markers(dir / "truth" / "fist_to_open.trc");
  EXPECT_EQ(truth.labels, hand.rig().marker_names);
  EXPECT_EQ(truth.positions_mm, hand.fist_to_open().true_markers.positions_mm);
  EXPECT_EQ(truth.rate_hz, 120.0);
}

// `glovebake rig` builds a performer's rig from the standard template; the sample hand is it:
// the same segments in the same order, parents, driving sensors, glove order and marker names.
TEST(SampleHand, TheRigIsTheStandardTemplate) {
  const HandRig& rig = sample().rig();
  const auto segments = template_segments();
  ASSERT_EQ(rig.segments.size(), segments.size());
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const Segment& s = rig.segments[i];
    SCOPED_TRACE(s.name);
    EXPECT_EQ(s.name, segments[i].name);
    EXPECT_EQ(s.parent < 0 ? std::string() : rig.segments[std::size_t(s.parent)].name,
              segments[i].parent);
    EXPECT_EQ(s.sensor < 0 ? std::string() : rig.sensors[std::size_t(s.sensor)],
              segments[i].sensor);
    ASSERT_EQ(s.markers.size(), std::size_t(kTemplateMarkersPerSegment));
    for (int k = 0; k < kTemplateMarkersPerSegment; ++k)
      EXPECT_EQ(rig.marker_names[std::size_t(s.markers[std::size_t(k)])],
                s.name + "_" + std::to_string(k + 1));
  }
  const auto sensors = template_sensors();
  ASSERT_EQ(rig.sensors.size(), sensors.size());
  for (std::size_t k = 0; k < sensors.size(); ++k) EXPECT_EQ(rig.sensors[k], sensors[k]);
}

}  // namespace
}  // namespace glovebake
