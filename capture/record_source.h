#pragma once
// What capture reads from: a HID device (one input report per record) or a serial port (the
// bytes of one read() per record). Tests stand a scripted source where the glove would be.

#include <cstdint>
#include <string>
#include <vector>

namespace glovebake {

enum class ReadStatus { kReport, kTimeout, kDisconnected };

class RecordSource {
 public:
  virtual ~RecordSource() = default;
  /// Waits up to `timeout_ms` for one record. kReport: `record` holds it. kDisconnected: the
  /// device is gone (unplugged or failing) and `error` says how; no later call will return a
  /// record. Never throws. Called by one thread at a time.
  virtual ReadStatus read(std::vector<std::uint8_t>& record, int timeout_ms,
                          std::string& error) = 0;
  /// Called once the take's files exist and the reader runs: e.g. the glove's start command.
  /// Throws InputError when the device cannot be told.
  virtual void start() {}
  /// Called at a clean end (not after a disconnect), once the reader has stopped.
  virtual void stop() {}
};

}  // namespace glovebake
