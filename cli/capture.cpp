#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "bake/live_preview.h"
#include "capture/capture_take.h"
#include "capture/replay_hid_log.h"
#include "capture/serial_port.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "core/errors.h"
#include "importers/read_model.h"

namespace glovebake::cli {
namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};  // lock-free, so the signal handler may set it
static_assert(std::atomic<bool>::is_always_lock_free);

void on_stop_signal(int) { g_stop = true; }

// Ctrl-C and SIGTERM end the take cleanly; SA_RESETHAND lets a second Ctrl-C kill at once
// (the files are already on disk up to the last flush).
class StopSignals {
 public:
  StopSignals() {
    g_stop = false;
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

std::vector<fs::path> profile_dirs() {
  std::vector<fs::path> dirs;
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (!error)
    dirs.push_back(exe.parent_path().parent_path() /
                   "share/glovebake/profiles");  // relocated install
  dirs.emplace_back(GLOVEBAKE_INSTALLED_PROFILES_DIR);
  dirs.emplace_back(GLOVEBAKE_SOURCE_PROFILES_DIR);
  std::vector<fs::path> unique;
  for (auto& d : dirs) {
    d = d.lexically_normal();
    if (std::find(unique.begin(), unique.end(), d) == unique.end()) unique.push_back(d);
  }
  return unique;
}

GloveProfile load_profile(const std::string& name_or_path) {
  const auto dirs = profile_dirs();
  return read_glove_profile(find_glove_profile(name_or_path, dirs));
}

std::string short_number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

std::string counts_line(const GloveProfile& profile, const TakeStats& stats) {
  const DecodeStats& d = stats.decode;
  std::string line;
  if (profile.serial) {
    const FramingStats& f = stats.framing;
    line = std::to_string(f.packets) + " packets: " + std::to_string(d.decoded) + " decoded, " +
           std::to_string(f.bad_checksum) + " with a bad check byte, " +
           std::to_string(f.bad_framing) + " torn or misframed, " +
           std::to_string(f.other_packets) + " of another kind, " + std::to_string(d.malformed) +
           " malformed (too short), " + std::to_string(f.skipped_bytes) + " bytes outside packets";
  } else {
    line = std::to_string(stats.reports) + " reports: " + std::to_string(d.decoded) + " decoded, " +
           std::to_string(d.malformed) + " malformed (too short), " +
           std::to_string(d.other_reports) + " with another report id";
  }
  if (profile.sequence) {
    line += ", " + std::to_string(d.dropped) + " dropped, " + std::to_string(d.out_of_sequence) +
            " out of sequence";
  }
  return line;
}

std::vector<std::string> range_lines(const GloveProfile& profile, const TakeStats& stats,
                                     int per_line) {
  std::vector<std::string> lines;
  std::string line;
  for (std::size_t c = 0; c < profile.channels.size(); ++c) {
    const ChannelRange& r = stats.ranges[c];
    char cell[96];
    std::snprintf(cell, sizeof cell, "  %-18s %9s .. %-9s", profile.channels[c].name.c_str(),
                  std::isnan(r.min) ? "-" : short_number(r.min).c_str(),
                  std::isnan(r.max) ? "-" : short_number(r.max).c_str());
    line += cell;
    if ((c + 1) % per_line == 0 || c + 1 == profile.channels.size()) {
      line.erase(line.find_last_not_of(' ') + 1);
      lines.push_back(line);
      line.clear();
    }
  }
  return lines;
}

// Live status on stderr: a block redrawn in place on a terminal, a plain line every 5 s else.
class ProgressDisplay {
 public:
  ProgressDisplay(const GloveProfile& profile, std::string take)
      : profile_(profile), take_(std::move(take)) {
    tty_ = ::isatty(STDERR_FILENO) == 1;
  }

  void operator()(const CaptureProgress& p) {
    const DecodeStats& d = p.stats->decode;
    const FramingStats& f = p.stats->framing;
    char head[256];
    if (profile_.serial) {
      std::snprintf(head, sizeof head,
                    "%s %7.1f s  %7.1f packets/s  %zu packets  bad check %zu  torn %zu  other %zu",
                    take_.c_str(), p.elapsed_s, p.rate_hz, p.stats->reports, f.bad_checksum,
                    f.bad_framing, f.other_packets);
    } else {
      std::snprintf(head, sizeof head,
                    "%s %7.1f s  %7.1f reports/s  %zu reports  dropped %zu  out of sequence %zu  "
                    "malformed %zu",
                    take_.c_str(), p.elapsed_s, p.rate_hz, p.stats->reports, d.dropped,
                    d.out_of_sequence, d.malformed);
    }
    if (!tty_) {
      if (p.elapsed_s >= next_plain_s_) {
        std::cerr << "capture: " << head << "\n";
        next_plain_s_ = p.elapsed_s + 5.0;
      }
      return;
    }
    std::vector<std::string> lines = {head};
    for (auto& l : range_lines(profile_, *p.stats, 3)) lines.push_back(std::move(l));
    std::string out;
    if (drawn_) out += "\033[" + std::to_string(drawn_) + "A";
    for (const auto& l : lines) out += "\r\033[K" + l + "\n";
    drawn_ = static_cast<int>(lines.size());
    std::cerr << out << std::flush;
  }

 private:
  const GloveProfile& profile_;
  std::string take_;
  bool tty_ = false;
  int drawn_ = 0;
  double next_plain_s_ = 0.0;
};

void require_csv(const std::string& out) {
  if (fs::path(out).filename().string().size() <= 4 || !out.ends_with(".csv")) {
    throw UsageError("-o expects a take name ending in .csv, not '" + out + "'");
  }
}

void print_summary(std::ostream& out, const GloveProfile& profile, const TakeStats& stats) {
  out << "  " << counts_line(profile, stats) << "\n";
  for (const auto& l : range_lines(profile, stats, 3)) out << l << "\n";
}

void print_hold_snippet(const fs::path& csv, const std::optional<std::string>& examples,
                        const std::optional<std::string>& name) {
  const fs::path base =
      examples ? fs::absolute(fs::path(*examples)).parent_path() : fs::current_path();
  const fs::path relative =
      fs::absolute(csv).lexically_normal().lexically_relative(base.lexically_normal());
  std::string stem = csv.filename().string();
  stem = stem.substr(0, stem.size() - 4);
  if (stem.ends_with(".glove")) stem.resize(stem.size() - 6);
  nlohmann::ordered_json entry;
  entry["name"] = name.value_or(stem);
  entry["glove"] = relative.generic_string();
  entry["markers"] = "<static marker capture of the same grasp>.trc";
  std::cout << "add to the \"examples\" array of "
            << (examples ? *examples : std::string("examples.json"))
            << (examples ? ""
                         : " (the path is relative to the current folder; pass --examples to make "
                           "it relative to the manifest)")
            << ":\n  " << entry.dump() << "\n";
}

int run_recover(const std::string& csv) {
  const RecoverResult r = recover_take(csv);
  std::cout << "recover " << csv << ": "
            << (r.csv_bytes_cut
                    ? "cut a torn last line (" + std::to_string(r.csv_bytes_cut) + " bytes)"
                    : "CSV complete");
  if (r.has_hidlog) {
    std::cout << "; log "
              << (r.hidlog_bytes_cut
                      ? "cut a torn last record (" + std::to_string(r.hidlog_bytes_cut) + " bytes)"
                      : "complete");
    std::cout << "\n  the log may hold the last moments the CSV misses: `glovebake capture "
                 "--replay` rebuilds the CSV from it";
  }
  std::cout << "\n";
  return 0;
}

DeviceSelector hid_selector(const GloveProfile& profile,
                            const std::optional<std::string>& device_arg,
                            const std::optional<std::string>& path_arg) {
  DeviceSelector selector;
  if (path_arg) {
    selector.path = *path_arg;
  } else if (device_arg) {
    auto ids = parse_vid_pid(*device_arg);
    if (!ids)
      throw UsageError("--device expects VENDOR:PRODUCT in hex, e.g. 16c0:0486, not '" +
                       *device_arg + "'");
    selector.vendor_id = ids->first;
    selector.product_id = ids->second;
    if (profile.device && profile.device->vendor_id == ids->first &&
        profile.device->product_id == ids->second) {
      selector.interface_number = profile.device->interface_number;
    }
  } else if (profile.device) {
    selector.vendor_id = profile.device->vendor_id;
    selector.product_id = profile.device->product_id;
    selector.interface_number = profile.device->interface_number;
  } else {
    throw UsageError("no device: give --device VID:PID or --path PATH (profile '" + profile.name +
                     "' names none)");
  }
  return selector;
}

// --live PORT --model MODEL [--live-bind ADDR]: the preview server, started before the take.
struct LiveRequest {
  std::optional<double> port;
  std::optional<std::string> model;
  std::optional<std::string> bind;
};

std::unique_ptr<LivePreview> start_live(const LiveRequest& live, const GloveProfile& profile,
                                        const std::string& title, const std::string& mode) {
  if (!live.port) {
    if (live.model || live.bind) throw UsageError("--model and --live-bind go with --live PORT");
    return nullptr;
  }
  if (!live.model)
    throw UsageError("--live needs --model MODEL.json (the calibrated hand to pose)");
  LivePreviewOptions options;
  options.server.port =
      whole_number_option(live.port, "--live", "port (0: any free one)", 0, 65535, 0);
  if (live.bind) options.server.bind_address = *live.bind;
  options.title = title;
  options.mode = mode;
  auto preview =
      std::make_unique<LivePreview>(read_model(*live.model), profile, std::move(options));
  std::cerr << "capture: live preview at " << preview->url() << " (open it in a browser)\n";
  if (live.bind && *live.bind != "127.0.0.1" && *live.bind != "localhost" && *live.bind != "::1") {
    std::cerr << "warning: the live preview listens on " << *live.bind
              << ": anyone who can reach this machine there can watch the hand (it serves the "
                 "page and the hand only, no files)\n";
  }
  return preview;
}

std::string take_title(const std::string& path) {
  std::string stem = fs::path(path).filename().string();
  for (const char* suffix : {".csv", ".glove", ".hidlog", ".serlog"}) {
    if (stem.size() > std::string_view(suffix).size() && stem.ends_with(suffix))
      stem.resize(stem.size() - std::string_view(suffix).size());
  }
  return stem;
}

void print_live_summary(std::ostream& out, const LivePreviewStats& s) {
  out << "  live preview: " << s.samples << " samples, " << s.posed << " shown (the newest each "
      << "time), " << s.server.sent << " frames sent to pages, " << s.server.skipped
      << " skipped by slow pages, " << s.dropped_records << " records dropped"
      << (s.server.refused_requests + s.server.refused_clients
              ? ", " + std::to_string(s.server.refused_requests + s.server.refused_clients) +
                    " requests refused"
              : "")
      << "\n";
}

// What run_live_replay needs to know of the rest of the command line.
struct ReplayArguments {
  bool capture_only = false;  // device, path, serial, hold, examples or name was given
  bool has_out = false;
  std::optional<std::string> duration;
};

// --replay LOG --live PORT: the log at its recorded pace to the preview, then the last pose
// stays up until Ctrl-C (or --duration, from the start).
int run_live_replay(const std::string& log_path, const std::string& profile_arg,
                    const LiveRequest& live, const ReplayArguments& check) {
  if (check.capture_only)
    throw UsageError("--replay decodes a log: --device, --path, --serial and --hold do not apply");
  if (check.has_out)
    throw UsageError(
        "--replay with --live plays the log to the preview; without --live it "
        "decodes it to -o");
  std::optional<double> duration_s;
  if (check.duration) duration_s = parse_seconds("--duration", *check.duration);
  const GloveProfile profile = load_profile(profile_arg);
  const HidLog log = read_hid_log(log_path);
  require_log_transport(log, log_path, profile);
  const auto preview = start_live(live, profile, take_title(log_path), "replay");
  const double log_s =
      log.records.empty() ? 0.0 : static_cast<double>(log.records.back().time_ns) / 1e9;
  std::cerr << "capture: replaying " << log_path << " (" << short_number(log_s) << " s, "
            << log.records.size() << " records) at its recorded pace; Ctrl-C to stop\n";
  StopSignals signals;
  const auto start = std::chrono::steady_clock::now();
  auto out_of_time = [&] {
    return duration_s &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >=
               *duration_s;
  };
  // --duration ends the replay too: a watcher raises the same flag Ctrl-C does.
  std::thread watcher([&] {
    while (!g_stop && !out_of_time()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    g_stop = true;
  });
  play_hid_log(
      log, [&](std::uint64_t t, std::span<const std::uint8_t> r) { preview->on_record(t, r); },
      &g_stop);
  if (!g_stop) {
    std::cerr << "capture: the log has ended; the preview shows its last pose until Ctrl-C\n";
  }
  watcher.join();
  std::cout << "replayed " << log_path << " to the live preview\n";
  print_live_summary(std::cout, preview->stats());
  return 0;
}

int run_capture(Args& args) {
  auto profile_arg = args.option("--profile");
  auto device_arg = args.option("--device");
  auto path_arg = args.option("--path");
  auto serial_arg = args.option("--serial");
  auto out = args.option("--output", "-o");
  auto duration_arg = args.option("--duration");
  auto hold_arg = args.option("--hold");
  auto examples_arg = args.option("--examples");
  auto name_arg = args.option("--name");
  auto replay_arg = args.option("--replay");
  auto recover_arg = args.option("--recover");
  LiveRequest live{args.number("--live"), args.option("--model"), args.option("--live-bind")};
  auto rest = args.positionals();
  args.finish();
  if (!rest.empty()) throw UsageError("unexpected argument '" + rest[0] + "'");

  if (recover_arg) {
    if (profile_arg || device_arg || path_arg || serial_arg || out || duration_arg || hold_arg ||
        replay_arg || examples_arg || name_arg || live.port || live.model || live.bind) {
      throw UsageError("--recover takes no other option");
    }
    return run_recover(*recover_arg);
  }
  if (!profile_arg)
    throw UsageError(
        "missing --profile (a profile file, or the name of a shipped one such as 'generic')");
  if (replay_arg && live.port) {
    const ReplayArguments rest_of_line{
        device_arg || path_arg || serial_arg || hold_arg || examples_arg || name_arg,
        out.has_value(), duration_arg};
    return run_live_replay(*replay_arg, *profile_arg, live, rest_of_line);
  }
  if (!out) throw UsageError("missing -o TAKE.csv");
  require_csv(*out);

  if (replay_arg) {
    if (device_arg || path_arg || serial_arg || duration_arg || hold_arg || examples_arg ||
        name_arg || live.model || live.bind) {
      throw UsageError(
          "--replay decodes a log: --device, --path, --serial, --duration and --hold do not "
          "apply");
    }
    const GloveProfile profile = load_profile(*profile_arg);
    const ReplayResult r = replay_hid_log(*replay_arg, profile, *out);
    std::cout << "replayed " << *replay_arg << " with profile '" << profile.name << "' into "
              << r.csv.string() << (r.csv != fs::path(*out) ? " (" + *out + " exists)" : "")
              << "\n";
    if (r.torn_tail_bytes)
      std::cout << "  ignored a torn last record (" << r.torn_tail_bytes << " bytes)\n";
    print_summary(std::cout, profile, r.stats);
    return 0;
  }

  if ((device_arg ? 1 : 0) + (path_arg ? 1 : 0) + (serial_arg ? 1 : 0) > 1)
    throw UsageError("give one of --device, --path and --serial");
  if (duration_arg && hold_arg) throw UsageError("give --duration or --hold, not both");
  if ((examples_arg || name_arg) && !hold_arg)
    throw UsageError("--examples and --name go with --hold");
  std::optional<double> duration_s;
  if (duration_arg) duration_s = parse_seconds("--duration", *duration_arg);
  if (hold_arg) duration_s = parse_seconds("--hold", *hold_arg);

  // Everything that can be wrong with the input is found before a file is created.
  const GloveProfile profile = load_profile(*profile_arg);
  if (profile.serial && !serial_arg) {
    throw UsageError("profile '" + profile.name +
                     "' is for a serial glove: give its port, e.g. --serial /dev/ttyUSB0");
  }
  if (serial_arg && !profile.serial) {
    throw UsageError("--serial needs a serial glove's profile (such as vmg30 or cyberglove-18); '" +
                     profile.name + "' is for a HID glove");
  }
  CaptureOptions options;
  options.csv_path = *out;
  options.duration_s = duration_s;
  options.stop = &g_stop;
  options.profile_name = profile.name;
  ProgressDisplay display(profile, *out);
  options.on_progress = [&display](const CaptureProgress& p) { display(p); };
  const std::string until =
      duration_s ? "for " + short_number(*duration_s) + " s" : std::string("until Ctrl-C");

  const auto preview = start_live(live, profile, take_title(*out), "capture");
  if (preview) {
    options.on_record = [&preview](std::uint64_t time_ns, std::span<const std::uint8_t> record) {
      preview->on_record(time_ns, record);
    };
  }

  std::unique_ptr<RecordSource> source;
  HidLogHeader log_header;
  if (serial_arg) {
    source = SerialPort::open(*serial_arg, *profile.serial);
    log_header.device.path = *serial_arg;
    log_header.line_settings = profile.serial->line_settings();
    std::cerr << "capture: " << *serial_arg << " at " << log_header.line_settings
              << " with profile '" << profile.name << "'; " << until << "\n";
  } else {
    auto device = open_hid_device(hid_selector(profile, device_arg, path_arg));
    log_header.device = device->info();
    std::cerr << "capture: " << format_vid_pid(device->info().vendor_id, device->info().product_id)
              << " " << device->info().path << " with profile '" << profile.name << "'; " << until
              << "\n";
    source = std::move(device);
  }
  CaptureResult result;
  {
    StopSignals signals;
    result = capture_take(*source, log_header, profile, options);
  }
  std::cout << "take " << result.paths.csv.string() << " (raw "
            << (profile.serial ? "bytes" : "reports") << ": " << result.paths.log.string() << "), "
            << short_number(result.elapsed_s) << " s"
            << (result.paths.csv != fs::path(*out)
                    ? "; " + *out + " exists, so this take got the next number"
                    : "")
            << "\n";
  print_summary(std::cout, profile, result.stats);
  if (preview) print_live_summary(std::cout, preview->stats());
  if (result.stats.decode.decoded == 0) {
    std::cout << "  warning: no " << (profile.serial ? "packet" : "report")
              << " was decoded: the CSV has no samples (wrong profile? replay the log with a "
                 "fixed one)\n";
  }
  if (result.end == CaptureEnd::kDisconnected) {
    throw InputError(log_header.device.path, "after " + short_number(result.elapsed_s) + " s",
                     "device disconnected (" + result.disconnect_error +
                         "); the take up to then is saved in " + result.paths.csv.string());
  }
  if (hold_arg) {
    if (result.end != CaptureEnd::kDuration) {
      std::cout << "  the hold was stopped before " << *hold_arg
                << ": record it again for a posture example\n";
    } else if (result.stats.decode.decoded == 0) {
      throw InputError(result.paths.csv.string(), "", "the hold has no decoded sample");
    } else {
      print_hold_snippet(result.paths.csv, examples_arg, name_arg);
    }
  }
  return 0;
}

}  // namespace

const Command kCaptureCommand = {
    "capture", "record a glove take from a HID or serial glove (or decode a raw log)",
    "usage: glovebake capture --profile P [--device VID:PID | --path PATH] -o TAKE.csv [--duration "
    "S]\n"
    "       glovebake capture --profile P --serial PORT -o TAKE.csv [--duration S]\n"
    "       glovebake capture --profile P [--device VID:PID | --path PATH | --serial PORT] --hold "
    "S\n"
    "                         -o NAME.glove.csv [--examples examples.json] [--name NAME]\n"
    "       glovebake capture --replay TAKE.hidlog|TAKE.serlog --profile P -o TAKE.csv\n"
    "       glovebake capture --replay TAKE.hidlog|TAKE.serlog --profile P --live PORT --model M\n"
    "       glovebake capture --recover TAKE.csv\n\n"
    "Records the glove's input reports (HID) or packets (serial) until Ctrl-C, SIGTERM,\n"
    "--duration or an unplug, into the take CSV (time in seconds from the start, one column per\n"
    "profile channel) and a raw log with their times: TAKE.hidlog (reports) or TAKE.serlog (the\n"
    "serial bytes as received; docs/formats.md). Both are written as the take goes, at least\n"
    "every 100 ms, so a crash loses at most the last moments. An existing take is never\n"
    "overwritten: the take becomes TAKE-2.csv, TAKE-3.csv, ... (printed).\n\n"
    "options:\n"
    "  -o, --output TAKE.csv  the take to write (the raw log beside it)\n"
    "  --profile   a device profile file, or the name of one in the profile folders (generic,\n"
    "              vmg30, cyberglove-18, ...)\n"
    "  --device    vendor:product id in hex as `glovebake devices` shows; default: the profile's\n"
    "  --path      the device path from `glovebake devices`, e.g. /dev/hidraw3\n"
    "  --serial    a serial glove's port, e.g. /dev/ttyUSB0 (speed and framing from the profile)\n"
    "  --duration  stop after this long (2, 2s, 500ms)\n"
    "  --hold      record a static hold of this length for a posture example, and print the\n"
    "              entry for the examples manifest\n"
    "  --examples  with --hold: the examples manifest the entry's paths are relative to\n"
    "  --name      with --hold: the example's name in the entry\n"
    "  --replay    decode a raw log with the profile instead of capturing; with --live, play it\n"
    "              to the live preview at its recorded pace instead (until Ctrl-C or --duration)\n"
    "  --live      serve a live preview on this port (0: any free one; the address is printed):\n"
    "              the viewer page, the hand posed from each sample as it arrives\n"
    "  --model     with --live: the calibrated model (calibrate's model.json) to pose\n"
    "  --live-bind with --live: the address to listen on (default 127.0.0.1, this machine only;\n"
    "              another one is reachable from the network: a warning says so)\n"
    "  --recover   cut a torn last line / record that a crash may have left in a take\n"
    "A device that disconnects ends the take (saved) with exit code 3. The live preview never\n"
    "holds the take up: a slow or closed page misses preview frames, never recorded ones.\n\n"
    "example: glovebake capture --profile generic --duration 10s -o takes/grasp.csv\n"
    "         glovebake capture --profile vmg30 --serial /dev/ttyUSB0 -o takes/grasp.csv\n"
    "         glovebake capture --profile generic --live 8080 --model model.json -o takes/a.csv\n",
    run_capture};

}  // namespace glovebake::cli
