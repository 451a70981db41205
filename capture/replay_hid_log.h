#pragma once
// Offline decoding of a raw report log, e.g. with a corrected profile. Goes through the same
// TakeEncoder as live capture: the same log and profile give the live take's CSV byte for byte.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>

#include "capture/glove_profile.h"
#include "capture/hid_log.h"
#include "capture/take_files.h"

namespace glovebake {

struct ReplayResult {
  std::filesystem::path csv;  // the file written (numbered when `csv` existed)
  HidLogHeader header;
  std::size_t torn_tail_bytes = 0;  // a torn last record of the log, ignored
  TakeStats stats;
};

/// InputError (the profile, /transport) unless `log` (read from `path`) is of the profile's
/// transport: a HID profile cannot decode a serial glove's bytes, nor the other way round.
void require_log_transport(const HidLog& log, const std::filesystem::path& path,
                           const GloveProfile& profile);

/// Decodes every record of `hidlog` (a HID or a serial log) into a new take CSV at `csv` (never
/// overwriting: see create_take_files). InputError for a damaged log or a profile of the other
/// transport, OutputError when it cannot write.
ReplayResult replay_hid_log(const std::filesystem::path& hidlog, const GloveProfile& profile,
                            const std::filesystem::path& csv);

/// Hands every record of `log` to `on_record` at its recorded pace (record k at its time after
/// the first call), as capture's reader did live: a session reviewed as it happened. Returns
/// early when `stop` is set (polled at least every 50 ms).
void play_hid_log(const HidLog& log,
                  const std::function<void(std::uint64_t time_ns,
                                           std::span<const std::uint8_t> record)>& on_record,
                  const std::atomic<bool>* stop = nullptr);

}  // namespace glovebake
