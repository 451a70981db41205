#pragma once
// A serial glove's port (termios): raw mode at the profile's speed and framing, opened
// exclusively. A record is whatever one read() returned, so the raw log keeps the bytes as they
// arrived, with their times; packets are found later by PacketFramer.

#include <memory>
#include <string>
#include <vector>

#include "capture/glove_profile.h"
#include "capture/record_source.h"

namespace glovebake {

class SerialPort final : public RecordSource {
 public:
  /// Opens and configures `path` (a tty such as /dev/ttyUSB0). Missing, busy (another program
  /// holds it), not a terminal or not configurable is an InputError naming the path.
  static std::unique_ptr<SerialPort> open(const std::string& path, const SerialSettings& settings);
  ~SerialPort() override;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  ReadStatus read(std::vector<std::uint8_t>& record, int timeout_ms, std::string& error) override;
  /// Writes the profile's start commands (each followed by its gap).
  void start() override;
  /// Writes the stop commands; a port that no longer takes them is left as it is.
  void stop() override;

  const std::string& path() const { return path_; }

 private:
  SerialPort(int fd, std::string path, const SerialSettings& settings);
  void write_commands(const std::vector<std::vector<std::uint8_t>>& commands);

  int fd_;
  std::string path_;
  SerialSettings settings_;
};

struct SerialPortInfo {
  std::string path;    // /dev/ttyUSB0: what --serial takes
  std::string stable;  // its /dev/serial/by-id/ name (the same adapter after a re-plug), if any
};

/// USB and Bluetooth serial ports (/dev/ttyUSB*, /dev/ttyACM*, /dev/rfcomm*), sorted by path.
/// Built-in ttyS ports are left out: the kernel creates them whether or not anything is there.
std::vector<SerialPortInfo> list_serial_ports();

/// Speeds termios has a constant for (B1200 ... B4000000).
bool is_standard_baud(int baud);
std::string standard_bauds_text();  // "1200, 2400, ..." for messages

}  // namespace glovebake
