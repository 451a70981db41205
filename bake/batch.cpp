#include "bake/batch.h"

#include <glob.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "importers/json_reader.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

json to_json(const BatchEntry& e) {
  json j = {{"take", e.take}, {"output", e.output}, {"status", e.status}};
  if (!e.root.empty()) j["root"] = e.root;
  if (!e.error.empty()) j["error"] = e.error;
  if (e.status == "ok" || e.status == "up to date") {
    j["frames"] = e.frames;
    j["keys"] = e.keys;
    j["keys_full"] = e.keys_full;
    j["bytes"] = e.bytes;
    j["seconds"] = e.seconds;
    j["max_reduction_error_mm"] = e.max_reduction_error_mm;
    j["notes"] = e.notes;
    j["warnings"] = e.warnings;
    if (!e.frame_range.empty()) j["frame_range"] = e.frame_range;
  }
  return j;
}

void set_stats(const BakeResult& r, BatchEntry& e) {
  e.frames = r.frames;
  e.keys = r.keys;
  e.keys_full = r.keys_full;
  e.bytes = r.bytes;
  e.seconds = r.seconds;
  e.max_reduction_error_mm = r.max_reduction_error_mm;
  e.notes = r.notes;
  e.warnings = r.warnings;
}

// The previous report's entries by take path: what may be up to date (none when it was baked
// with another model or other settings). A report that cannot be read (read_batch_report's
// errors: not JSON, another format, a field of the wrong kind) is ignored, everything is baked
// again, with a warning naming the place.
std::map<std::string, BatchEntry> previous_entries(const fs::path& report,
                                                   const std::string& signature,
                                                   const std::string& model,
                                                   const BatchEvents& events) {
  std::map<std::string, BatchEntry> entries;
  std::error_code ec;
  if (!fs::exists(report, ec)) return entries;
  try {
    BatchReport before = read_batch_report(report);
    if (before.settings != signature || before.model != model) return entries;
    // A take listed more than once (a farm's render in frame ranges, one entry each) is not up
    // to date as a whole here: it is rendered again.
    std::set<std::string> repeated;
    for (BatchEntry& e : before.takes) {
      if (!entries.emplace(e.take, e).second) repeated.insert(e.take);
    }
    for (const std::string& take : repeated) entries.erase(take);
  } catch (const InputError& e) {
    if (events.warning) events.warning(std::string("ignoring ") + e.what() + "; baking every take");
    entries.clear();
  }
  return entries;
}

// The newest of the inputs an output must not be older than; false when one is missing.
bool newest_input(const BatchEntry& entry, const BatchRequest& request,
                  fs::file_time_type& newest) {
  std::vector<std::string> files = request.inputs;
  files.insert(files.end(), {entry.take, request.model_path});
  if (!entry.root.empty()) files.push_back(entry.root);
  newest = fs::file_time_type::min();
  for (const std::string& file : files) {
    std::error_code ec;
    const auto time = fs::last_write_time(file, ec);
    if (ec) return false;
    newest = std::max(newest, time);
  }
  return true;
}

// A render's output: every frame the previous entry lists (and its preview) is there and not
// older than the inputs.
bool frames_up_to_date(const BatchEntry& previous, const BatchEntry& entry,
                       const BatchRender& render, fs::file_time_type newest) {
  FrameRange range;
  try {
    range = parse_frame_range(previous.frame_range, "frame_range");
  } catch (const SettingsError&) {
    return false;
  }
  if (render.frames) {  // the frames asked for, their last as rendered (A + k·STEP ≤ B)
    FrameRange asked = *render.frames;
    asked.last = asked.first + (asked.last - asked.first) / asked.step * asked.step;
    if (frame_range_text(asked) != previous.frame_range) return false;
  }
  const std::string stem = fs::path(entry.take).stem().string();
  std::vector<std::string> extensions = {".exr"};
  if (render.preview) extensions.push_back(".png");
  std::error_code ec;
  for (long n = range.first; n <= range.last; n += range.step) {
    for (const std::string& extension : extensions) {
      const auto time =
          fs::last_write_time(fs::path(entry.output) / frame_file_name(stem, n, extension), ec);
      if (ec || time < newest) return false;
    }
  }
  return true;
}

// `recorded_root`: entry.root as the previous report would name it.
bool up_to_date(const BatchEntry* previous, const BatchEntry& entry, const BatchRequest& request,
                const std::string& recorded_root) {
  if (previous == nullptr || previous->status == "failed") return false;
  if (previous->root != recorded_root) return false;
  if (previous->frame_range.empty() != !request.render) return false;
  fs::file_time_type newest;
  if (!newest_input(entry, request, newest)) return false;
  if (request.render) return frames_up_to_date(*previous, entry, *request.render, newest);
  std::error_code ec;
  const auto out_time = fs::last_write_time(entry.output, ec);
  return !ec && out_time >= newest;
}

}  // namespace

std::string frame_range_text(const FrameRange& range) {
  return std::to_string(range.first) + ":" + std::to_string(range.last) + ":" +
         std::to_string(range.step);
}

std::string render_signature(const BatchRender& render) {
  std::string text = " --render";
  if (render.frames) text += " --frames " + frame_range_text(*render.frames);
  text += " --spp " + std::to_string(render.render.samples_per_pixel);
  if (render.preview) text += " --preview";
  return text;
}

std::string settings_signature(const BatchRequest& request) {
  if (!request.render) return request.signature;
  const std::string text = request.signature + render_signature(*request.render);
  return request.signature.empty() ? text.substr(1) : text;
}

void write_batch_report(const fs::path& path, const BatchReport& report) {
  json j = {{"format", kBatchReportFormat},
            {"model", report.model},
            {"settings", report.settings},
            {"program", kProgramVersion}};
  j["takes"] = json::array();
  for (const BatchEntry& e : report.takes) j["takes"].push_back(to_json(e));
  AtomicFile file(path);
  file.stream() << j.dump(1) << "\n";
  file.commit();
}

BatchReport read_batch_report(const fs::path& path) {
  const importers::JsonReader reader(path);
  const json root = reader.parse();
  reader.object(root, "");
  const std::string format = reader.string(reader.member(root, "", "format"), "/format");
  if (format != kBatchReportFormat)
    reader.fail("/format",
                "expected \"" + std::string(kBatchReportFormat) + "\", found \"" + format + "\"");
  // The settings signature is empty for a batch without options: a string, maybe empty.
  const auto text = [&](const json& object, const std::string& pointer, const char* key) {
    const json& value = reader.member(object, pointer, key);
    if (!value.is_string()) reader.fail(pointer + "/" + key, "expected a string");
    return value.get<std::string>();
  };
  BatchReport report;
  report.model = text(root, "", "model");
  report.settings = text(root, "", "settings");
  if (root.contains("program")) report.program = text(root, "", "program");
  const json& takes = reader.array(reader.member(root, "", "takes"), "/takes");
  for (std::size_t i = 0; i < takes.size(); ++i) {
    const std::string pointer = "/takes/" + std::to_string(i);
    const json& take = reader.object(takes[i], pointer);
    BatchEntry e;
    e.take = text(take, pointer, "take");
    e.output = text(take, pointer, "output");
    e.status = text(take, pointer, "status");
    if (take.contains("root")) e.root = text(take, pointer, "root");
    if (take.contains("error")) e.error = text(take, pointer, "error");
    const auto count = [&](const char* key) -> std::uintmax_t {
      if (!take.contains(key)) return 0;
      const double n = reader.number(take[key], pointer + "/" + key);
      if (!(n >= 0 && n == std::floor(n) && n < 1.8e19))
        reader.fail(pointer + "/" + key, "expected a whole number >= 0");
      return std::uintmax_t(n);
    };
    e.frames = count("frames");
    e.keys = count("keys");
    e.keys_full = count("keys_full");
    e.bytes = count("bytes");
    if (take.contains("seconds")) e.seconds = reader.number(take["seconds"], pointer + "/seconds");
    if (take.contains("max_reduction_error_mm")) {
      e.max_reduction_error_mm =
          reader.number(take["max_reduction_error_mm"], pointer + "/max_reduction_error_mm");
    }
    if (take.contains("frame_range")) e.frame_range = text(take, pointer, "frame_range");
    for (auto [key, list] : {std::pair{"notes", &e.notes}, std::pair{"warnings", &e.warnings}}) {
      if (!take.contains(key)) continue;
      const std::string list_pointer = pointer + "/" + key;
      const json& lines = reader.array(take[key], list_pointer);
      for (std::size_t k = 0; k < lines.size(); ++k) {
        if (!lines[k].is_string())
          reader.fail(list_pointer + "/" + std::to_string(k), "expected a string");
        list->push_back(lines[k].get<std::string>());
      }
    }
    report.takes.push_back(std::move(e));
  }
  return report;
}

std::string find_root_file(const fs::path& root_dir, const std::string& take) {
  const std::string stem = fs::path(take).stem().string();
  std::error_code ec;
  for (const char* ext : {".trc", ".c3d", ".csv"}) {
    const fs::path candidate = root_dir / (stem + ext);
    if (fs::is_regular_file(candidate, ec) && !fs::equivalent(candidate, take, ec))
      return candidate.string();
  }
  throw InputError(take, "root",
                   "no root file for it in " + root_dir.string() + " (looked for " + stem +
                       ".trc, " + stem + ".c3d, " + stem + ".csv)");
}

std::vector<std::string> find_takes(const std::string& where) {
  std::vector<std::string> takes;
  std::error_code ec;
  if (fs::is_regular_file(where, ec)) return {where};  // a file itself, even with [ or * in it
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

namespace {

// One take of a render batch into its folder (entry.output): render_take's frames, and its
// figures in the entry. `threads`: the render's share of the cores (the frames are the same on
// any number).
void render_one(const HandModel& model, std::span<const TriangleMesh> meshes,
                const BatchRequest& request, unsigned threads, BatchEntry& entry) {
  const auto start = std::chrono::steady_clock::now();
  const BatchRender& render = *request.render;
  RenderRequest one;
  one.take = entry.take;
  one.root = entry.root;
  one.output_dir = entry.output;
  one.settings = request.settings;
  one.settings.threads = threads;
  one.camera = render.camera;
  one.render = render.render;
  one.frames = render.frames;
  one.preview = render.preview;
  std::error_code ec;
  fs::create_directories(one.output_dir, ec);
  if (ec) throw OutputError(one.output_dir, "cannot create the take's folder: " + ec.message());
  const RenderResult result = render_take(model, meshes, one);
  entry.frames = result.files.size();
  entry.bytes = result.bytes;
  entry.notes = result.notes;
  entry.warnings = result.warnings;
  const std::vector<long>& frames = result.frames;
  const long step = render.frames ? render.frames->step : 1;
  entry.frame_range = frame_range_text({frames.front(), frames.back(), step});
  entry.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

fs::path report_path(const BatchRequest& request) {
  return request.report.empty() ? request.out_dir / "batch-report.json" : request.report;
}

}  // namespace

std::vector<BatchEntry> batch_entries(const BatchRequest& request) {
  const std::vector<std::string>& takes = request.takes;
  std::vector<BatchEntry> entries(takes.size());
  std::set<std::string> outputs;
  for (std::size_t i = 0; i < takes.size(); ++i) {
    entries[i].take = takes[i];
    if (!request.root_dir.empty()) {
      try {
        entries[i].root = find_root_file(request.root_dir, takes[i]);
      } catch (const InputError&) {
        // Reported when the take is baked (it fails, the others go on).
      }
    }
    const std::string stem = fs::path(takes[i]).stem().string();
    entries[i].output =
        (request.out_dir / (request.render ? stem : stem + request.extension)).string();
    if (!outputs.insert(entries[i].output).second) {
      throw InputError(
          takes[i], "name",
          "another take has the same name; both would be baked to " + entries[i].output);
    }
  }
  return entries;
}

std::vector<bool> up_to_date_takes(const BatchRequest& request, const BatchEvents& events,
                                   const std::function<std::string(const std::string&)>& recorded) {
  const auto as_recorded = [&](const std::string& text) {
    return recorded ? recorded(text) : text;
  };
  // The signature's tokens (options and values, each after a space) as the report records them.
  const std::string given = settings_signature(request);
  std::string signature;
  for (std::size_t start = 0;;) {
    const std::size_t end = given.find(' ', start);
    signature += as_recorded(given.substr(start, end - start));
    if (end == std::string::npos) break;
    signature += ' ';
    start = end + 1;
  }
  const std::vector<BatchEntry> entries = batch_entries(request);
  const auto previous = request.force ? std::map<std::string, BatchEntry>{}
                                      : previous_entries(report_path(request), signature,
                                                         as_recorded(request.model_path), events);
  std::vector<bool> done(entries.size());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const auto it = previous.find(as_recorded(entries[i].take));
    done[i] = up_to_date(it == previous.end() ? nullptr : &it->second, entries[i], request,
                         entries[i].root.empty() ? std::string() : as_recorded(entries[i].root));
  }
  return done;
}

BatchResult run_batch(const HandModel& model, std::span<const TriangleMesh> meshes,
                      const BatchRequest& request, const BatchEvents& events) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<std::string>& takes = request.takes;
  std::error_code ec;
  fs::create_directories(request.out_dir, ec);
  if (ec) throw OutputError(request.out_dir, "cannot create the output folder: " + ec.message());

  BatchResult result;
  std::vector<BatchEntry>& entries = result.entries;
  entries = batch_entries(request);
  result.report = report_path(request);
  if (result.report.has_parent_path()) {
    fs::create_directories(result.report.parent_path(), ec);
    if (ec) {
      throw OutputError(result.report.parent_path(),
                        "cannot create the report's folder: " + ec.message());
    }
  }
  const std::string signature = settings_signature(request);
  const auto previous =
      request.force ? std::map<std::string, BatchEntry>{}
                    : previous_entries(result.report, signature, request.model_path, events);

  // Work left, weighted by input size for the ETA.
  std::vector<std::size_t> todo;
  std::uintmax_t bytes_todo = 0;
  for (std::size_t i = 0; i < takes.size(); ++i) {
    const auto it = previous.find(takes[i]);
    const BatchEntry* before = it == previous.end() ? nullptr : &it->second;
    if (up_to_date(before, entries[i], request, entries[i].root)) {
      // The previous entry (same take and root) with its figures; the output as named now.
      const std::string output = entries[i].output;
      entries[i] = *before;
      entries[i].output = output;
      entries[i].status = "up to date";
    } else {
      todo.push_back(i);
      bytes_todo += fs::file_size(takes[i], ec);
    }
  }
  result.up_to_date = takes.size() - todo.size();

  std::mutex mutex;  // guards entries, the report file, the counters and the events
  std::size_t finished = 0, failed = 0;
  std::uintmax_t bytes_done = 0;
  const auto write_report = [&] {
    write_batch_report(result.report, {request.model_path, signature, entries, {}});
  };
  const unsigned workers = unsigned(
      std::min<std::size_t>(std::max(1u, request.jobs), std::max<std::size_t>(todo.size(), 1)));
  const unsigned render_threads = std::max(1u, std::thread::hardware_concurrency() / workers);
  if (events.started) events.started(entries, todo.size(), workers);
  write_report();

  std::atomic<std::size_t> next{0};
  const auto worker = [&] {
    for (std::size_t n = next++; n < todo.size(); n = next++) {
      BatchEntry entry = entries[todo[n]];
      try {
        if (!request.root_dir.empty() && entry.root.empty())
          entry.root = find_root_file(request.root_dir, entry.take);
        if (request.render) {
          render_one(model, meshes, request, render_threads, entry);
        } else {
          BakeRequest bake{{entry.take}, entry.output, request.settings, {}};
          if (!entry.root.empty()) bake.roots = {entry.root};
          set_stats(bake_takes(model, meshes, bake), entry);
        }
        entry.status = "ok";
      } catch (const std::exception& e) {  // InputError, OutputError, or a bug: the others go on
        entry.status = "failed";
        entry.error = e.what();
      }
      std::lock_guard lock(mutex);
      entries[todo[n]] = entry;
      ++finished;
      failed += entry.status == "failed";
      bytes_done += fs::file_size(entry.take, ec);
      try {
        write_report();
      } catch (const std::exception& e) {
        if (events.warning) events.warning(e.what());
      }
      if (events.finished) {
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const double eta = bytes_done > 0 && finished < todo.size()
                               ? elapsed * double(bytes_todo - bytes_done) / double(bytes_done)
                               : -1.0;
        events.finished(entry, finished, failed, todo.size(), eta);
      }
    }
  };
  std::vector<std::thread> threads;
  for (unsigned t = 1; t < workers; ++t) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  write_report();  // throws OutputError when the report cannot be written at all

  result.baked = finished - failed;
  result.failed = failed;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace glovebake
