#include "bake/collect_examples.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>

#include "core/file_name.h"
#include "importers/read_hand.h"
#include "importers/read_markers.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;

constexpr const char* kGloveSuffix = ".glove.csv";

std::string number(double v, int precision = 3) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

bool ends_with_lower(const std::string& name, const std::string& suffix) {
  if (name.size() < suffix.size()) return false;
  std::string tail = name.substr(name.size() - suffix.size());
  std::transform(tail.begin(), tail.end(), tail.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return tail == suffix;
}

struct GraspFiles {
  std::vector<fs::path> gloves;   // one expected
  std::vector<fs::path> markers;  // one expected
};

// The session's files by grasp name: <grasp>.glove.csv, <grasp>.trc|.c3d|.csv.
std::map<std::string, GraspFiles> grasp_files(const fs::path& dir) {
  std::error_code error;
  if (!fs::exists(dir, error)) throw InputError(dir.string(), "", "no such folder");
  if (!fs::is_directory(dir, error))
    throw InputError(dir.string(), "", "is not a folder (expected the session folder)");
  std::map<std::string, GraspFiles> grasps;
  fs::directory_iterator it(dir, error), end;
  if (error) throw InputError(dir.string(), "", "cannot list: " + error.message());
  for (; it != end; it.increment(error)) {
    if (error) throw InputError(dir.string(), "", "cannot list: " + error.message());
    if (!it->is_regular_file(error)) continue;
    const fs::path& path = it->path();
    const std::string file = path.filename().string();
    if (ends_with_lower(file, kGloveSuffix)) {
      grasps[file.substr(0, file.size() - std::string(kGloveSuffix).size())].gloves.push_back(path);
      continue;
    }
    const std::string ext = lower_extension(path);
    if (ext == ".trc" || ext == ".c3d" || ext == ".csv")
      grasps[path.stem().string()].markers.push_back(path);
  }
  for (auto& [name, files] : grasps) {
    std::sort(files.gloves.begin(), files.gloves.end());
    std::sort(files.markers.begin(), files.markers.end());
  }
  return grasps;
}

std::string listed(const std::vector<fs::path>& paths) {
  std::string text;
  for (const fs::path& p : paths) text += (text.empty() ? "" : ", ") + p.filename().string();
  return text;
}

// The longest run of rows with every marker present, for saying why no window fits.
std::pair<std::size_t, std::size_t> longest_complete_run(const MarkerData& data,
                                                         const std::vector<std::size_t>& markers,
                                                         std::size_t* length) {
  std::size_t best_first = 0, best_length = 0, run_first = 0, run = 0;
  for (std::size_t f = 0; f < data.frame_count(); ++f) {
    bool all = true;
    for (std::size_t m : markers) all = all && !is_missing(data.at(f, m));
    if (!all) {
      run = 0;
      continue;
    }
    if (run++ == 0) run_first = f;
    if (run > best_length) best_first = run_first, best_length = run;
  }
  *length = best_length;
  return {best_first, best_first + (best_length ? best_length - 1 : 0)};
}

struct Rig {
  std::vector<std::string> sensors;  // empty: every column
  std::vector<std::string> markers;  // empty: every label
  std::string source;                // the hand file, for messages
};

void choose_glove(const ExamplesRequest& request, const Rig& rig, GraspWindows& grasp) {
  GloveCsvOptions options;
  if (!request.columns.empty()) options.columns = read_column_map(request.columns);
  options.time_unit = request.time_unit;
  GloveTake take = read_glove_csv(grasp.glove, options);
  if (!rig.sensors.empty()) take = select_sensors(std::move(take), rig.sensors, grasp.glove);
  grasp.glove_rows = take.frame_count();
  const auto window = steadiest_glove_window(take, request.hold_s);
  if (!window) {
    const double duration = take.frame_count() ? take.times_s.back() - take.times_s.front() : 0.0;
    if (duration < request.hold_s - 1e-6) {
      throw InputError(grasp.glove.string(), "time",
                       "the hold is " + number(duration) + " s long (" +
                           std::to_string(take.frame_count()) + " rows), shorter than the " +
                           number(request.hold_s) + " s window (--hold)");
    }
    throw InputError(
        grasp.glove.string(), "time",
        "no " + number(request.hold_s) + " s window in which every sensor has a sample (dropouts)");
  }
  grasp.glove_window = *window;
  grasp.range_sensor = take.sensors[window->max_range_sensor];
}

void choose_markers(const ExamplesRequest& request, const Rig& rig, GraspWindows& grasp) {
  const MarkerData data = read_markers(grasp.markers);
  const std::string file = grasp.markers.string();
  grasp.marker_rows = data.frame_count();
  grasp.marker_rate_hz = data.rate_hz;
  std::vector<std::size_t> markers;
  if (rig.markers.empty()) {
    for (std::size_t m = 0; m < data.marker_count(); ++m) markers.push_back(m);
  } else {
    for (const std::string& name : rig.markers) {
      const int label = data.find(name);
      if (label < 0)
        throw InputError(file, "labels",
                         "no marker \"" + name + "\" (named by " + rig.source + ")");
      markers.push_back(std::size_t(label));
    }
  }
  if (markers.empty()) throw InputError(file, "labels", "no markers");
  for (std::size_t m : markers) {
    bool seen = false;
    for (std::size_t f = 0; f < data.frame_count() && !seen; ++f) seen = !is_missing(data.at(f, m));
    if (!seen)
      throw InputError(file, "marker \"" + data.labels[m] + "\"", "missing in every frame");
  }
  if (!(data.rate_hz > 0.0)) {
    throw InputError(file, "rate",
                     "the capture states no frame rate, so a window of " + number(request.hold_s) +
                         " s has no length in frames");
  }
  const std::size_t frames =
      std::max<std::size_t>(1, std::size_t(std::lround(request.hold_s * data.rate_hz)));
  const long first_number = data.first_frame;
  if (data.frame_count() < frames) {
    throw InputError(file,
                     "frames " + std::to_string(first_number) + ".." +
                         std::to_string(first_number + long(data.frame_count()) - 1),
                     std::to_string(data.frame_count()) + " frames at " + number(data.rate_hz) +
                         " Hz, shorter than the " + number(request.hold_s) + " s window (" +
                         std::to_string(frames) + " frames, --hold)");
  }
  const auto window = steadiest_marker_window(data, markers, frames);
  if (!window) {
    std::size_t length = 0;
    const auto run = longest_complete_run(data, markers, &length);
    throw InputError(file,
                     "frames " + std::to_string(first_number) + ".." +
                         std::to_string(first_number + long(data.frame_count()) - 1),
                     "no run of " + std::to_string(frames) + " frames (" + number(request.hold_s) +
                         " s) with every marker present; the longest " +
                         (length ? "is frames " + std::to_string(first_number + long(run.first)) +
                                       ".." + std::to_string(first_number + long(run.second)) +
                                       " (" + std::to_string(length) + " frames)"
                                 : "has no frame"));
  }
  const std::size_t smoothing =
      std::max<std::size_t>(1, std::size_t(std::lround(request.motion_smoothing_s * data.rate_hz)));
  grasp.first_frame = first_number + long(window->first);
  grasp.last_frame = first_number + long(window->last);
  grasp.motion = marker_motion(data, markers, window->first, window->last, smoothing);
  grasp.motion_marker = data.labels[grasp.motion.marker];
  grasp.motion_frame = first_number + long(grasp.motion.frame);
  if (grasp.motion.mm > request.max_motion_mm) {
    throw InputError(file, "frame " + std::to_string(grasp.motion_frame),
                     "marker \"" + grasp.motion_marker + "\" is " + number(grasp.motion.mm) +
                         " mm from its mean over the steadiest " + number(request.hold_s) +
                         " s (frames " + std::to_string(grasp.first_frame) + ".." +
                         std::to_string(grasp.last_frame) + "): the hand moved during the " +
                         "hold (more than --max-motion-mm " + number(request.max_motion_mm) +
                         "); record it again");
  }
}

}  // namespace

ExamplesResult collect_examples(const ExamplesRequest& request) {
  const std::map<std::string, GraspFiles> files = grasp_files(request.session_dir);
  Rig rig;
  if (!request.hand.empty()) {
    const HandRig hand = read_hand(request.hand);
    rig.sensors = hand.sensors;
    rig.markers = hand.marker_names;
    rig.source = request.hand.string();
  }

  ExamplesResult result;
  result.manifest.hand = request.hand.empty()
                             ? fs::absolute(request.output).parent_path() / "hand.json"
                             : request.hand;
  result.manifest.columns = request.columns;
  if (request.time_unit_given) result.manifest.time_unit = time_unit_name(request.time_unit);

  for (const auto& [name, found] : files) {
    const fs::path& some = found.gloves.empty() ? found.markers.front() : found.gloves.front();
    const std::string place = "grasp \"" + name + "\"";
    if (name.empty()) {
      result.problems.emplace_back(some.string(), "name", "no grasp name before the extension");
      continue;
    }
    if (found.gloves.size() > 1) {
      result.problems.emplace_back(some.string(), place,
                                   "two glove holds: " + listed(found.gloves) + "; keep one");
      continue;
    }
    if (found.markers.size() > 1) {
      result.problems.emplace_back(found.markers.front().string(), place,
                                   "two marker captures: " + listed(found.markers) + "; keep one");
      continue;
    }
    if (found.markers.empty()) {
      result.problems.emplace_back(some.string(), place,
                                   "glove hold without a marker capture: expected " + name +
                                       ".trc, " + name + ".c3d or " + name +
                                       ".csv beside it (the marker session of the same grasp)");
      continue;
    }
    if (found.gloves.empty()) {
      result.problems.emplace_back(some.string(), place,
                                   "marker capture without a glove hold: expected " + name +
                                       kGloveSuffix +
                                       " beside it (the glove session of the "
                                       "same grasp)");
      continue;
    }
    GraspWindows grasp;
    grasp.name = name;
    grasp.glove = found.gloves.front();
    grasp.markers = found.markers.front();
    try {
      choose_glove(request, rig, grasp);
      choose_markers(request, rig, grasp);
    } catch (const InputError& e) {
      result.problems.push_back(e);
      continue;
    }
    result.manifest.examples.push_back({name, grasp.glove, grasp.markers,
                                        std::pair(grasp.glove_window.t0_s, grasp.glove_window.t1_s),
                                        std::pair(grasp.first_frame, grasp.last_frame)});
    result.grasps.push_back(std::move(grasp));
  }
  if (files.empty()) {
    throw InputError(request.session_dir.string(), "",
                     "no grasps: expected <grasp>.glove.csv with <grasp>.trc, .c3d or .csv");
  }
  return result;
}

}  // namespace glovebake
