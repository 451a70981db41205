#include "capture/capture_take.h"

#include <condition_variable>
#include <ctime>
#include <deque>
#include <mutex>
#include <thread>

#include "capture/hid_log.h"

namespace glovebake {
namespace {

using Clock = std::chrono::steady_clock;

constexpr int kReadTimeoutMs = 20;  // how fast the reader notices a stop
constexpr std::chrono::milliseconds kProgressInterval{250};

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

// What the reader thread hands over: whole records in the log's own encoding, so the batch is
// written to the log as is and decoded from the same bytes.
struct Handover {
  std::mutex mutex;
  std::condition_variable wake;
  std::string records;
  bool finished = false;
  CaptureEnd end = CaptureEnd::kStopped;
  std::string error;
};

void read_reports(RecordSource& device, Clock::time_point start,
                  std::optional<std::chrono::nanoseconds> duration, const std::atomic<bool>& quit,
                  const CaptureOptions& options, Handover& handover) {
  std::vector<std::uint8_t> report;
  std::string error;
  CaptureEnd end = CaptureEnd::kStopped;
  while (!quit.load()) {
    const ReadStatus status = device.read(report, kReadTimeoutMs, error);
    const auto elapsed = Clock::now() - start;
    if (status == ReadStatus::kDisconnected) {
      end = CaptureEnd::kDisconnected;
      break;
    }
    if (duration && elapsed >= *duration) {
      end = CaptureEnd::kDuration;
      break;
    }
    if (status == ReadStatus::kTimeout) continue;
    const auto time_ns = static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(elapsed).count());
    if (options.on_record) options.on_record(time_ns, report);
    std::lock_guard lock(handover.mutex);
    append_hid_log_record(handover.records, time_ns, report);
  }
  std::lock_guard lock(handover.mutex);
  handover.finished = true;
  handover.end = end;
  handover.error = error;
  handover.wake.notify_one();
}

// Stops and joins the reader however the capture loop is left.
struct ReaderThread {
  std::atomic<bool> quit{false};
  std::thread thread;
  ~ReaderThread() {
    quit = true;
    if (thread.joinable()) thread.join();
  }
};

}  // namespace

CaptureResult capture_take(HidDevice& device, const GloveProfile& profile,
                           const CaptureOptions& options) {
  HidLogHeader header;
  header.device = device.info();
  return capture_take(device, header, profile, options);
}

CaptureResult capture_take(RecordSource& device, HidLogHeader log_header,
                           const GloveProfile& profile, const CaptureOptions& options) {
  CaptureResult result;
  TakeFiles files;
  create_take_files(options.csv_path, true, files, profile.transport);
  result.paths = files.paths;

  TakeEncoder encoder(profile);
  log_header.transport = profile.transport;
  log_header.profile = options.profile_name;
  log_header.started_utc = utc_now();
  files.log.append(encode_hid_log_header(log_header));
  files.csv.append(encoder.csv_header());
  files.csv.sync_directory();

  const auto start = Clock::now();
  std::optional<std::chrono::nanoseconds> duration;
  if (options.duration_s)
    duration = std::chrono::nanoseconds(static_cast<std::int64_t>(*options.duration_s * 1e9));
  Handover handover;
  ReaderThread reader;
  reader.thread = std::thread(read_reports, std::ref(device), start, duration,
                              std::cref(reader.quit), std::cref(options), std::ref(handover));
  device.start();

  std::string batch;
  std::string csv;
  auto next_progress = start + kProgressInterval;
  std::deque<std::pair<Clock::time_point, std::size_t>> recent;  // for the rate over ~1 s
  bool stop_requested = false;
  for (;;) {
    bool finished = false;
    {
      std::unique_lock lock(handover.mutex);
      handover.wake.wait_for(lock, kFlushInterval, [&] { return handover.finished; });
      batch.swap(handover.records);
      finished = handover.finished;
      if (finished) {
        result.end = handover.end;
        result.disconnect_error = handover.error;
      }
    }
    if (!batch.empty()) {
      // Log first: after a crash the log holds at least what the CSV holds.
      files.log.append(batch);
      csv.clear();
      for_each_hid_log_record(batch,
                              [&](std::uint64_t time_ns, std::span<const std::uint8_t> report) {
                                encoder.add(time_ns, report, csv);
                              });
      if (!csv.empty()) files.csv.append(csv);
      batch.clear();
    }
    const auto now = Clock::now();
    if (options.on_progress && (now >= next_progress || finished)) {
      next_progress = now + kProgressInterval;
      recent.emplace_back(now, encoder.stats().reports);
      while (recent.size() > 2 && now - recent[1].first >= std::chrono::seconds(1))
        recent.pop_front();
      const double span_s = std::chrono::duration<double>(now - recent.front().first).count();
      CaptureProgress progress;
      progress.elapsed_s = std::chrono::duration<double>(now - start).count();
      progress.rate_hz =
          span_s > 0 ? static_cast<double>(recent.back().second - recent.front().second) / span_s
                     : 0.0;
      progress.stats = &encoder.stats();
      options.on_progress(progress);
    }
    if (finished) break;
    if (!stop_requested && options.stop && options.stop->load()) {
      // The reader's last reports still come through the handover before it finishes.
      stop_requested = true;
      reader.quit = true;
    }
  }
  result.elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (result.end != CaptureEnd::kDisconnected) device.stop();
  encoder.finish();
  files.log.sync();
  files.csv.sync();
  files.log.close();
  files.csv.close();
  result.stats = encoder.stats();
  return result;
}

}  // namespace glovebake
