#include <glob.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "cli/bake_job.h"
#include "cli/commands.h"
#include "cli/status_line.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "importers/model_file.h"

namespace glovebake::cli {
namespace {

namespace fs = std::filesystem;
constexpr const char* kReportFormat = "glovebake-batch-report/1";

// The takes a directory (its *.csv, not recursive) or a glob pattern names, sorted.
std::vector<std::string> find_takes(const std::string& where) {
  std::vector<std::string> takes;
  std::error_code ec;
  if (fs::is_directory(where, ec)) {
    for (const fs::directory_entry& e : fs::directory_iterator(where)) {
      if (e.is_regular_file() && e.path().extension() == ".csv") takes.push_back(e.path().string());
    }
  } else {
    glob_t found{};
    if (::glob(where.c_str(), 0, nullptr, &found) == 0) {
      for (std::size_t i = 0; i < found.gl_pathc; ++i) takes.emplace_back(found.gl_pathv[i]);
    }
    ::globfree(&found);
  }
  std::sort(takes.begin(), takes.end());
  if (takes.empty())
    throw InputError(where, "takes", "names no take (a folder of .csv files or a glob pattern)");
  return takes;
}

struct Entry {
  std::string take;
  std::string output;
  std::string status = "pending";  // ok, up to date, failed
  std::string error;
  nlohmann::json stats = nlohmann::json::object();  // frames, keys, ... of the bake that made it
};

nlohmann::json to_json(const Entry& e) {
  nlohmann::json j = {{"take", e.take}, {"output", e.output}, {"status", e.status}};
  if (!e.error.empty()) j["error"] = e.error;
  for (const auto& [key, value] : e.stats.items()) j[key] = value;
  return j;
}

nlohmann::json stats_of(const BakeResult& r) {
  return {{"frames", r.frames},       {"keys", r.keys},
          {"keys_full", r.keys_full}, {"bytes", r.bytes},
          {"seconds", r.seconds},     {"max_reduction_error_mm", r.max_reduction_error_mm},
          {"notes", r.notes},         {"warnings", r.warnings}};
}

// The previous report's entries by take path: what may be up to date. A report that cannot be
// read is ignored (everything is baked again), with a warning.
std::map<std::string, nlohmann::json> previous_entries(const fs::path& report,
                                                       const std::string& signature,
                                                       const std::string& model) {
  std::map<std::string, nlohmann::json> entries;
  std::error_code ec;
  if (!fs::exists(report, ec)) return entries;
  try {
    std::ifstream in(report);
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.at("format") != kReportFormat || j.at("settings") != signature || j.at("model") != model)
      return entries;
    for (const nlohmann::json& e : j.at("takes")) entries[e.at("take").get<std::string>()] = e;
  } catch (const std::exception& e) {
    std::cerr << "glovebake batch: warning: ignoring " << report.string() << " (" << e.what()
              << "); baking every take\n";
    entries.clear();
  }
  return entries;
}

bool up_to_date(const nlohmann::json* previous, const std::string& take, const fs::path& output,
                const std::string& model) {
  if (previous == nullptr || previous->value("status", "") == "failed") return false;
  std::error_code ec;
  const auto out_time = fs::last_write_time(output, ec);
  if (ec) return false;
  const auto take_time = fs::last_write_time(take, ec);
  if (ec) return false;
  const auto model_time = fs::last_write_time(model, ec);
  if (ec) return false;
  return out_time >= take_time && out_time >= model_time;
}

std::string clock_text(double seconds) {
  const auto s = static_cast<long long>(std::max(0.0, seconds) + 0.5);
  std::ostringstream out;
  if (s >= 3600)
    out << s / 3600 << ":" << std::setw(2) << std::setfill('0') << (s / 60) % 60;
  else
    out << s / 60;
  out << ":" << std::setw(2) << std::setfill('0') << s % 60;
  return out.str();
}

int run_batch(Args& args) {
  const auto start = std::chrono::steady_clock::now();
  auto out_dir = args.option("--output", "-o");
  auto jobs_option = args.number("--jobs", "-j");
  auto format = args.option("--format");
  const bool force = args.flag("--force");
  const BakeSettings settings = read_bake_settings(args);
  auto files = args.positionals();
  args.finish();
  if (files.size() != 2) throw UsageError("expected MODEL.json TAKES_DIR_OR_GLOB");
  if (!out_dir) throw UsageError("missing -o OUT_DIR");
  const std::string ext = format ? "." + *format : ".glb";
  if (ext != ".glb" && ext != ".gltf") throw UsageError("--format expects glb or gltf");
  unsigned jobs = std::max(1u, std::thread::hardware_concurrency());
  if (jobs_option) {
    if (*jobs_option < 1 || *jobs_option != std::floor(*jobs_option))
      throw UsageError("-j expects a whole number >= 1");
    jobs = unsigned(*jobs_option);
  }

  const std::string& model_path = files[0];
  const HandModel model = model_for(read_model(model_path), settings);
  const std::vector<TriangleMesh> meshes = read_meshes(model.rig);
  const std::vector<std::string> takes = find_takes(files[1]);
  std::error_code ec;
  fs::create_directories(*out_dir, ec);
  if (ec) throw OutputError(*out_dir, "cannot create the output folder: " + ec.message());

  std::vector<Entry> entries(takes.size());
  std::set<std::string> outputs;
  for (std::size_t i = 0; i < takes.size(); ++i) {
    entries[i].take = takes[i];
    entries[i].output = (fs::path(*out_dir) / (fs::path(takes[i]).stem().string() + ext)).string();
    if (!outputs.insert(entries[i].output).second) {
      throw InputError(
          takes[i], "name",
          "another take has the same name; both would be baked to " + entries[i].output);
    }
  }
  const fs::path report_path = fs::path(*out_dir) / "batch-report.json";
  const auto previous = force ? std::map<std::string, nlohmann::json>{}
                              : previous_entries(report_path, settings.signature, model_path);

  // Work left, weighted by input size for the ETA.
  std::vector<std::size_t> todo;
  std::uintmax_t bytes_todo = 0;
  for (std::size_t i = 0; i < takes.size(); ++i) {
    const auto it = previous.find(takes[i]);
    const nlohmann::json* before = it == previous.end() ? nullptr : &it->second;
    if (up_to_date(before, takes[i], entries[i].output, model_path)) {
      entries[i].status = "up to date";
      for (const char* key : {"frames", "keys", "keys_full", "bytes", "seconds",
                              "max_reduction_error_mm", "notes", "warnings"}) {
        if (before->contains(key)) entries[i].stats[key] = (*before)[key];
      }
    } else {
      todo.push_back(i);
      bytes_todo += fs::file_size(takes[i], ec);
    }
  }

  std::mutex mutex;  // guards entries, the report file, the counters and the output streams
  std::size_t finished = 0, failed = 0;
  std::uintmax_t bytes_done = 0;
  StatusLine status;
  const auto write_report = [&] {
    nlohmann::json j = {
        {"format", kReportFormat}, {"model", model_path}, {"settings", settings.signature}};
    j["takes"] = nlohmann::json::array();
    for (const Entry& e : entries) j["takes"].push_back(to_json(e));
    AtomicFile file(report_path);
    file.stream() << j.dump(1) << "\n";
    file.commit();
  };
  const auto show_status = [&] {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::string line = "batch " + progress_bar(finished, todo.size()) + " takes";
    if (failed) line += ", " + std::to_string(failed) + " failed";
    if (bytes_done > 0 && finished < todo.size()) {
      line += ", ETA " + clock_text(elapsed * double(bytes_todo - bytes_done) / double(bytes_done));
    }
    status.show(line);
  };
  std::cout << "batch: " << takes.size() << " takes, " << todo.size() << " to bake, "
            << takes.size() - todo.size() << " up to date, "
            << std::min<std::size_t>(jobs, std::max<std::size_t>(todo.size(), 1))
            << (std::min<std::size_t>(jobs, std::max<std::size_t>(todo.size(), 1)) == 1
                    ? " worker\n"
                    : " workers\n");
  write_report();
  show_status();

  std::atomic<std::size_t> next{0};
  const auto worker = [&] {
    for (std::size_t n = next++; n < todo.size(); n = next++) {
      Entry result = entries[todo[n]];
      try {
        const BakeResult r = bake_takes(model, meshes, {result.take}, result.output, settings);
        result.status = "ok";
        result.stats = stats_of(r);
      } catch (const std::exception& e) {  // InputError, OutputError, or a bug: the others go on
        result.status = "failed";
        result.error = e.what();
      }
      std::lock_guard lock(mutex);
      entries[todo[n]] = result;
      ++finished;
      failed += result.status == "failed";
      bytes_done += fs::file_size(result.take, ec);
      status.clear();
      if (result.status == "ok") {
        std::cout << "batch: ok " << result.take << " -> " << result.output << " ("
                  << result.stats["frames"].get<std::size_t>() << " frames, "
                  << result.stats["keys"].get<std::size_t>() << " keys, "
                  << human_bytes(result.stats["bytes"].get<std::uintmax_t>()) << ", "
                  << result.stats["warnings"].size()
                  << (result.stats["warnings"].size() == 1 ? " warning)\n" : " warnings)\n");
      } else {
        std::cout << "batch: FAILED " << result.take << ": " << result.error << "\n";
      }
      std::cout.flush();
      try {
        write_report();
      } catch (const std::exception& e) {
        std::cerr << "glovebake batch: " << e.what() << "\n";
      }
      show_status();
    }
  };
  std::vector<std::thread> threads;
  for (unsigned t = 1; t < std::min<std::size_t>(jobs, todo.size()); ++t)
    threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  status.clear();
  write_report();  // throws OutputError when the report cannot be written at all

  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "batch: " << finished - failed << " baked, " << takes.size() - todo.size()
            << " up to date, " << failed << " failed in " << std::fixed << std::setprecision(1)
            << seconds << " s; report " << report_path.string() << "\n";
  return failed ? 3 : 0;
}

}  // namespace

const Command kBatchCommand = {
    "batch", "bake every take of a folder or glob, in parallel, resumably",
    std::string(
        "usage: glovebake batch MODEL.json TAKES_DIR_OR_GLOB -o OUT_DIR [-j N] [--format "
        "glb|gltf]\n"
        "                       [--force] [bake options]\n\n"
        "Bakes each take (a folder's *.csv, or the files a quoted glob matches) to "
        "OUT_DIR/<take>.glb\n"
        "with N workers (default: all cores). A take whose output is newer than the take and the\n"
        "model, baked with the same options (OUT_DIR/batch-report.json), is skipped: re-running "
        "after\n"
        "an interruption only bakes what is left (--force bakes everything). A take that fails is\n"
        "reported and the others go on; the exit code is 3 when any failed. The report lists per\n"
        "take: status, error, frames, keys, bytes, seconds, notes and warnings.\n\n"
        "bake options:\n") +
        kStreamOptionsUsage + kBakeOptionsUsage,
    run_batch};

}  // namespace glovebake::cli
