// capture --live's latency at a glove's rate: from a report's arrival (capture's reader thread
// has it) to its posed frame written to a page's stream, through the real path (capture_take's
// on_record, the preview's posing thread, the server, a TCP socket to a reading client). The
// sample hand (seed 1) and its take as profiles/generic.json's reports, looped, at --rate Hz.
// Prints the distribution; deterministic input, so runs differ only by the machine.
//
//   live_latency [--seconds 20] [--rate 120]

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "bake/live_preview.h"
#include "capture/capture_take.h"
#include "samples/sample_hand.h"

namespace {

using namespace glovebake;
using Clock = std::chrono::steady_clock;

// The sample take's frames as generic reports, one per tick of the rate.
class PacedGlove final : public HidDevice {
 public:
  PacedGlove(const GloveTake& take, double rate_hz, std::size_t count)
      : take_(take),
        period_(std::chrono::nanoseconds(static_cast<long long>(1e9 / rate_hz))),
        count_(count) {
    info_.product = "paced sample glove";
    info_.path = "bench:0";
  }
  const HidDeviceInfo& info() const override { return info_; }
  ReadStatus read(std::vector<std::uint8_t>& report, int timeout_ms, std::string& error) override {
    if (next_ == count_) {
      error = "end of the bench";
      return ReadStatus::kDisconnected;
    }
    const auto due = start_ + period_ * static_cast<long long>(next_);  // signed: late is negative
    if (due - Clock::now() > std::chrono::milliseconds(timeout_ms)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
      return ReadStatus::kTimeout;
    }
    std::this_thread::sleep_until(due);
    const std::size_t f = next_++ % take_.frame_count();
    report = {1, static_cast<std::uint8_t>(next_ & 0xFF)};
    for (std::size_t s = 0; s < take_.sensors.size(); ++s) {
      const auto v = static_cast<std::uint16_t>(take_.at(f, s));
      report.push_back(static_cast<std::uint8_t>(v & 0xFF));
      report.push_back(static_cast<std::uint8_t>(v >> 8));
    }
    return ReadStatus::kReport;
  }

 private:
  const GloveTake& take_;
  Clock::duration period_;
  std::size_t count_;
  std::size_t next_ = 0;
  Clock::time_point start_ = Clock::now();
  HidDeviceInfo info_;
};

// A page that reads its stream as fast as it comes.
void read_stream(int port, const std::atomic<bool>& stop) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) return;
  const std::string request =
      "GET /stream HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n\r\n";
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  char buffer[65536];
  while (!stop) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) == 1 && ::recv(fd, buffer, sizeof buffer, 0) <= 0) break;
  }
  ::close(fd);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(p / 100.0 * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(k, v.size() - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 20.0;
  double rate_hz = 120.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--seconds") == 0) seconds = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--rate") == 0) rate_hz = std::atof(argv[i + 1]);
  }
  const SampleHand hand{SampleOptions{}};
  std::vector<PostureExample> examples;
  for (const SampleExample& e : hand.examples()) examples.push_back(e.example);
  const HandModel model = calibrate(hand.rig(), examples, CalibrateOptions{});
  const GloveProfile profile = read_glove_profile(GLOVEBAKE_PROFILES_DIR "/generic.json");

  LivePreview preview(model, profile, LivePreviewOptions{});
  const std::string url = preview.url();
  const int port = std::stoi(url.substr(url.rfind(':') + 1));
  std::atomic<bool> stop{false};
  std::thread page(read_stream, port, std::cref(stop));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the page has its stream

  const auto count = static_cast<std::size_t>(seconds * rate_hz);
  PacedGlove glove(hand.fist_to_open().glove, rate_hz, count);
  char csv_name[] = "/tmp/glovebake-live-latency-XXXXXX";
  const int fd = ::mkstemp(csv_name);
  ::close(fd);
  ::unlink(csv_name);
  CaptureOptions options;
  options.csv_path = std::string(csv_name) + ".csv";
  options.on_record = [&](std::uint64_t t, std::span<const std::uint8_t> r) {
    preview.on_record(t, r);
  };
  capture_take(glove, profile, options);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  stop = true;
  page.join();
  ::unlink(options.csv_path.c_str());
  ::unlink((std::string(csv_name) + ".hidlog").c_str());

  const std::vector<double> ms = preview.take_latencies_ms();
  const LivePreviewStats stats = preview.stats();
  std::printf(
      "live_latency: %zu reports at %.0f Hz over %.1f s; %zu frames posed, %zu sent, "
      "%zu skipped\n",
      count, rate_hz, seconds, stats.posed, stats.server.sent, stats.server.skipped);
  std::printf("arrival -> written, ms: median %.3f  p90 %.3f  p99 %.3f  max %.3f\n",
              percentile(ms, 50), percentile(ms, 90), percentile(ms, 99),
              ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end()));
  return 0;
}
