#include "capture/capture_take.h"

#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "capture/hid_log.h"
#include "capture/replay_hid_log.h"
#include "core/errors.h"
#include "importers/read_glove_csv.h"
#include "tests/capture/fake_hid_device.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using testing::FakeHidDevice;
using testing::generic_report;
using testing::generic_value;
using testing::read_text;
using testing::TempDir;

GloveProfile generic_profile() {
  return read_glove_profile(std::string(GLOVEBAKE_SOURCE_DIR) + "/profiles/generic.json");
}

std::size_t count_lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

// Report i of the unplug script: mostly glove data, with a short one, another report id and a
// counter jump mixed in, as a flaky device sends them.
std::vector<std::uint8_t> scripted_report(std::size_t i) {
  if (i % 50 == 49) return {1, static_cast<std::uint8_t>(i), 0x10};  // too short: malformed
  if (i % 70 == 69) return {2, 0, 0, 0};                             // another report id
  auto report = generic_report(i);
  if (i >= 100) report[1] = static_cast<std::uint8_t>(i + 3);  // 3 reports "lost" before 100
  return report;
}

bool is_glove_data(std::size_t i) { return i % 50 != 49 && i % 70 != 69; }

TEST(CaptureTake, UnplugKeepsEveryReportInCsvAndLog) {
  TempDir dir;
  const GloveProfile profile = generic_profile();
  constexpr std::size_t kCount = 300;
  FakeHidDevice device(scripted_report, kCount, FakeHidDevice::End::kUnplug);
  CaptureOptions options;
  options.csv_path = dir / "take.csv";
  options.profile_name = profile.name;
  const CaptureResult result = capture_take(device, profile, options);

  EXPECT_EQ(result.end, CaptureEnd::kDisconnected);
  EXPECT_EQ(result.disconnect_error, "fake device unplugged");
  EXPECT_EQ(result.paths.csv, dir / "take.csv");
  EXPECT_EQ(result.paths.log, dir / "take.hidlog");

  // The log holds every report exactly as the device sent it, in order.
  const HidLog log = read_hid_log(result.paths.log);
  EXPECT_EQ(log.torn_tail_bytes, 0u);
  EXPECT_EQ(log.header.device.product, "fake glove");
  EXPECT_EQ(log.header.profile, profile.name);
  ASSERT_EQ(log.records.size(), kCount);
  for (std::size_t i = 0; i < kCount; ++i) EXPECT_EQ(log.records[i].bytes, scripted_report(i)) << i;

  // The CSV holds every glove report, with the log's times.
  const GloveTake take = read_glove_csv(result.paths.csv);
  EXPECT_EQ(take.sensors, profile.channel_names());
  std::size_t frame = 0;
  for (std::size_t i = 0; i < kCount; ++i) {
    if (!is_glove_data(i)) continue;
    ASSERT_LT(frame, take.frame_count());
    EXPECT_EQ(take.times_s[frame], static_cast<double>(log.records[i].time_ns) / 1e9);
    for (std::size_t c = 0; c < 18; ++c)
      ASSERT_EQ(take.at(frame, c), generic_value(i, c)) << "report " << i;
    ++frame;
  }
  EXPECT_EQ(take.frame_count(), frame);

  const DecodeStats& d = result.stats.decode;
  EXPECT_EQ(result.stats.reports, kCount);
  EXPECT_EQ(d.decoded, frame);
  EXPECT_EQ(d.malformed, 6u);      // 49, 99, ..., 299
  EXPECT_EQ(d.other_reports, 4u);  // 69, 139, 209, 279
  // Counter gaps: each skipped report (malformed or other id) leaves a gap of one, except the
  // last one (299, nothing after it), plus the jump of 3 at report 100.
  EXPECT_EQ(d.dropped, 5u + 4u + 3u);
  EXPECT_EQ(d.out_of_sequence, 0u);
  EXPECT_EQ(result.stats.ranges[0].min, generic_value(0, 0));
}

TEST(CaptureTake, ReplayReproducesTheCsvExactly) {
  TempDir dir;
  const GloveProfile profile = generic_profile();
  FakeHidDevice device(scripted_report, 500, FakeHidDevice::End::kUnplug);
  CaptureOptions options;
  options.csv_path = dir / "take.csv";
  const CaptureResult live = capture_take(device, profile, options);
  const ReplayResult replay = replay_hid_log(live.paths.log, profile, dir / "replayed.csv");
  EXPECT_EQ(replay.csv, dir / "replayed.csv");
  EXPECT_EQ(read_text(replay.csv), read_text(live.paths.csv));
  EXPECT_EQ(replay.stats.decode.decoded, live.stats.decode.decoded);
  EXPECT_EQ(replay.stats.decode.dropped, live.stats.decode.dropped);
  EXPECT_EQ(replay.stats.decode.malformed, live.stats.decode.malformed);
  // Replaying onto the live take's name never overwrites it.
  const ReplayResult again = replay_hid_log(live.paths.log, profile, live.paths.csv);
  EXPECT_EQ(again.csv, dir / "take-2.csv");
}

TEST(CaptureTake, StopFlagEndsTheTakeWithEverythingOnDisk) {
  TempDir dir;
  const GloveProfile profile = generic_profile();
  std::atomic<bool> stop{false};
  FakeHidDevice device([](std::size_t i) { return generic_report(i); }, 40,
                       FakeHidDevice::End::kQuiet);
  device.on_quiet = [&] { stop = true; };  // as a Ctrl-C right after the 40th report
  CaptureOptions options;
  options.csv_path = dir / "t.csv";
  options.stop = &stop;
  std::size_t progress_calls = 0;
  options.on_progress = [&](const CaptureProgress& p) {
    ++progress_calls;
    EXPECT_LE(p.stats->reports, 40u);
  };
  const CaptureResult result = capture_take(device, profile, options);
  EXPECT_EQ(result.end, CaptureEnd::kStopped);
  EXPECT_EQ(read_glove_csv(result.paths.csv).frame_count(), 40u);
  EXPECT_EQ(read_hid_log(result.paths.log).records.size(), 40u);
  EXPECT_GE(progress_calls, 1u) << "the final state is always reported";
}

TEST(CaptureTake, DurationEndsTheTake) {
  TempDir dir;
  const GloveProfile profile = generic_profile();
  FakeHidDevice device([](std::size_t i) { return generic_report(i); }, 10,
                       FakeHidDevice::End::kQuiet);
  CaptureOptions options;
  options.csv_path = dir / "hold.glove.csv";
  options.duration_s = 0.2;
  const CaptureResult result = capture_take(device, profile, options);
  EXPECT_EQ(result.end, CaptureEnd::kDuration);
  EXPECT_EQ(result.paths.log, dir / "hold.glove.hidlog");
  const GloveTake take = read_glove_csv(result.paths.csv);
  EXPECT_EQ(take.frame_count(), 10u);
  for (double t : take.times_s) EXPECT_LT(t, 0.2);
}

TEST(CaptureTake, NeverOverwritesATake) {
  TempDir dir;
  const GloveProfile profile = generic_profile();
  dir.write("t.csv", "time,a\n0,1\n");
  dir.write("t-2.hidlog", "a log without its CSV");
  FakeHidDevice device([](std::size_t i) { return generic_report(i); }, 3,
                       FakeHidDevice::End::kUnplug);
  CaptureOptions options;
  options.csv_path = dir / "t.csv";
  const CaptureResult result = capture_take(device, profile, options);
  EXPECT_EQ(result.paths.csv, dir / "t-3.csv");
  EXPECT_EQ(result.paths.log, dir / "t-3.hidlog");
  EXPECT_EQ(read_text(dir / "t.csv"), "time,a\n0,1\n");
  EXPECT_EQ(read_text(dir / "t-2.hidlog"), "a log without its CSV");
  EXPECT_FALSE(std::filesystem::exists(dir / "t-2.csv"));
}

TEST(TakePaths, NumbersBeforeTheSuffix) {
  EXPECT_EQ(take_paths("a/b.csv", 1).log, std::filesystem::path("a/b.hidlog"));
  EXPECT_EQ(take_paths("a/b.csv", 4).csv, std::filesystem::path("a/b-4.csv"));
  EXPECT_EQ(take_paths("cup.glove.csv", 2).csv, std::filesystem::path("cup-2.glove.csv"));
  EXPECT_EQ(take_paths("cup.glove.csv", 2).log, std::filesystem::path("cup-2.glove.hidlog"));
}

TEST(RecoverTake, CutsTornTails) {
  TempDir dir;
  const auto csv = dir.write("t.csv", "time,a,b\n0,1,2\n0.5,11,2");  // "22" torn after one digit
  std::string log = encode_hid_log_header({});
  append_hid_log_record(log, 1, std::vector<std::uint8_t>{1, 2, 3});
  const std::size_t whole = log.size();
  append_hid_log_record(log, 2, std::vector<std::uint8_t>{4, 5, 6});
  dir.write("t.hidlog", log.substr(0, log.size() - 3));
  const RecoverResult r = recover_take(csv);
  EXPECT_EQ(r.csv_bytes_cut, 8u);
  EXPECT_TRUE(r.has_hidlog);
  EXPECT_EQ(r.hidlog_bytes_cut, log.size() - 3 - whole);
  EXPECT_EQ(read_text(csv), "time,a,b\n0,1,2\n");
  EXPECT_EQ(std::filesystem::file_size(dir / "t.hidlog"), whole);
  EXPECT_EQ(read_glove_csv(csv).frame_count(), 1u);
  // A complete take is left alone.
  const RecoverResult again = recover_take(csv);
  EXPECT_EQ(again.csv_bytes_cut, 0u);
  EXPECT_EQ(again.hidlog_bytes_cut, 0u);
}

// --- SIGKILL: the capture runs in a forked child with the fake device and is killed -9.

class Child {
 public:
  explicit Child(pid_t pid) : pid_(pid) {}
  ~Child() { kill_and_wait(); }
  int kill_and_wait() {
    if (pid_ <= 0) return status_;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status_, 0);
    pid_ = 0;
    return status_;
  }

 private:
  pid_t pid_;
  int status_ = 0;
};

// In the child: capture from a paced fake device until killed. Never returns.
[[noreturn]] void capture_in_child(const std::filesystem::path& csv, std::size_t count,
                                   int notify_fd) {
  try {
    const GloveProfile profile = generic_profile();
    FakeHidDevice device([](std::size_t i) { return generic_report(i); }, count,
                         FakeHidDevice::End::kQuiet);
    device.interval = std::chrono::microseconds(500);
    device.on_quiet = [notify_fd] {
      const char byte = 'q';
      (void)::write(notify_fd, &byte, 1);
    };
    CaptureOptions options;
    options.csv_path = csv;
    capture_take(device, profile, options);
  } catch (...) {
  }
  ::_exit(1);  // only reached on an error: the capture has no end of its own here
}

// Waits (bounded) until `predicate`; the bound is generous: this is no timing test.
template <typename F>
bool wait_until(F predicate, std::chrono::seconds bound = std::chrono::seconds(60)) {
  const auto give_up = std::chrono::steady_clock::now() + bound;
  while (!predicate()) {
    if (std::chrono::steady_clock::now() > give_up) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

TEST(CaptureKilled, FilesHoldEveryReportWithoutAStop) {
  TempDir dir;
  const auto csv = dir / "k.csv";
  constexpr std::size_t kCount = 200;
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    capture_in_child(csv, kCount, fds[1]);
  }
  ::close(fds[1]);
  Child child(pid);
  // The child's device has handed out every report and gone quiet; the take is still running
  // (no stop, no close, no fsync). Its periodic flush must bring every report to the files.
  pollfd p{fds[0], POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 60000), 1) << "the child never finished streaming";
  ::close(fds[0]);
  const auto quiet = std::chrono::steady_clock::now();
  ASSERT_TRUE(wait_until([&] { return count_lines(read_text(csv)) == kCount + 1; }))
      << "the CSV did not get every report while the take ran";
  const double flush_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - quiet).count();
  RecordProperty("flush_after_quiet_ms", std::to_string(flush_ms));  // information, not asserted
  const int status = child.kill_and_wait();
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  const GloveTake take = read_glove_csv(csv);
  ASSERT_EQ(take.frame_count(), kCount);
  for (std::size_t i = 0; i < kCount; ++i) {
    for (std::size_t c = 0; c < 18; ++c) ASSERT_EQ(take.at(i, c), generic_value(i, c));
  }
  const HidLog log = read_hid_log(dir / "k.hidlog");
  EXPECT_EQ(log.records.size(), kCount);
  EXPECT_EQ(log.torn_tail_bytes, 0u);
  const ReplayResult replay =
      replay_hid_log(dir / "k.hidlog", generic_profile(), dir / "replayed.csv");
  EXPECT_EQ(read_text(replay.csv), read_text(csv));
}

TEST(CaptureKilled, MidStreamLeavesReadableConsistentFiles) {
  TempDir dir;
  const auto csv = dir / "m.csv";
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    capture_in_child(csv, std::size_t(-1), fds[1]);  // streams until killed
  }
  ::close(fds[1]);
  ::close(fds[0]);
  Child child(pid);
  ASSERT_TRUE(wait_until([&] { return count_lines(read_text(csv)) > 100; }));
  const int status = child.kill_and_wait();
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  // Whatever the kill interrupted, recovery leaves whole lines and records only.
  recover_take(csv);
  const GloveTake take = read_glove_csv(csv);
  const HidLog log = read_hid_log(dir / "m.hidlog");
  ASSERT_GT(take.frame_count(), 100u);
  // The log is written before the CSV, so it holds every CSV row, and more by at most a batch.
  ASSERT_GE(log.records.size(), take.frame_count());
  for (std::size_t i = 0; i < take.frame_count(); ++i) {
    ASSERT_EQ(take.times_s[i], static_cast<double>(log.records[i].time_ns) / 1e9);
    for (std::size_t c = 0; c < 18; ++c) ASSERT_EQ(take.at(i, c), generic_value(i, c));
  }
  const ReplayResult replay =
      replay_hid_log(dir / "m.hidlog", generic_profile(), dir / "replayed.csv");
  const std::string replayed = read_text(replay.csv);
  const std::string recorded = read_text(csv);
  EXPECT_EQ(replayed.substr(0, recorded.size()), recorded);
}

}  // namespace
}  // namespace glovebake
