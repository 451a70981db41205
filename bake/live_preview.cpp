#include "bake/live_preview.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "bake/bake_takes.h"
#include "bake/pose_hand.h"
#include "capture/record_decoder.h"
#include "core/errors.h"
#include "exporter/write_gltf.h"
#include "posing/pose.h"
#include "viewer/write_viewer.h"

namespace glovebake {
namespace {

constexpr std::size_t kMaxPendingRecords = 4096;  // ~30 s of a 120 Hz glove

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// The rest-pose hand as the page loads it: write_gltf_pose at pose 0, read back.
std::string rest_glb(const HandModel& model, std::span<const Eigen::Vector3d> pivots_mm) {
  const std::vector<TriangleMesh> meshes = read_meshes(model.rig);
  const std::vector<RigidMotion> rest(model.rig.segments.size());
  const auto path = std::filesystem::temp_directory_path() /
                    ("glovebake-preview-" + std::to_string(::getpid()) + ".glb");
  write_gltf_pose(path, model.rig, meshes, rest, pivots_mm);
  std::ifstream in(path, std::ios::binary);
  std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  std::error_code ignored;
  std::filesystem::remove(path, ignored);
  return bytes;
}

void append_number(std::string& out, double value) {
  char buffer[32];
  const int n = std::snprintf(buffer, sizeof buffer, "%.7g", value);
  out.append(buffer, static_cast<std::size_t>(n));
}

}  // namespace

struct LivePreview::State {
  HandModel model;
  std::vector<std::size_t> channel_of_sensor;  // model sensor -> profile channel
  std::vector<Eigen::Vector3d> pivots_mm;
  RecordDecoder decoder;
  std::unique_ptr<LiveServer> server;

  mutable std::mutex mutex;
  std::condition_variable wake;
  struct Record {
    std::int64_t arrival_ns;  // steady clock, when capture read it
    std::uint64_t time_ns;    // since the start of the take
    std::vector<std::uint8_t> bytes;
  };
  std::deque<Record> pending;
  bool stopping = false;
  LivePreviewStats stats;
  std::thread thread;

  State(HandModel m, const GloveProfile& profile) : model(std::move(m)), decoder(profile) {}
  void run();
  std::string frame_event(std::size_t frame, double time_s, std::span<const double> phi);
};

std::string LivePreview::State::frame_event(std::size_t frame, double time_s,
                                            std::span<const double> phi) {
  std::vector<RigidMotion> world(model.rig.segments.size());
  pose_frame(model.completion, phi, world);
  const std::vector<NodeTrs> nodes = gltf_node_pose(model.rig, world, pivots_mm);
  std::string out = "{\"frame\":" + std::to_string(frame) + ",\"time\":";
  append_number(out, time_s);
  out += ",\"sensors\":[";
  for (std::size_t i = 0; i < phi.size(); ++i) {
    if (i) out += ',';
    append_number(out, phi[i]);
  }
  out += "],\"nodes\":[";
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    out += n ? ",[" : "[";
    for (int k = 0; k < 3; ++k) {
      append_number(out, nodes[n].translation_m[k]);
      out += ',';
    }
    for (int k = 0; k < 4; ++k) {
      append_number(out, nodes[n].rotation_xyzw[k]);
      out += k < 3 ? "," : "]";
    }
  }
  out += "]}";
  return out;
}

void LivePreview::State::run() {
  std::deque<Record> batch;
  std::vector<double> phi(channel_of_sensor.size());
  std::size_t samples = 0;
  for (;;) {
    {
      std::unique_lock lock(mutex);
      wake.wait(lock, [&] { return stopping || !pending.empty(); });
      if (stopping) return;
      batch.swap(pending);
    }
    // Every record is decoded (the decoder keeps state across them); only the newest sample
    // of the batch is posed: the page shows now, not a queue.
    bool fresh = false;
    std::int64_t arrival = 0;
    double time_s = 0.0;
    for (const Record& record : batch) {
      decoder.decode(record.bytes, [&](std::span<const double> values) {
        for (std::size_t s = 0; s < phi.size(); ++s) phi[s] = values[channel_of_sensor[s]];
        ++samples;
        fresh = true;
        arrival = record.arrival_ns;
        time_s = static_cast<double>(record.time_ns) / 1e9;
      });
    }
    batch.clear();
    std::string event;
    if (fresh) {
      try {
        event = frame_event(samples - 1, time_s, phi);
      } catch (const InputError&) {
        event.clear();  // a motion the exporter refuses: that sample is not shown
      }
    }
    const bool posed = !event.empty();
    if (posed) server->publish(std::move(event), arrival);
    std::lock_guard lock(mutex);
    stats.samples = samples;
    stats.posed += posed ? 1 : 0;
  }
}

LivePreview::LivePreview(HandModel hand_model, const GloveProfile& profile,
                         LivePreviewOptions options)
    : state_(std::make_unique<State>(std::move(hand_model), profile)) {
  State& s = *state_;
  const HandModel& model = s.model;
  const std::vector<std::string> channels = profile.channel_names();
  for (const std::string& sensor : model.rig.sensors) {
    const auto it = std::find(channels.begin(), channels.end(), sensor);
    if (it == channels.end()) {
      throw InputError(profile.source, "/channels",
                       "no channel for the model's sensor '" + sensor +
                           "': the preview poses the hand from every sensor the model has");
    }
    s.channel_of_sensor.push_back(static_cast<std::size_t>(it - channels.begin()));
  }
  s.pivots_mm = example_pivots_mm(model);
  const std::string glb = rest_glb(model, s.pivots_mm);

  nlohmann::json hello;
  hello["title"] = options.title;
  hello["mode"] = options.mode;
  hello["profile"] = profile.name;
  hello["segments"] = nlohmann::json::array();
  for (const Segment& segment : model.rig.segments) hello["segments"].push_back(segment.name);
  hello["sensors"] = model.rig.sensors;
  options.server.hello_json = hello.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  options.server.glb = glb;
  options.server.page_html = live_viewer_page(options.title + " (live)", glb.size());
  s.server = std::make_unique<LiveServer>(std::move(options.server));
  s.thread = std::thread([&s] { s.run(); });
}

LivePreview::~LivePreview() {
  State& s = *state_;
  {
    std::lock_guard lock(s.mutex);
    s.stopping = true;
  }
  s.wake.notify_one();
  if (s.thread.joinable()) s.thread.join();
}

void LivePreview::on_record(std::uint64_t time_ns, std::span<const std::uint8_t> record) {
  const std::int64_t arrival = steady_ns();
  State& s = *state_;
  {
    std::lock_guard lock(s.mutex);
    ++s.stats.records;
    if (s.pending.size() >= kMaxPendingRecords) {
      s.pending.pop_front();
      ++s.stats.dropped_records;
    }
    s.pending.push_back(
        {arrival, time_ns, std::vector<std::uint8_t>(record.begin(), record.end())});
  }
  s.wake.notify_one();
}

std::string LivePreview::url() const { return state_->server->url(); }

LivePreviewStats LivePreview::stats() const {
  LivePreviewStats stats;
  {
    std::lock_guard lock(state_->mutex);
    stats = state_->stats;
  }
  stats.server = state_->server->stats();
  return stats;
}

std::vector<double> LivePreview::take_latencies_ms() { return state_->server->take_latencies_ms(); }

}  // namespace glovebake
