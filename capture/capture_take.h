#pragma once
// Live capture of a glove take: a reader thread takes records (HID reports, or serial bytes)
// from the device and stamps them with the monotonic clock; the calling thread appends them to the
// raw log and the take CSV at least every kFlushInterval, so a crash keeps all but the last
// moments. Not written via AtomicFile on purpose: a temporary renamed at the end would lose the
// whole take on a crash.

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>

#include "capture/glove_profile.h"
#include "capture/hid_device.h"
#include "capture/hid_log.h"
#include "capture/record_source.h"
#include "capture/take_files.h"

namespace glovebake {

inline constexpr std::chrono::milliseconds kFlushInterval{50};  // well inside the 100 ms promised

struct CaptureProgress {
  double elapsed_s = 0.0;
  double rate_hz = 0.0;  // reports per second over about the last second
  const TakeStats* stats = nullptr;
};

struct CaptureOptions {
  std::filesystem::path csv_path;           // requested name, ends in ".csv" (see take_paths)
  std::optional<double> duration_s;         // reports from this time on are not recorded
  const std::atomic<bool>* stop = nullptr;  // polled; a signal handler may set it
  std::string profile_name;                 // for the log header
  std::function<void(const CaptureProgress&)> on_progress;  // about 4 times a second
  /// Called by the reader thread with each record as it arrives, before it is written: for a
  /// live preview. Must return at once (copy and hand over, never wait on anything slow).
  std::function<void(std::uint64_t time_ns, std::span<const std::uint8_t> record)> on_record;
};

enum class CaptureEnd { kStopped, kDuration, kDisconnected };

struct CaptureResult {
  TakePaths paths;
  CaptureEnd end = CaptureEnd::kStopped;
  std::string disconnect_error;  // the device's words when end == kDisconnected
  double elapsed_s = 0.0;
  TakeStats stats;
};

/// Records until `stop`, the duration or a disconnect, then syncs and closes both files.
/// `log_header` describes the device (its profile and start time are filled in here); the log
/// is a serial one when the profile's transport is serial. Throws OutputError when a file
/// cannot be written, InputError when the device cannot be started (the reader thread is
/// stopped first).
CaptureResult capture_take(RecordSource& source, HidLogHeader log_header,
                           const GloveProfile& profile, const CaptureOptions& options);

/// A HID glove: the log header describes `device`.
CaptureResult capture_take(HidDevice& device, const GloveProfile& profile,
                           const CaptureOptions& options);

}  // namespace glovebake
