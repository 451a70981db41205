#include "capture/replay_hid_log.h"

#include "core/errors.h"

namespace glovebake {

ReplayResult replay_hid_log(const std::filesystem::path& hidlog, const GloveProfile& profile,
                            const std::filesystem::path& csv) {
  const HidLog log = read_hid_log(hidlog);
  if (log.header.transport != profile.transport) {
    const bool serial = log.header.transport == Transport::kSerial;
    throw InputError(profile.source, "/transport",
                     std::string("the log ") + hidlog.string() + " holds " +
                         (serial ? "a serial glove's bytes" : "HID reports") +
                         ", but this profile is for a " + (serial ? "HID" : "serial") + " glove");
  }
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

}  // namespace glovebake
