#pragma once
// A scripted HID device behind the same interface as the hidapi one: hands out `count`
// reports made by `make_report(i)`, then is unplugged or goes quiet (times out for ever).

#include <chrono>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

#include "capture/hid_device.h"

namespace glovebake::testing {

class FakeHidDevice final : public HidDevice {
 public:
  enum class End { kUnplug, kQuiet };

  FakeHidDevice(std::function<std::vector<std::uint8_t>(std::size_t)> make_report,
                std::size_t count, End end)
      : make_report_(std::move(make_report)), count_(count), end_(end) {
    info_.vendor_id = 0x1209;
    info_.product_id = 0x0001;
    info_.product = "fake glove";
    info_.path = "fake:0";
  }

  /// Sleep before each report, to pace a stream like a real glove.
  std::chrono::microseconds interval{0};
  /// Called once, from the reader thread, when the device first goes quiet.
  std::function<void()> on_quiet;

  const HidDeviceInfo& info() const override { return info_; }

  ReadStatus read(std::vector<std::uint8_t>& report, int timeout_ms, std::string& error) override {
    if (next_ < count_) {
      if (interval.count() > 0) std::this_thread::sleep_for(interval);
      report = make_report_(next_++);
      return ReadStatus::kReport;
    }
    if (end_ == End::kUnplug) {
      error = "fake device unplugged";
      return ReadStatus::kDisconnected;
    }
    if (on_quiet && !quiet_) on_quiet();
    quiet_ = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
    return ReadStatus::kTimeout;
  }

  std::size_t handed_out() const { return next_; }

 private:
  std::function<std::vector<std::uint8_t>(std::size_t)> make_report_;
  std::size_t count_;
  End end_;
  HidDeviceInfo info_;
  std::size_t next_ = 0;
  bool quiet_ = false;
};

/// A report for profiles/generic.json: id 1, 8-bit counter, 18 little-endian u16 channels.
inline std::vector<std::uint8_t> generic_report(std::uint8_t counter,
                                                const std::vector<std::uint16_t>& values) {
  std::vector<std::uint8_t> report = {1, counter};
  for (std::uint16_t v : values) {
    report.push_back(static_cast<std::uint8_t>(v & 0xFF));
    report.push_back(static_cast<std::uint8_t>(v >> 8));
  }
  return report;
}

inline std::uint16_t generic_value(std::size_t report, std::size_t channel) {
  return static_cast<std::uint16_t>((report * 7 + channel * 1000 + 3) % 65536);
}

inline std::vector<std::uint8_t> generic_report(std::size_t i) {
  std::vector<std::uint16_t> values(18);
  for (std::size_t c = 0; c < values.size(); ++c) values[c] = generic_value(i, c);
  return generic_report(static_cast<std::uint8_t>(i & 0xFF), values);
}

}  // namespace glovebake::testing
