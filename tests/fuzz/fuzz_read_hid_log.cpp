// libFuzzer target for read_hid_log and the replay path behind it: a raw report log must read
// (records in time order, a torn tail at most) or throw InputError; what reads is decoded with
// profiles/generic.json into a take CSV (TakeEncoder, as replay_hid_log writes it) that
// read_glove_csv must read back, one row per decoded report.
//
// The records' CRC-32s are set by the target before the log is written: a mutation would almost
// never keep a checksum right, and the fuzzer could not get past the first record. (The damaged-
// record paths are covered by tests/capture/hid_log_test.cpp.)
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "capture/glove_profile.h"
#include "capture/hid_log.h"
#include "capture/take_files.h"
#include "core/errors.h"
#include "importers/read_glove_csv.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

std::uint64_t get(const std::uint8_t* p, int bytes) {
  std::uint64_t value = 0;
  for (int i = 0; i < bytes; ++i) value |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return value;
}

// Walks the records as read_hid_log does (hid_log.h's layout) and writes each one's CRC.
void set_checksums(std::vector<std::uint8_t>& log) {
  if (log.size() < 16) return;
  std::size_t at = 16 + get(log.data() + 12, 4);
  while (at < log.size() && log.size() - at >= glovebake::kHidLogRecordOverhead) {
    const std::size_t record = glovebake::kHidLogRecordOverhead + get(log.data() + at + 8, 2);
    if (record > log.size() - at) break;
    const std::uint32_t crc = glovebake::crc32({log.data() + at, record - 4});
    for (int i = 0; i < 4; ++i)
      log[at + record - 4 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
    at += record;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const glovebake::fuzz::Scratch scratch("read_hid_log");
  static const glovebake::GloveProfile profile =
      glovebake::read_glove_profile(GLOVEBAKE_PROFILES_DIR "/generic.json");
  std::vector<std::uint8_t> bytes(data, data + size);
  set_checksums(bytes);
  const auto path = scratch.write("take.hidlog", bytes.data(), bytes.size());
  glovebake::HidLog log;
  try {
    log = glovebake::read_hid_log(path);
  } catch (const glovebake::InputError& error) {
    glovebake::fuzz::refused(error);
    return 0;
  }
  GLOVEBAKE_FUZZ_CHECK(log.valid_bytes + log.torn_tail_bytes == size);
  for (std::size_t i = 1; i < log.records.size(); ++i)
    GLOVEBAKE_FUZZ_CHECK(log.records[i - 1].time_ns <= log.records[i].time_ns);

  glovebake::TakeEncoder encoder(profile);
  std::string csv = encoder.csv_header();
  std::size_t rows = 0;
  for (const auto& record : log.records) {
    rows += encoder.add(record.time_ns, record.bytes, csv);
  }
  if (rows == 0) return 0;
  const auto take_path = scratch.dir() / "take.csv";
  std::ofstream(take_path, std::ios::binary | std::ios::trunc) << csv;
  try {
    const glovebake::GloveTake take = glovebake::read_glove_csv(take_path);
    GLOVEBAKE_FUZZ_CHECK(take.frame_count() == rows);
    GLOVEBAKE_FUZZ_CHECK(take.sensors == profile.channel_names());
  } catch (const glovebake::InputError& e) {
    std::fprintf(stderr, "the replayed take does not read back: %s\n", e.what());
    std::abort();
  }
  return 0;
}
