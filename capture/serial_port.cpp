#include "capture/serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <thread>
#include <utility>

#include "core/errors.h"

namespace glovebake {
namespace {

struct Speed {
  int baud;
  speed_t constant;
};

constexpr Speed kSpeeds[] = {
    {1200, B1200},       {2400, B2400},       {4800, B4800},       {9600, B9600},
    {19200, B19200},     {38400, B38400},     {57600, B57600},     {115200, B115200},
    {230400, B230400},   {460800, B460800},   {500000, B500000},   {576000, B576000},
    {921600, B921600},   {1000000, B1000000}, {1152000, B1152000}, {1500000, B1500000},
    {2000000, B2000000}, {2500000, B2500000}, {3000000, B3000000}, {3500000, B3500000},
    {4000000, B4000000},
};

constexpr std::size_t kReadBytes = 4096;
constexpr int kWriteTimeoutMs = 1000;

std::string os_error(int error) { return std::strerror(error); }

// A port whose settings cannot all be applied reads garbage: check what the driver took.
bool same_settings(const termios& wanted, const termios& got) {
  constexpr tcflag_t kLine = CSIZE | PARENB | PARODD | CSTOPB;
  return cfgetispeed(&wanted) == cfgetispeed(&got) && cfgetospeed(&wanted) == cfgetospeed(&got) &&
         (wanted.c_cflag & kLine) == (got.c_cflag & kLine);
}

}  // namespace

std::vector<SerialPortInfo> list_serial_ports() {
  namespace fs = std::filesystem;
  std::vector<SerialPortInfo> ports;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator("/dev", error)) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with("ttyUSB") || name.starts_with("ttyACM") || name.starts_with("rfcomm"))
      ports.push_back({entry.path().string(), ""});
  }
  for (const auto& entry : fs::directory_iterator("/dev/serial/by-id", error)) {
    const fs::path target = fs::canonical(entry.path(), error);
    if (error) continue;
    for (auto& port : ports)
      if (port.path == target.string()) port.stable = entry.path().string();
  }
  std::sort(ports.begin(), ports.end(),
            [](const SerialPortInfo& a, const SerialPortInfo& b) { return a.path < b.path; });
  return ports;
}

bool is_standard_baud(int baud) {
  for (const Speed& s : kSpeeds)
    if (s.baud == baud) return true;
  return false;
}

std::string standard_bauds_text() {
  std::string text;
  for (const Speed& s : kSpeeds) text += (text.empty() ? "" : ", ") + std::to_string(s.baud);
  return text;
}

std::unique_ptr<SerialPort> SerialPort::open(const std::string& path,
                                             const SerialSettings& settings) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int error = errno;
    std::string hint;
    if (error == EACCES) hint = " (is the user in the 'dialout' group?)";
    if (error == EBUSY) hint = " (another program has the port open)";
    throw InputError(path, "", "cannot open the serial port: " + os_error(error) + hint);
  }
  auto fail = [&](const std::string& what) {
    const int error = errno;
    ::close(fd);
    throw InputError(path, "", what + ": " + os_error(error));
  };
  if (!::isatty(fd)) {
    ::close(fd);
    throw InputError(path, "", "not a serial port (not a terminal device)");
  }
  // Exclusive: a second capture (or a modem manager) opening the port would steal bytes.
  if (::ioctl(fd, TIOCEXCL) != 0) fail("cannot get the port to itself (TIOCEXCL)");
  termios tty{};
  if (::tcgetattr(fd, &tty) != 0) fail("cannot read the port's settings");
  ::cfmakeraw(&tty);
  speed_t speed = B0;
  for (const Speed& s : kSpeeds)
    if (s.baud == settings.baud) speed = s.constant;
  ::cfsetispeed(&tty, speed);
  ::cfsetospeed(&tty, speed);
  tty.c_cflag &= ~(CSIZE | PARENB | PARODD | CSTOPB | CRTSCTS);
  tty.c_cflag |= CLOCAL | CREAD | HUPCL;
  tty.c_cflag |= settings.data_bits == 5   ? CS5
                 : settings.data_bits == 6 ? CS6
                 : settings.data_bits == 7 ? CS7
                                           : CS8;
  if (settings.parity != Parity::kNone) tty.c_cflag |= PARENB;
  if (settings.parity == Parity::kOdd) tty.c_cflag |= PARODD;
  if (settings.stop_bits == 2) tty.c_cflag |= CSTOPB;
  if (settings.parity != Parity::kNone) tty.c_iflag |= INPCK;
  tty.c_cc[VMIN] = 0;
  tty.c_cc[VTIME] = 0;
  if (::tcsetattr(fd, TCSANOW, &tty) != 0) fail("cannot set " + settings.line_settings());
  termios applied{};
  if (::tcgetattr(fd, &applied) != 0) fail("cannot read the port's settings back");
  if (!same_settings(tty, applied)) {
    ::close(fd);
    throw InputError(path, "", "the port does not take " + settings.line_settings());
  }
  // Bytes from before the take (a glove that was already streaming) are not part of it.
  ::tcflush(fd, TCIOFLUSH);
  return std::unique_ptr<SerialPort>(new SerialPort(fd, path, settings));
}

SerialPort::SerialPort(int fd, std::string path, const SerialSettings& settings)
    : fd_(fd), path_(std::move(path)), settings_(settings) {}

SerialPort::~SerialPort() { ::close(fd_); }

ReadStatus SerialPort::read(std::vector<std::uint8_t>& record, int timeout_ms, std::string& error) {
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, timeout_ms);
  if (ready < 0) {
    if (errno == EINTR) return ReadStatus::kTimeout;
    error = "poll: " + os_error(errno);
    return ReadStatus::kDisconnected;
  }
  if (ready == 0) return ReadStatus::kTimeout;
  record.resize(kReadBytes);
  const ssize_t got = ::read(fd_, record.data(), record.size());
  if (got > 0) {
    record.resize(static_cast<std::size_t>(got));
    return ReadStatus::kReport;
  }
  if (got < 0 && (errno == EAGAIN || errno == EINTR)) return ReadStatus::kTimeout;
  // Unplugged USB adapters and closed pseudo-terminals hang up: EIO, or readable with no bytes.
  error =
      got < 0 ? os_error(errno) : std::string((p.revents & POLLHUP) ? "hung up" : "end of file");
  return ReadStatus::kDisconnected;
}

void SerialPort::write_commands(const std::vector<std::vector<std::uint8_t>>& commands) {
  for (const auto& command : commands) {
    std::size_t done = 0;
    const auto give_up =
        std::chrono::steady_clock::now() + std::chrono::milliseconds(kWriteTimeoutMs);
    while (done < command.size()) {
      const ssize_t wrote = ::write(fd_, command.data() + done, command.size() - done);
      if (wrote > 0) {
        done += static_cast<std::size_t>(wrote);
        continue;
      }
      if (wrote < 0 && errno != EAGAIN && errno != EINTR)
        throw InputError(path_, "", "cannot send a command to the glove: " + os_error(errno));
      if (std::chrono::steady_clock::now() > give_up)
        throw InputError(path_, "", "the port takes no command (write timed out after 1 s)");
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, 10);
    }
    ::tcdrain(fd_);
    std::this_thread::sleep_for(std::chrono::milliseconds(settings_.command_gap_ms));
  }
}

void SerialPort::start() { write_commands(settings_.start_commands); }

void SerialPort::stop() {
  try {
    write_commands(settings_.stop_commands);
  } catch (const InputError&) {
    // The take is already complete; a glove that no longer listens keeps streaming, harmless.
  }
}

}  // namespace glovebake
