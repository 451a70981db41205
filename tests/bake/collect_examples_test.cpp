// glovebake examples as a library: the steadiest windows of known holds, the sample's session
// folder giving the shipped examples (markers exactly, glove within the hold's noise), a session
// with motion before and after each hold, and every problem named with its file and place.

#include "bake/collect_examples.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bake/steady_window.h"
#include "exporter/write_glove_csv.h"
#include "exporter/write_markers.h"
#include "importers/read_glove_csv.h"
#include "importers/read_hand.h"
#include "importers/read_markers.h"
#include "posing/calibrate.h"
#include "samples/sample_hand.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

GloveTake uniform_take(std::size_t frames, double rate_hz, std::size_t sensors) {
  GloveTake take;
  take.name = "hold";
  for (std::size_t s = 0; s < sensors; ++s) take.sensors.push_back("s" + std::to_string(s));
  for (std::size_t f = 0; f < frames; ++f) take.times_s.push_back(double(f) / rate_hz);
  take.values.assign(frames * sensors, 0.0);
  return take;
}

MarkerData capture(std::size_t frames, double rate_hz, std::size_t markers) {
  MarkerData data;
  for (std::size_t m = 0; m < markers; ++m) data.labels.push_back("m" + std::to_string(m));
  data.rate_hz = rate_hz;
  for (std::size_t f = 0; f < frames; ++f) data.times_s.push_back(double(f) / rate_hz);
  data.positions_mm.assign(frames * markers, Eigen::Vector3d::Zero());
  return data;
}

TEST(SteadiestGloveWindow, FindsTheSteadyPartBetweenTheMotions) {
  // 3 s at 100 Hz: a reach (0..1 s), a steady hold (1..2.2 s), a release.
  GloveTake take = uniform_take(301, 100.0, 2);
  for (std::size_t f = 0; f < 301; ++f) {
    const double t = take.times_s[f];
    const double motion = t < 1.0 ? 40.0 * (1.0 - t) : t > 2.2 ? 30.0 * (t - 2.2) : 0.0;
    take.channel(0)[f] = 120.0 + motion;
    take.channel(1)[f] = 80.0 - motion;
  }
  const auto window = steadiest_glove_window(take, 1.0);
  ASSERT_TRUE(window);
  EXPECT_EQ(window->first, 100u);  // the earliest of the equally steady windows
  EXPECT_EQ(window->last, 200u);
  EXPECT_DOUBLE_EQ(window->t0_s, 1.0);
  EXPECT_DOUBLE_EQ(window->t1_s, 2.0);
  EXPECT_EQ(window->spread, 0.0);
  EXPECT_EQ(window->max_range, 0.0);

  // One count of noise at 1.05 s moves the window past it, still inside the hold.
  take.channel(1)[105] = 81.0;
  const auto later = steadiest_glove_window(take, 1.0);
  ASSERT_TRUE(later);
  EXPECT_EQ(later->first, 106u);
  EXPECT_EQ(later->last, 206u);  // 2.06 s, before the release
  EXPECT_EQ(later->spread, 0.0);
}

TEST(SteadiestGloveWindow, SkipsDropoutsAndNeedsEverySensor) {
  GloveTake take = uniform_take(201, 100.0, 1);
  for (std::size_t f = 0; f < 201; ++f) take.channel(0)[f] = f < 50 ? double(f) : 50.0;
  take.channel(0)[120] = NAN;  // a dropout inside the steady part changes nothing
  auto window = steadiest_glove_window(take, 1.0);
  ASSERT_TRUE(window);
  EXPECT_EQ(window->first, 50u);  // from row 50 on the value is 50; row 49 is 49
  EXPECT_EQ(window->spread, 0.0);
  // The window is 1 s of time, not 101 rows: a hold at 50 Hz gives 51 rows.
  GloveTake slow = uniform_take(101, 50.0, 1);
  window = steadiest_glove_window(slow, 1.0);
  ASSERT_TRUE(window);
  EXPECT_EQ(window->last - window->first, 50u);
  EXPECT_FALSE(steadiest_glove_window(slow, 2.5));  // the hold is 2 s long
  for (double& v : slow.channel(0)) v = NAN;
  EXPECT_FALSE(steadiest_glove_window(slow, 1.0));  // a sensor never sampled
}

TEST(SteadiestMarkerWindow, AvoidsMotionAndGaps) {
  // 200 frames: the hand settles over frames 0..49, then holds; marker 1 is occluded 120..130.
  MarkerData data = capture(200, 100.0, 2);
  for (std::size_t f = 0; f < 200; ++f) {
    const double settle = f < 50 ? 0.2 * double(50 - f) : 0.0;
    data.at(f, 0) = Eigen::Vector3d(1000.0 + settle, 2000.0, 900.0);
    data.at(f, 1) = Eigen::Vector3d(1030.0, 2000.0 - settle, 905.0);
  }
  for (std::size_t f = 120; f <= 130; ++f) data.at(f, 1) = Eigen::Vector3d::Constant(NAN);
  const std::vector<std::size_t> both = {0, 1};
  // Rows 50..119 are the only 70 steady frames with both markers (131..199 are 69).
  auto window = steadiest_marker_window(data, both, 70);
  ASSERT_TRUE(window);
  EXPECT_EQ(window->first, 50u);
  EXPECT_EQ(window->last, 119u);
  EXPECT_NEAR(window->spread_mm2, 0.0, 1e-9);
  // 71 frames: no steady run is that long; the least settling one ends just before the gap.
  window = steadiest_marker_window(data, both, 71);
  ASSERT_TRUE(window);
  EXPECT_EQ(window->first, 49u);
  EXPECT_EQ(window->last, 119u);
  // Without marker 1 the gap does not count: the window may run through it.
  const std::vector<std::size_t> first_only = {0};
  window = steadiest_marker_window(data, first_only, 150);
  ASSERT_TRUE(window);
  EXPECT_EQ(window->first, 50u);
  EXPECT_EQ(window->last, 199u);
  EXPECT_FALSE(steadiest_marker_window(data, both, 150));  // no 150 frames with both
  EXPECT_FALSE(steadiest_marker_window(data, both, 201));  // longer than the capture
}

TEST(MarkerMotion, IsTheRunningMeansLargestDistanceFromTheMean) {
  // A marker drifting 3 mm along x over 31 frames: 1.5 mm from its mean at both ends.
  MarkerData data = capture(31, 100.0, 1);
  for (std::size_t f = 0; f < 31; ++f) data.at(f, 0) = Eigen::Vector3d(0.1 * double(f), 5, 5);
  const std::vector<std::size_t> one = {0};
  MarkerMotion motion = marker_motion(data, one, 0, 30, 1);
  EXPECT_NEAR(motion.mm, 1.5, 1e-12);
  EXPECT_EQ(motion.frame, 0u);
  // A running mean of 5 frames cut at the ends: rows 0..2 average to 0.1 mm, 1.4 mm off.
  motion = marker_motion(data, one, 0, 30, 5);
  EXPECT_NEAR(motion.mm, 1.4, 1e-12);
  // Jitter alone averages out: +-1 mm alternating, smoothed over 4 frames (5 centred).
  for (std::size_t f = 0; f < 31; ++f)
    data.at(f, 0) = Eigen::Vector3d(f % 2 ? 1.0 : -1.0, 0.0, 0.0);
  EXPECT_LT(marker_motion(data, one, 0, 30, 5).mm, 0.45);
  EXPECT_GT(marker_motion(data, one, 0, 30, 1).mm, 0.95);
}

// The sample hand on disk once for the suite, and sessions made from its examples.
class CollectExamplesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    hand_ = new SampleHand(SampleOptions{});
    write_sample_hand(dir_->path() / "hand", *hand_);
  }
  static void TearDownTestSuite() {
    delete hand_;
    delete dir_;
  }
  static fs::path sample(const std::string& file) { return dir_->path() / "hand" / file; }
  static const GloveTake* hold_of(const std::string& name) {
    for (const SampleExample& ex : hand_->examples())
      if (ex.example.name == name) return &ex.glove;
    return nullptr;
  }

  // Each example's two sessions with motion around the hold, as a real session has them: the
  // glove reaches for 0.6 s before the 2 s hold and lets go for 0.4 s after it; the markers
  // settle over 40 frames before the 100-frame capture and drift off over 30 after it.
  // Returns the session folder.
  fs::path moving_session() const {
    const fs::path session = out_ / "session";
    fs::create_directories(session);
    for (const SampleExample& ex : hand_->examples()) {
      const GloveTake& hold = ex.glove;
      GloveTake glove = hold;
      glove.times_s.clear();
      glove.values.clear();
      const std::size_t before = 60, after = 40, n = hold.frame_count();
      const std::size_t frames = before + n + after;
      for (std::size_t f = 0; f < frames; ++f) glove.times_s.push_back(double(f) / 100.0);
      glove.values.assign(frames * hold.sensor_count(), 0.0);
      for (std::size_t s = 0; s < hold.sensor_count(); ++s) {
        const auto in = hold.channel(s);
        auto out = glove.channel(s);
        // The reach closes the hand 2 counts per sample and lands 10 counts short of the hold,
        // the release opens it from 10 counts past the hold's end: motion, not noise.
        for (std::size_t f = 0; f < before; ++f)
          out[f] = in[0] - 10.0 - 2.0 * double(before - 1 - f);
        for (std::size_t f = 0; f < n; ++f) out[before + f] = in[f];
        for (std::size_t f = 0; f < after; ++f)
          out[before + n + f] = in[n - 1] + 10.0 + 2.0 * double(f);
      }
      write_glove_csv(session / (ex.example.name + ".glove.csv"), glove);

      const MarkerData& capture = ex.markers;
      MarkerData markers = capture;
      const std::size_t lead = 40, tail = 30, m = capture.marker_count();
      const std::size_t rows = lead + capture.frame_count() + tail;
      markers.times_s.clear();
      for (std::size_t f = 0; f < rows; ++f) markers.times_s.push_back(double(f) / 100.0);
      markers.positions_mm.assign(rows * m, Eigen::Vector3d::Zero());
      for (std::size_t k = 0; k < m; ++k) {
        // Settling: from 5 mm above the hold down, 0.25 mm per frame; drifting off: from 3 mm.
        for (std::size_t f = 0; f < lead; ++f)
          markers.at(f, k) =
              capture.at(0, k) + Eigen::Vector3d(0, 0, 5.0 + 0.25 * double(lead - 1 - f));
        for (std::size_t f = 0; f < capture.frame_count(); ++f)
          markers.at(lead + f, k) = capture.at(f, k);
        for (std::size_t f = 0; f < tail; ++f)
          markers.at(lead + capture.frame_count() + f, k) =
              capture.at(capture.frame_count() - 1, k) +
              Eigen::Vector3d(3.0 + 0.3 * double(f), 0, 0);
      }
      write_trc(session / (ex.example.name + ".trc"), markers);
    }
    return session;
  }

  ExamplesRequest request(const fs::path& session, const fs::path& output) const {
    ExamplesRequest r;
    r.session_dir = session;
    r.output = output;
    r.hand = sample("hand.json");
    return r;
  }

  static TempDir* dir_;
  static SampleHand* hand_;
  TempDir out_;
};

TempDir* CollectExamplesTest::dir_ = nullptr;
SampleHand* CollectExamplesTest::hand_ = nullptr;

// Another second of the same hold: each sensor's value is one the hold took (the median of
// a part of it), and on average within a count of the shipped window's (tremor and sway move
// the sample's holds by a few counts over 2 s).
void expect_within_hold(const PostureExample& ours, const PostureExample& shipped,
                        const GloveTake& hold, const HandRig& rig) {
  double total = 0.0;
  for (std::size_t k = 0; k < rig.sensors.size(); ++k) {
    const auto v = hold.channel(k);
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    EXPECT_GE(ours.phi[k], *lo) << rig.sensors[k];
    EXPECT_LE(ours.phi[k], *hi) << rig.sensors[k];
    total += std::abs(ours.phi[k] - shipped.phi[k]);
  }
  EXPECT_LT(total / double(rig.sensors.size()), 1.0);
}

std::string problems_of(const ExamplesResult& result) {
  std::string text;
  for (const InputError& e : result.problems) text += std::string(e.what()) + "\n";
  return text;
}

// The sample's examples folder is a session folder: the manifest built from it reads to the
// shipped examples' markers exactly (its captures are 1 s: the one window is all of it) and to
// their glove vectors within the holds' noise.
TEST_F(CollectExamplesTest, TheSampleSessionGivesTheShippedExamples) {
  const fs::path out = out_ / "examples.json";
  const ExamplesResult result = collect_examples(request(sample("examples"), out));
  ASSERT_TRUE(result.problems.empty()) << problems_of(result);
  ASSERT_EQ(result.grasps.size(), hand_->examples().size());
  for (const GraspWindows& g : result.grasps) {
    SCOPED_TRACE(g.name);
    EXPECT_EQ(g.first_frame, 1);
    EXPECT_EQ(g.last_frame, 100);
    EXPECT_NEAR(g.glove_window.t1_s - g.glove_window.t0_s, 1.0, 1e-9);
    EXPECT_EQ(g.glove_window.last - g.glove_window.first, 100u);
    EXPECT_LT(g.motion.mm, 3.0);  // tremor, sway and 0.3 mm of marker noise, smoothed
  }
  write_examples(out, result.manifest);
  const HandRig rig = read_hand(sample("hand.json"));
  const ExampleSet ours = read_examples(out, rig);
  const ExampleSet shipped = read_examples(sample("examples.json"), rig);
  EXPECT_EQ(fs::canonical(ours.hand_path), fs::canonical(sample("hand.json")));
  ASSERT_EQ(ours.examples.size(), shipped.examples.size());
  for (const PostureExample& s : shipped.examples) {
    SCOPED_TRACE(s.name);
    const auto it = std::find_if(ours.examples.begin(), ours.examples.end(),
                                 [&](const PostureExample& e) { return e.name == s.name; });
    ASSERT_NE(it, ours.examples.end());
    for (std::size_t m = 0; m < s.markers_mm.size(); ++m)
      EXPECT_EQ(it->markers_mm[m], s.markers_mm[m]) << rig.marker_names[m];
    expect_within_hold(*it, s, *hold_of(s.name), rig);
  }
}

// Motion before and after each hold: the windows land on the holds, the markers' exactly.
TEST_F(CollectExamplesTest, WindowsAvoidTheReachAndTheRelease) {
  const fs::path session = moving_session();
  const fs::path out = out_ / "examples.json";
  const ExamplesResult result = collect_examples(request(session, out));
  ASSERT_TRUE(result.problems.empty()) << problems_of(result);
  ASSERT_EQ(result.grasps.size(), hand_->examples().size());
  for (const GraspWindows& g : result.grasps) {
    SCOPED_TRACE(g.name);
    EXPECT_GE(g.glove_window.t0_s, 0.6 - 1e-9);  // the hold is 0.6..2.6 s
    EXPECT_LE(g.glove_window.t1_s, 2.6 + 1e-9);
    EXPECT_EQ(g.first_frame, 41);  // TRC frames from 1: the capture is rows 41..140
    EXPECT_EQ(g.last_frame, 140);
  }
  write_examples(out, result.manifest);
  const HandRig rig = read_hand(sample("hand.json"));
  const ExampleSet ours = read_examples(out, rig);
  for (const SampleExample& ex : hand_->examples()) {
    SCOPED_TRACE(ex.example.name);
    const auto it =
        std::find_if(ours.examples.begin(), ours.examples.end(),
                     [&](const PostureExample& e) { return e.name == ex.example.name; });
    ASSERT_NE(it, ours.examples.end());
    for (std::size_t m = 0; m < rig.marker_names.size(); ++m)
      EXPECT_NEAR((it->markers_mm[m] - ex.example.markers_mm[m]).norm(), 0.0, 1e-9);
    expect_within_hold(*it, ex.example, ex.glove, rig);
  }
}

// Every problem of a session at once, each naming its file and place.
TEST_F(CollectExamplesTest, EveryProblemIsNamedWithItsFileAndPlace) {
  const fs::path session = moving_session();
  fs::remove(session / "fist.trc");        // a glove hold without a capture
  fs::remove(session / "hook.glove.csv");  // a capture without a glove hold
  {                                        // a marker never seen
    MarkerData data = read_markers(session / "tripod.trc");
    const int label = data.find("index_mid_2");
    for (std::size_t f = 0; f < data.frame_count(); ++f)
      data.at(f, std::size_t(label)) = Eigen::Vector3d::Constant(NAN);
    write_trc(session / "tripod.trc", data);
  }
  {  // the hand slipped during the capture: the thumb tip 10 mm from frame 91 (row 90) on
    MarkerData data = read_markers(session / "sphere_40.trc");
    const int label = data.find("thumb_dist_3");
    for (std::size_t f = 90; f < data.frame_count(); ++f)
      data.at(f, std::size_t(label)) += Eigen::Vector3d(10.0, 0, 0);
    write_trc(session / "sphere_40.trc", data);
  }
  {  // a glove hold cut short
    GloveTake take = read_glove_csv(session / "disk_100.glove.csv");
    GloveTake cut = take;
    cut.times_s.resize(50);
    cut.values.clear();
    for (std::size_t s = 0; s < take.sensor_count(); ++s)
      cut.values.insert(cut.values.end(), take.channel(s).begin(), take.channel(s).begin() + 50);
    write_glove_csv(session / "disk_100.glove.csv", cut);
  }
  {  // a label the rig does not know
    std::string trc = testing::read_text(session / "pen_grip.trc");
    trc.replace(trc.find("palm_2"), 6, "palm_X");
    std::ofstream(session / "pen_grip.trc", std::ios::binary) << trc;
  }
  const ExamplesResult result = collect_examples(request(session, out_ / "examples.json"));
  EXPECT_EQ(result.grasps.size(), hand_->examples().size() - 6);
  const std::string text = problems_of(result);
  EXPECT_EQ(result.problems.size(), 6u) << text;
  const auto has = [&](const std::string& part) {
    EXPECT_NE(text.find(part), std::string::npos) << "missing: " << part << "\nin:\n" << text;
  };
  has((session / "fist.glove.csv").string() +
      ":grasp \"fist\": glove hold without a marker capture: expected fist.trc, fist.c3d or "
      "fist.csv beside it");
  has((session / "hook.trc").string() +
      ":grasp \"hook\": marker capture without a glove hold: expected hook.glove.csv");
  has((session / "tripod.trc").string() + ":marker \"index_mid_2\": missing in every frame");
  has((session / "sphere_40.trc").string() + ":frame ");
  has(": marker \"thumb_dist_3\" is ");
  has("the hand moved during the hold (more than --max-motion-mm 3)");
  has((session / "disk_100.glove.csv").string() +
      ":time: the hold is 0.49 s long (50 rows), shorter than the 1 s window (--hold)");
  has((session / "pen_grip.trc").string() + ":labels: no marker \"palm_2\" (named by " +
      sample("hand.json").string() + ")");
}

TEST_F(CollectExamplesTest, AWindowLongerThanTheCapturesIsNamedPerCapture) {
  const fs::path session = moving_session();
  ExamplesRequest longer = request(session, out_ / "examples.json");
  longer.hold_s = 2.5;  // the glove holds are 3 s, the captures 170 frames at 100 Hz
  const ExamplesResult result = collect_examples(longer);
  EXPECT_TRUE(result.grasps.empty());
  ASSERT_EQ(result.problems.size(), hand_->examples().size());
  EXPECT_EQ(std::string(result.problems[0].what()),
            (session / "cylinder_30_power.trc").string() +
                ":frames 1..170: 170 frames at 100 Hz, shorter than the 2.5 s window (250 "
                "frames, --hold)");
}

TEST_F(CollectExamplesTest, WithoutTheRigEveryLabelCountsAndTheHandIsNamedBesideTheOutput) {
  const fs::path session = moving_session();
  ExamplesRequest r = request(session, out_ / "examples.json");
  r.hand.clear();
  const ExamplesResult result = collect_examples(r);
  ASSERT_TRUE(result.problems.empty()) << problems_of(result);
  EXPECT_EQ(result.manifest.hand, fs::absolute(out_ / "hand.json"));
  write_examples(out_ / "examples.json", result.manifest);
  EXPECT_NE(testing::read_text(out_ / "examples.json").find("\"hand\": \"hand.json\""),
            std::string::npos);
  EXPECT_NE(testing::read_text(out_ / "examples.json").find("\"markers\": \"session/fist.trc\""),
            std::string::npos);
}

TEST_F(CollectExamplesTest, AFolderWithoutGraspsIsAnError) {
  fs::create_directories(out_ / "empty");
  out_.write("empty/notes.txt", "not a grasp\n");
  EXPECT_INPUT_ERROR(collect_examples(request(out_ / "empty", out_ / "examples.json")),
                     "empty: no grasps: expected <grasp>.glove.csv with <grasp>.trc");
  EXPECT_INPUT_ERROR(collect_examples(request(out_ / "nowhere", out_ / "examples.json")),
                     "nowhere: no such folder");
}

}  // namespace
}  // namespace glovebake
