// The live preview (bake/live_preview.h): each glove sample posed and sent as the exporter
// would write that pose, and a capture that never waits for it.

#include "bake/live_preview.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bake/pose_hand.h"
#include "capture/capture_take.h"
#include "core/errors.h"
#include "exporter/write_gltf.h"
#include "importers/read_glove_csv.h"
#include "posing/pose.h"
#include "samples/sample_hand.h"
#include "tests/capture/fake_hid_device.h"
#include "tests/temp_dir.h"
#include "tests/viewer/http_client.h"

namespace glovebake {
namespace {

using testing::get_request;
using testing::HttpConnection;

const SampleHand& sample() {
  static const SampleHand hand{SampleOptions{}};
  return hand;
}

const HandModel& sample_model() {
  static const HandModel model = [] {
    std::vector<PostureExample> examples;
    for (const SampleExample& e : sample().examples()) examples.push_back(e.example);
    return calibrate(sample().rig(), examples, CalibrateOptions{});
  }();
  return model;
}

GloveProfile generic_profile() {
  return read_glove_profile(std::string(GLOVEBAKE_SOURCE_DIR) + "/profiles/generic.json");
}

// Frame f of the sample take as profiles/generic.json's report (its channels are the rig's
// sensors in order; the take's raw counts are whole numbers).
std::vector<std::uint8_t> sample_report(std::size_t f) {
  const GloveTake& take = sample().fist_to_open().glove;
  std::vector<std::uint16_t> values(take.sensors.size());
  for (std::size_t s = 0; s < values.size(); ++s)
    values[s] = static_cast<std::uint16_t>(take.at(f, s));
  return testing::generic_report(static_cast<std::uint8_t>(f & 0xFF), values);
}

// The data of the next "pose" event on `stream` after what was read up to `from`.
nlohmann::json next_pose(HttpConnection& stream, std::size_t& from) {
  const std::string marker = "event: pose\ndata: ";
  for (;;) {
    const std::string& text = stream.read_until("\n\n", std::chrono::seconds(10));
    const auto at = text.find(marker, from);
    if (at == std::string::npos) {
      if (stream.closed()) return {};
      stream.read_until(text + "x", std::chrono::milliseconds(50));  // wait for more
      continue;
    }
    const auto end = text.find("\n\n", at);
    if (end == std::string::npos) {
      stream.read_until(text + "x", std::chrono::milliseconds(50));
      continue;
    }
    from = end + 2;
    return nlohmann::json::parse(text.substr(at + marker.size(), end - at - marker.size()));
  }
}

TEST(LivePreview, EachSampleIsThePoseTheExporterWrites) {
  const HandModel& model = sample_model();
  const GloveProfile profile = generic_profile();
  LivePreviewOptions options;
  options.title = "fist_to_open";
  options.mode = "capture";
  LivePreview preview(model, profile, options);
  const std::string url = preview.url();
  const std::string host = url.substr(7, url.size() - 8);
  HttpConnection stream(std::stoi(host.substr(host.rfind(':') + 1)));
  stream.send(get_request("/stream", host));
  const std::string& hello = stream.read_until("\n\n");
  ASSERT_NE(hello.find("event: hello"), std::string::npos) << hello;
  std::size_t from = hello.find("\n\n") + 2;

  const GloveTake& take = sample().fist_to_open().glove;
  const std::vector<Eigen::Vector3d> pivots = example_pivots_mm(model);
  for (const std::size_t f : {0, 1, 2, 240, 479}) {
    SCOPED_TRACE(f);
    // One record at a time: each is posed (no newer sample to skip to).
    preview.on_record(static_cast<std::uint64_t>(take.times_s[f] * 1e9), sample_report(f));
    const nlohmann::json event = next_pose(stream, from);
    ASSERT_FALSE(event.is_null());
    std::vector<double> phi(take.sensors.size());
    for (std::size_t s = 0; s < phi.size(); ++s) phi[s] = take.at(f, s);
    EXPECT_NEAR(event["time"].get<double>(), take.times_s[f], 1e-6);
    for (std::size_t s = 0; s < phi.size(); ++s) EXPECT_EQ(event["sensors"][s], phi[s]);
    std::vector<RigidMotion> world(model.rig.segments.size());
    pose_frame(model.completion, phi, world);
    const std::vector<NodeTrs> expected = gltf_node_pose(model.rig, world, pivots);
    ASSERT_EQ(event["nodes"].size(), expected.size());
    for (std::size_t n = 0; n < expected.size(); ++n) {
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(event["nodes"][n][k].get<double>(), expected[n].translation_m[k], 1e-7);
      for (int k = 0; k < 4; ++k)
        EXPECT_NEAR(event["nodes"][n][3 + k].get<double>(), expected[n].rotation_xyzw[k], 1e-6);
    }
  }
  const LivePreviewStats stats = preview.stats();
  EXPECT_EQ(stats.records, 5u);
  EXPECT_EQ(stats.samples, 5u);
  EXPECT_EQ(stats.posed, 5u);
}

TEST(LivePreview, AProfileWithoutAModelSensorIsAnInputError) {
  testing::TempDir dir;
  const auto path =
      dir.write("two.json", R"({"format": "glovebake-glove-profile/1", "name": "two channels",
                      "channels": [{"name": "thumb_roll", "byte": 0, "bits": 8},
                                   {"name": "thumb_mcp", "byte": 1, "bits": 8}]})");
  const GloveProfile profile = read_glove_profile(path);
  const auto start = [&] { LivePreview preview(sample_model(), profile, {}); };
  EXPECT_INPUT_ERROR(start(),
                     "two.json:/channels:", "no channel for the model's sensor 'thumb_ip'");
}

TEST(LivePreview, ACaptureNeverWaitsForAPageThatDoesNotRead) {
  testing::TempDir dir;
  const GloveProfile profile = generic_profile();
  LivePreview preview(sample_model(), profile, LivePreviewOptions{});
  const std::string url = preview.url();
  const std::string host = url.substr(7, url.size() - 8);
  const int port = std::stoi(host.substr(host.rfind(':') + 1));
  HttpConnection stuck(port, 1024);  // asks for the stream, then never reads
  stuck.send(get_request("/stream", host));
  stuck.read_until("event: hello");

  const std::size_t frames = sample().fist_to_open().glove.frame_count();
  constexpr std::size_t kReports = 4000;  // the take over and over, as fast as it goes
  testing::FakeHidDevice device([&](std::size_t i) { return sample_report(i % frames); }, kReports,
                                testing::FakeHidDevice::End::kUnplug);
  CaptureOptions options;
  options.csv_path = dir / "take.csv";
  options.on_record = [&](std::uint64_t t, std::span<const std::uint8_t> r) {
    preview.on_record(t, r);
  };
  const CaptureResult result = capture_take(device, profile, options);
  EXPECT_EQ(result.end, CaptureEnd::kDisconnected);
  // Every report is in the take, whatever the page did.
  EXPECT_EQ(read_glove_csv(result.paths.csv).frame_count(), kReports);
  EXPECT_EQ(preview.stats().records, kReports);
}

}  // namespace
}  // namespace glovebake
