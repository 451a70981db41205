#include "capture/replay_hid_log.h"

#include <chrono>
#include <thread>

#include "core/errors.h"

namespace glovebake {

void require_log_transport(const HidLog& log, const std::filesystem::path& path,
                           const GloveProfile& profile) {
  if (log.header.transport == profile.transport) return;
  const bool serial = log.header.transport == Transport::kSerial;
  throw InputError(profile.source, "/transport",
                   std::string("the log ") + path.string() + " holds " +
                       (serial ? "a serial glove's bytes" : "HID reports") +
                       ", but this profile is for a " + (serial ? "HID" : "serial") + " glove");
}

ReplayResult replay_hid_log(const std::filesystem::path& hidlog, const GloveProfile& profile,
                            const std::filesystem::path& csv) {
  const HidLog log = read_hid_log(hidlog);
  require_log_transport(log, hidlog, profile);
  ReplayResult result;
  result.header = log.header;
  result.torn_tail_bytes = log.torn_tail_bytes;

  TakeFiles files;
  create_take_files(csv, false, files);
  result.csv = files.paths.csv;
  TakeEncoder encoder(profile);
  std::string text = encoder.csv_header();
  constexpr std::size_t kBatchBytes = 1 << 20;
  for (const HidLogRecord& record : log.records) {
    encoder.add(record.time_ns, record.bytes, text);
    if (text.size() >= kBatchBytes) {
      files.csv.append(text);
      text.clear();
    }
  }
  encoder.finish();
  files.csv.append(text);
  files.csv.sync();
  files.csv.close();
  result.stats = encoder.stats();
  return result;
}

void play_hid_log(const HidLog& log,
                  const std::function<void(std::uint64_t time_ns,
                                           std::span<const std::uint8_t> record)>& on_record,
                  const std::atomic<bool>* stop) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  for (const HidLogRecord& record : log.records) {
    const auto due = start + std::chrono::nanoseconds(record.time_ns);
    while (Clock::now() < due) {
      if (stop && stop->load()) return;
      std::this_thread::sleep_until(std::min(due, Clock::now() + std::chrono::milliseconds(50)));
    }
    if (stop && stop->load()) return;
    on_record(record.time_ns, record.bytes);
  }
}

}  // namespace glovebake
