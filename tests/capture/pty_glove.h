#pragma once
// A serial glove on a pseudo-terminal, for tests: capture opens slave_path() as its port; the
// test writes the glove's bytes to the master side and reads the commands capture sends.
// Packet builders for the shipped VMG30 and CyberGlove profiles follow their protocols.

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace glovebake::testing {

using Bytes = std::vector<std::uint8_t>;

class PtyGlove {
 public:
  PtyGlove() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0)
      throw std::runtime_error("no pseudo-terminal");
    slave_path_ = ::ptsname(master_);
    // Held open so that the master's writes never meet a slave nobody has open.
    slave_ = ::open(slave_path_.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (slave_ < 0) throw std::runtime_error("cannot open " + slave_path_);
  }
  ~PtyGlove() {
    hang_up();
    ::close(slave_);
  }
  PtyGlove(const PtyGlove&) = delete;
  PtyGlove& operator=(const PtyGlove&) = delete;

  const std::string& slave_path() const { return slave_path_; }

  /// Waits (bounded) until capture has written `command` since the last wait; true if it did.
  bool wait_for(const Bytes& command, std::chrono::milliseconds bound = std::chrono::seconds(30)) {
    const auto give_up = std::chrono::steady_clock::now() + bound;
    for (;;) {
      const auto at = std::search(received_.begin() + static_cast<std::ptrdiff_t>(seen_),
                                  received_.end(), command.begin(), command.end());
      if (at != received_.end()) {
        seen_ = static_cast<std::size_t>(at - received_.begin()) + command.size();
        return true;
      }
      if (std::chrono::steady_clock::now() > give_up) return false;
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 10) == 1 && (p.revents & POLLIN)) {
        std::uint8_t buffer[256];
        const ssize_t got = ::read(master_, buffer, sizeof buffer);
        if (got > 0) received_.insert(received_.end(), buffer, buffer + got);
      }
    }
  }

  void send(std::span<const std::uint8_t> bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t wrote = ::write(master_, bytes.data() + done, bytes.size() - done);
      if (wrote <= 0) throw std::runtime_error("pty write failed");
      done += static_cast<std::size_t>(wrote);
    }
  }

  /// The glove is unplugged: the capture's port hangs up.
  void hang_up() {
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }

  const Bytes& received() const { return received_; }

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
  Bytes received_;
  std::size_t seen_ = 0;
};

inline Bytes hex(const std::string& text) {
  Bytes bytes;
  for (std::size_t i = 0; i + 1 < text.size(); i += 3)
    bytes.push_back(static_cast<std::uint8_t>(std::stoi(text.substr(i, 2), nullptr, 16)));
  return bytes;
}

// --- VMG30: '$', type 0x0a, length (payload + 2), payload, byte sum, '#'. Quaternion mode's
// payload: mode 1, u16 device id, u32 clock (ms), 8 × i32 quaternion components (wrist, hand;
// 1.0 = 65536), 24 × u16 sensor values; all big endian.

struct Vmg30Sample {
  std::uint32_t clock_ms = 0;
  std::array<std::int32_t, 8> quaternions{};
  std::array<std::uint16_t, 24> values{};
};

/// Sample i: values that put '$' (0x24) and '#' (0x23) bytes inside packets, as real data does.
inline Vmg30Sample vmg30_sample(std::size_t i) {
  Vmg30Sample s;
  s.clock_ms = static_cast<std::uint32_t>(10 * i);
  for (std::size_t q = 0; q < 8; ++q)
    s.quaternions[q] = static_cast<std::int32_t>(i * 977) - static_cast<std::int32_t>(q * 40000);
  for (std::size_t k = 0; k < 24; ++k)
    s.values[k] = static_cast<std::uint16_t>((i * 37 + k * 0x2423) % 1000 + (k % 3) * 0x2300);
  return s;
}

inline void put_be(Bytes& out, std::uint32_t value, int bytes) {
  for (int b = bytes - 1; b >= 0; --b) out.push_back(static_cast<std::uint8_t>(value >> (8 * b)));
}

inline Bytes vmg30_frame(std::uint8_t type, const Bytes& payload) {
  Bytes p;
  p.reserve(payload.size() + 5);
  p.push_back(0x24);
  p.push_back(type);
  p.push_back(static_cast<std::uint8_t>(payload.size() + 2));
  for (std::uint8_t b : payload) p.push_back(b);
  std::uint8_t sum = 0;
  for (std::uint8_t b : p) sum = static_cast<std::uint8_t>(sum + b);
  p.push_back(sum);
  p.push_back(0x23);
  return p;
}

inline Bytes vmg30_packet(const Vmg30Sample& s) {
  Bytes payload = {0x01};
  put_be(payload, 0x0102, 2);
  put_be(payload, s.clock_ms, 4);
  for (std::int32_t q : s.quaternions) put_be(payload, static_cast<std::uint32_t>(q), 4);
  for (std::uint16_t v : s.values) put_be(payload, v, 2);
  return vmg30_frame(0x0a, payload);
}

inline Bytes vmg30_packet(std::size_t i) { return vmg30_packet(vmg30_sample(i)); }

/// Sensor index in the VMG30's 24 values for each finger channel of profiles/vmg30.json.
inline const std::vector<std::pair<std::string, int>>& vmg30_sensor_indices() {
  static const std::vector<std::pair<std::string, int>> indices = {
      {"thumb_ip", 0},         {"thumb_mcp", 1},         {"index_pip", 2},
      {"index_mcp", 3},        {"middle_pip", 4},        {"middle_mcp", 5},
      {"ring_pip", 6},         {"ring_mcp", 7},          {"little_pip", 8},
      {"little_mcp", 9},       {"palm_arch", 10},        {"thumb_roll", 12},
      {"thumb_index_abd", 19}, {"index_middle_abd", 20}, {"middle_ring_abd", 21},
      {"ring_little_abd", 22},
  };
  return indices;
}

// --- CyberGlove-style streaming: 'S', 18 sensor bytes (1..255: 0 ends the record), 0.

inline std::uint8_t cyberglove_value(std::size_t record, std::size_t sensor) {
  return static_cast<std::uint8_t>(1 + (record * 11 + sensor * 29) % 255);  // 'S' = 83 occurs
}

inline Bytes cyberglove_record(std::size_t i) {
  Bytes r = {'S'};
  for (std::size_t s = 0; s < 18; ++s) r.push_back(cyberglove_value(i, s));
  r.push_back(0);
  return r;
}

}  // namespace glovebake::testing
