#include "capture/take_files.h"

#include <algorithm>
#include <cassert>
#include <fstream>

#include "capture/hid_log.h"
#include "core/errors.h"
#include "importers/text_cells.h"

namespace glovebake {
namespace {

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void truncate_to(const std::filesystem::path& path, std::uintmax_t size) {
  std::error_code error;
  std::filesystem::resize_file(path, size, error);
  if (error) throw OutputError(path.string(), "cannot truncate: " + error.message());
}

}  // namespace

const char* raw_log_extension(Transport transport) {
  return transport == Transport::kSerial ? ".serlog" : ".hidlog";
}

TakePaths take_paths(const std::filesystem::path& requested, int number, Transport transport) {
  const std::string name = requested.filename().string();
  assert(ends_with(name, ".csv") && number >= 1);
  const std::string suffix = ends_with(name, ".glove.csv") ? ".glove" : "";
  std::string base = name.substr(0, name.size() - 4 - suffix.size());
  if (number > 1) base += "-" + std::to_string(number);
  return {requested.parent_path() / (base + suffix + ".csv"),
          requested.parent_path() / (base + suffix + raw_log_extension(transport))};
}

void create_take_files(const std::filesystem::path& requested, bool with_log, TakeFiles& files,
                       Transport transport) {
  constexpr int kMaxNumber = 9999;
  for (int number = 1; number <= kMaxNumber; ++number) {
    const TakePaths paths = take_paths(requested, number, transport);
    std::error_code error;
    if (std::filesystem::exists(paths.csv, error) ||
        (with_log && std::filesystem::exists(paths.log, error))) {
      continue;
    }
    if (!files.csv.create_new(paths.csv)) continue;
    if (with_log && !files.log.create_new(paths.log)) {
      // Lost a race for the log name: give back the empty CSV just made, try the next number.
      files.csv.close();
      std::filesystem::remove(paths.csv, error);
      continue;
    }
    files.paths = paths;
    return;
  }
  throw OutputError(requested.string(),
                    "takes 1 to " + std::to_string(kMaxNumber) + " of this name all exist");
}

TakeEncoder::TakeEncoder(const GloveProfile& profile) : profile_(&profile), decoder_(profile) {}

std::string TakeEncoder::csv_header() const {
  std::string header = "time";
  for (const auto& channel : profile_->channels) header += "," + channel.name;
  return header + "\n";
}

std::size_t TakeEncoder::add(std::uint64_t time_ns, std::span<const std::uint8_t> record,
                             std::string& csv) {
  const std::string time = text::format_exact(static_cast<double>(time_ns) / 1e9);
  return decoder_.decode(record, [&](std::span<const double> values) {
    csv += time;
    for (const double v : values) {
      csv += ',';
      csv += text::format_exact(v);
    }
    csv += '\n';
  });
}

RecoverResult recover_take(const std::filesystem::path& csv) {
  RecoverResult result;
  {
    std::ifstream in(csv, std::ios::binary);
    if (!in) throw InputError(csv.string(), "", "cannot open take CSV");
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    if (!text.empty() && text.back() != '\n') {
      const auto last = text.rfind('\n');
      const std::size_t keep = last == std::string::npos ? 0 : last + 1;
      result.csv_bytes_cut = text.size() - keep;
    }
    if (result.csv_bytes_cut) truncate_to(csv, text.size() - result.csv_bytes_cut);
  }
  const std::string name = csv.filename().string();
  if (ends_with(name, ".csv")) {
    for (Transport transport : {Transport::kHid, Transport::kSerial}) {
      const auto path =
          csv.parent_path() / (name.substr(0, name.size() - 4) + raw_log_extension(transport));
      std::error_code error;
      if (!std::filesystem::exists(path, error)) continue;
      result.has_hidlog = true;
      const HidLog log = read_hid_log(path);
      result.hidlog_bytes_cut = log.torn_tail_bytes;
      if (log.torn_tail_bytes) truncate_to(path, log.valid_bytes);
      break;
    }
  }
  return result;
}

}  // namespace glovebake
