#pragma once
// The files of a recorded take: naming (a take is never overwritten), creation, the CSV rows
// decoded from reports or serial packets (shared by live capture and replay, so both write the
// same bytes), and trimming a torn tail after a crash.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "capture/append_file.h"
#include "capture/decode_report.h"
#include "capture/glove_profile.h"
#include "capture/record_decoder.h"

namespace glovebake {

struct TakePaths {
  std::filesystem::path csv;
  std::filesystem::path log;  // NAME.hidlog (HID reports) or NAME.serlog (serial bytes)
};

/// ".hidlog" or ".serlog".
const char* raw_log_extension(Transport transport);

/// Take `number` of `requested` (which ends in ".csv"): 1 is `requested` itself with the log
/// NAME.hidlog beside NAME.csv; 2, 3, ... are NAME-2.csv / NAME-2.hidlog, .... A ".glove.csv"
/// suffix stays whole: cup.glove.csv, cup-2.glove.csv (log cup.glove.hidlog, cup-2.glove.hidlog).
/// A serial glove's log is NAME.serlog.
TakePaths take_paths(const std::filesystem::path& requested, int number,
                     Transport transport = Transport::kHid);

struct TakeFiles {
  TakePaths paths;
  AppendFile csv;
  AppendFile log;  // not opened when created without a log
};

/// Creates the first numbered take whose CSV (and, with a log, the log) does not exist yet,
/// with O_EXCL, so that an existing take is never overwritten, also not by a concurrent run.
void create_take_files(const std::filesystem::path& requested, bool with_log, TakeFiles& files,
                       Transport transport = Transport::kHid);

/// Record -> CSV rows. Live capture and replay both go through this, in record order. A HID
/// record is one report; a serial record is bytes as read, and a packet gets the time of the
/// record that completed it.
class TakeEncoder {
 public:
  explicit TakeEncoder(const GloveProfile& profile);

  /// "time,<channel>,...\n".
  std::string csv_header() const;
  /// Decodes one record received `time_ns` after the start; appends a row ("time,v,...\n",
  /// time in seconds) to `csv` for each glove-data report or packet in it. Returns the rows.
  std::size_t add(std::uint64_t time_ns, std::span<const std::uint8_t> record, std::string& csv);
  /// At the end of the take: counts a serial packet that never completed.
  void finish() { decoder_.finish(); }

  const TakeStats& stats() const { return decoder_.stats(); }

 private:
  const GloveProfile* profile_;
  RecordDecoder decoder_;
};

/// Calls `record(time_ns, report)` for each record of hid_log.h's encoding in `records`
/// (whole records, as produced by append_hid_log_record).
template <typename F>
void for_each_hid_log_record(std::string_view records, F&& record);

struct RecoverResult {
  std::size_t csv_bytes_cut = 0;     // a torn last line
  std::size_t hidlog_bytes_cut = 0;  // a torn last record
  bool has_hidlog = false;
};

/// Cuts what a crash may leave at the end of a take: the CSV after its last newline, the log
/// (TAKE.hidlog or TAKE.serlog beside TAKE.csv, if there) after its last good record. InputError
/// when the log is damaged elsewhere; OutputError when a file cannot be truncated.
RecoverResult recover_take(const std::filesystem::path& csv);

// --- implementation

template <typename F>
void for_each_hid_log_record(std::string_view records, F&& record) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(records.data());
  const auto* end = p + records.size();
  while (p < end) {
    std::uint64_t time_ns = 0;
    for (int i = 0; i < 8; ++i) time_ns |= static_cast<std::uint64_t>(p[i]) << (8 * i);
    const std::size_t size = p[8] | (std::size_t{p[9]} << 8);
    record(time_ns, std::span<const std::uint8_t>(p + 10, size));
    p += 10 + size + 4;
  }
}

}  // namespace glovebake
