// Serial gloves end to end on a pseudo-terminal: the capture opens the pty's slave as its port
// (termios, as for /dev/ttyUSB0) while the test plays the glove on the master side at 100 Hz.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <future>
#include <thread>

#include "capture/capture_take.h"
#include "capture/hid_log.h"
#include "capture/replay_hid_log.h"
#include "capture/serial_port.h"
#include "core/errors.h"
#include "importers/read_glove_csv.h"
#include "tests/capture/pty_glove.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using Clock = std::chrono::steady_clock;
using testing::Bytes;
using testing::PtyGlove;
using testing::read_text;
using testing::TempDir;

const std::string kSourceProfiles = std::string(GLOVEBAKE_SOURCE_DIR) + "/profiles/";
constexpr auto kPeriod = std::chrono::milliseconds(10);  // 100 Hz

GloveProfile shipped(const std::string& name) {
  return read_glove_profile(kSourceProfiles + name + ".json");
}

HidLogHeader serial_header(const std::string& path, const GloveProfile& profile) {
  HidLogHeader header;
  header.device.path = path;
  header.line_settings = profile.serial->line_settings();
  return header;
}

// Sends `bytes` at the next tick of a 100 Hz clock.
struct Pacer {
  Clock::time_point next = Clock::now();
  void send(PtyGlove& glove, const Bytes& bytes) {
    std::this_thread::sleep_until(next);
    glove.send(bytes);
    next += kPeriod;
  }
};

// Every good VMG30 packet's finger values, checked channel by channel against what was sent.
void expect_vmg30_rows(const GloveTake& take, const std::vector<std::size_t>& sent) {
  ASSERT_EQ(take.frame_count(), sent.size());
  for (const auto& [name, index] : testing::vmg30_sensor_indices()) {
    const auto column = std::find(take.sensors.begin(), take.sensors.end(), name);
    ASSERT_NE(column, take.sensors.end()) << name;
    const auto c = static_cast<std::size_t>(column - take.sensors.begin());
    for (std::size_t row = 0; row < sent.size(); ++row) {
      ASSERT_EQ(take.at(row, c), testing::vmg30_sample(sent[row]).values[index])
          << name << " row " << row;
    }
  }
}

TEST(SerialCapture, Vmg30KeepsEveryGoodPacketThroughGlitchesAndAnUnplug) {
  TempDir dir;
  const GloveProfile profile = shipped("vmg30");
  PtyGlove glove;
  auto port = SerialPort::open(glove.slave_path(), *profile.serial);
  CaptureOptions options;
  options.csv_path = dir / "take.csv";
  options.profile_name = profile.name;
  auto capture = std::async(std::launch::async, [&] {
    return capture_take(*port, serial_header(glove.slave_path(), profile), profile, options);
  });

  // A real glove streams only once told to: the quaternion-mode start-sampling command.
  ASSERT_TRUE(glove.wait_for(testing::hex("24 0a 03 01 32 23")));
  Pacer pacer;
  std::vector<std::size_t> good;
  auto send_good = [&](std::size_t i) {
    pacer.send(glove, testing::vmg30_packet(i));
    good.push_back(i);
  };
  for (std::size_t i = 0; i < 40; ++i) send_good(i);
  Bytes bad_check = testing::vmg30_packet(40);
  bad_check[60] ^= 0x01;
  pacer.send(glove, bad_check);
  for (std::size_t i = 41; i < 70; ++i) send_good(i);
  const Bytes torn = testing::vmg30_packet(70);
  pacer.send(glove, Bytes(torn.begin(), torn.begin() + 50));
  for (std::size_t i = 71; i < 90; ++i) send_good(i);
  pacer.next += std::chrono::milliseconds(400);              // the glove stalls
  pacer.send(glove, testing::vmg30_frame(0x13, {1, 2, 3}));  // a reply, not a sample
  for (std::size_t i = 90; i < 130; ++i) send_good(i);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  glove.hang_up();  // unplugged

  const CaptureResult result = capture.get();
  EXPECT_EQ(result.end, CaptureEnd::kDisconnected) << result.disconnect_error;
  EXPECT_EQ(result.paths.log, dir / "take.serlog");
  const FramingStats& f = result.stats.framing;
  EXPECT_EQ(result.stats.decode.decoded, good.size());
  EXPECT_EQ(f.packets, good.size() + 1);
  EXPECT_EQ(f.other_packets, 1u);
  EXPECT_EQ(f.bad_checksum, 1u);
  EXPECT_EQ(f.bad_framing, 1u);
  EXPECT_EQ(f.skipped_bytes, bad_check.size() + 50);
  expect_vmg30_rows(read_glove_csv(result.paths.csv), good);

  // The log holds the bytes as they came; replaying it gives the live CSV byte for byte.
  const HidLog log = read_hid_log(result.paths.log);
  EXPECT_EQ(log.header.transport, Transport::kSerial);
  EXPECT_EQ(log.header.device.path, glove.slave_path());
  EXPECT_EQ(log.header.line_settings, "230400 8N1");
  std::size_t logged = 0;
  for (const auto& r : log.records) logged += r.bytes.size();
  EXPECT_EQ(logged, good.size() * 92 + bad_check.size() + 50 + 8);
  const ReplayResult replay = replay_hid_log(result.paths.log, profile, dir / "replayed.csv");
  EXPECT_EQ(read_text(replay.csv), read_text(result.paths.csv));
  EXPECT_EQ(replay.stats.framing.bad_framing, 1u);
  // A HID profile cannot decode a serial log.
  EXPECT_INPUT_ERROR(replay_hid_log(result.paths.log, shipped("generic"), dir / "hid.csv"),
                     "generic.json:/transport:", "serial glove's bytes");
}

TEST(SerialCapture, CyberGloveStartsAndStopsCleanly) {
  TempDir dir;
  const GloveProfile profile = shipped("cyberglove-18");
  PtyGlove glove;
  auto port = SerialPort::open(glove.slave_path(), *profile.serial);
  std::atomic<bool> stop{false};
  CaptureOptions options;
  options.csv_path = dir / "cg.glove.csv";
  options.stop = &stop;
  auto capture = std::async(std::launch::async, [&] {
    return capture_take(*port, serial_header(glove.slave_path(), profile), profile, options);
  });
  ASSERT_TRUE(glove.wait_for(testing::hex("75 20 30 0d")));  // "u 0\r": no status byte
  ASSERT_TRUE(glove.wait_for(testing::hex("53")));           // 'S': stream
  Pacer pacer;
  constexpr std::size_t kRecords = 60;
  for (std::size_t i = 0; i < kRecords; ++i) pacer.send(glove, testing::cyberglove_record(i));
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  stop = true;
  EXPECT_TRUE(glove.wait_for(testing::hex("03"))) << "no stop command (Ctrl-C) was sent";
  const CaptureResult result = capture.get();
  EXPECT_EQ(result.end, CaptureEnd::kStopped);
  EXPECT_EQ(result.paths.log, dir / "cg.glove.serlog");

  const GloveTake take = read_glove_csv(result.paths.csv);
  ASSERT_EQ(take.frame_count(), kRecords);
  ASSERT_EQ(take.sensors.size(), 18u);
  EXPECT_EQ(take.sensors[0], "thumb_roll");
  EXPECT_EQ(take.sensors[17], "wrist_abd");
  for (std::size_t i = 0; i < kRecords; ++i) {
    for (std::size_t s = 0; s < 18; ++s) ASSERT_EQ(take.at(i, s), testing::cyberglove_value(i, s));
  }
  EXPECT_EQ(result.stats.framing.skipped_bytes, 0u);
}

TEST(SerialPort, ErrorsNameThePort) {
  const SerialSettings settings = *shipped("vmg30").serial;
  EXPECT_INPUT_ERROR(SerialPort::open("/nonexistent/ttyUSB9", settings), "/nonexistent/ttyUSB9",
                     "cannot open the serial port: No such file or directory");
  TempDir dir;
  const auto file = dir.write("not-a-tty", "");
  EXPECT_INPUT_ERROR(SerialPort::open(file.string(), settings), "not-a-tty", "not a serial port");
}

// --- The real program, the glove on a pty.

// Starts `glovebake capture ARGS...` with its output in `output`; returns the pid.
pid_t start_capture(const std::vector<std::string>& arguments,
                    const std::filesystem::path& output) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  const int out = ::open(output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ::dup2(out, STDOUT_FILENO);
  ::dup2(out, STDERR_FILENO);
  std::vector<char*> argv = {const_cast<char*>(GLOVEBAKE_CLI), const_cast<char*>("capture")};
  for (const auto& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv(GLOVEBAKE_CLI, argv.data());
  ::_exit(127);
}

TEST(SerialCaptureCommand, RecordsATakeAndSaysWhatCameThrough) {
  TempDir dir;
  PtyGlove glove;
  const auto csv = dir / "t.csv";
  const pid_t pid = start_capture(
      {"--profile", "vmg30", "--serial", glove.slave_path(), "--duration", "3s", "-o", csv},
      dir / "output.txt");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(glove.wait_for(testing::hex("24 0a 03 01 32 23")));
  Pacer pacer;
  for (std::size_t i = 0; i < 50; ++i) pacer.send(glove, testing::vmg30_packet(i));
  Bytes bad = testing::vmg30_packet(50);
  bad[20] ^= 0x10;
  pacer.send(glove, bad);
  for (std::size_t i = 51; i < 60; ++i) pacer.send(glove, testing::vmg30_packet(i));
  EXPECT_TRUE(glove.wait_for(testing::hex("24 0a 03 00 31 23"))) << "no stop command";
  int status = 0;
  ::waitpid(pid, &status, 0);
  const std::string output = read_text(dir / "output.txt");
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << output;
  EXPECT_NE(output.find("capture: " + glove.slave_path() + " at 230400 8N1 with profile"),
            std::string::npos)
      << output;
  EXPECT_NE(output.find("(raw bytes: " + (dir / "t.serlog").string() + ")"), std::string::npos)
      << output;
  EXPECT_NE(output.find("59 packets: 59 decoded, 1 with a bad check byte, 0 torn or misframed, "
                        "0 of another kind, 0 malformed (too short), 92 bytes outside packets"),
            std::string::npos)
      << output;
  EXPECT_EQ(read_glove_csv(csv).frame_count(), 59u);
}

// --- kill -9 while streaming.

TEST(SerialCaptureKilled, LosesAtMostTheLast100Milliseconds) {
  TempDir dir;
  PtyGlove glove;
  const auto csv = dir / "k.csv";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int quiet = ::open("/dev/null", O_WRONLY);
    ::dup2(quiet, STDOUT_FILENO);
    ::dup2(quiet, STDERR_FILENO);
    ::execl(GLOVEBAKE_CLI, GLOVEBAKE_CLI, "capture", "--profile", "vmg30", "--serial",
            glove.slave_path().c_str(), "-o", csv.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ASSERT_TRUE(glove.wait_for(testing::hex("24 0a 03 01 32 23")));
  Pacer pacer;
  std::vector<Clock::time_point> sent_at;
  for (std::size_t i = 0; i < 150; ++i) {
    pacer.send(glove, testing::vmg30_packet(i));
    sent_at.push_back(Clock::now());
  }
  const auto killed_at = Clock::now();
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  const std::size_t promised = static_cast<std::size_t>(std::count_if(
      sent_at.begin(), sent_at.end(),
      [&](Clock::time_point t) { return t <= killed_at - std::chrono::milliseconds(100); }));
  recover_take(csv);  // a torn last line, if the kill cut one
  const GloveTake take = read_glove_csv(csv);
  RecordProperty("rows_kept", std::to_string(take.frame_count()));
  EXPECT_GE(take.frame_count(), promised) << "more than the last 100 ms was lost";
  std::vector<std::size_t> rows(take.frame_count());
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = i;
  expect_vmg30_rows(take, rows);
  // The log is written first: it has every packet the CSV has.
  const HidLog log = read_hid_log(dir / "k.serlog");
  std::size_t logged = 0;
  for (const auto& r : log.records) logged += r.bytes.size();
  EXPECT_GE(logged, take.frame_count() * 92);
}

}  // namespace
}  // namespace glovebake
