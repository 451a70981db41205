#include "importers/read_hand.h"

#include <algorithm>
#include <fstream>
#include <set>

#include "core/errors.h"
#include "core/marker_spread.h"
#include "importers/json_reader.h"
#include "importers/read_glove_csv.h"
#include "importers/read_markers.h"

namespace glovebake {
namespace {

using importers::JsonReader;
using nlohmann::json;

void sort_parents_first(HandRig& rig, const std::vector<int>& file_index,
                        const JsonReader& reader) {
  std::vector<Segment> sorted;
  std::vector<int> new_index(rig.segments.size(), -1);
  std::vector<bool> placed(rig.segments.size(), false);
  while (sorted.size() < rig.segments.size()) {
    bool progress = false;
    for (std::size_t i = 0; i < rig.segments.size(); ++i) {
      const int parent = rig.segments[i].parent;
      if (placed[i] || (parent >= 0 && !placed[parent])) continue;
      new_index[i] = static_cast<int>(sorted.size());
      sorted.push_back(rig.segments[i]);
      placed[i] = true;
      progress = true;
    }
    if (!progress) {
      auto it = std::find(placed.begin(), placed.end(), false);
      const std::size_t i = static_cast<std::size_t>(it - placed.begin());
      reader.fail("/segments/" + std::to_string(file_index[i]) + "/parent",
                  "segment \"" + rig.segments[i].name + "\" is in a parent cycle");
    }
  }
  for (Segment& s : sorted) {
    if (s.parent >= 0) s.parent = new_index[s.parent];
  }
  rig.segments = std::move(sorted);
}

}  // namespace

std::string json_format(const std::filesystem::path& path) {
  JsonReader reader(path);
  const json root = reader.parse();
  return reader.string(reader.member(reader.object(root, ""), "", "format"), "/format");
}

HandRig read_hand(const std::filesystem::path& path) {
  JsonReader reader(path);
  const json root = reader.parse();
  reader.format(root, "glovebake-hand/1");
  reader.only_keys(root, "",
                   {"format", "name", "units", "sensors", "reference_markers", "segments"});

  HandRig rig;
  rig.name = reader.string(reader.member(root, "", "name"), "/name");
  const std::string units = reader.string(reader.member(root, "", "units"), "/units");
  if (units == "mm") {
    rig.mesh_units_to_mm = 1.0;
  } else if (units == "m") {
    rig.mesh_units_to_mm = 1000.0;
  } else {
    reader.fail("/units", "expected \"mm\" or \"m\", found \"" + units + "\"");
  }

  const json& sensors = reader.array(reader.member(root, "", "sensors"), "/sensors");
  if (sensors.empty()) reader.fail("/sensors", "no sensors");
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const std::string pointer = "/sensors/" + std::to_string(i);
    std::string name = reader.string(sensors[i], pointer);
    if (name == "time")
      reader.fail(pointer, "\"time\" is reserved for the glove CSV's time column");
    if (rig.find_sensor(name) >= 0) reader.fail(pointer, "sensor \"" + name + "\" appears twice");
    rig.sensors.push_back(std::move(name));
  }

  // First pass: names; second: parents, sensors, markers (parents may come later in the file).
  const json& segments = reader.array(reader.member(root, "", "segments"), "/segments");
  if (segments.empty()) reader.fail("/segments", "no segments");
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const std::string pointer = "/segments/" + std::to_string(i);
    reader.object(segments[i], pointer);
    reader.only_keys(segments[i], pointer, {"name", "parent", "mesh", "markers", "sensor"});
    Segment segment;
    segment.name = reader.string(reader.member(segments[i], pointer, "name"), pointer + "/name");
    if (rig.find_segment(segment.name) >= 0) {
      reader.fail(pointer + "/name", "segment \"" + segment.name + "\" appears twice");
    }
    rig.segments.push_back(std::move(segment));
  }

  int root_index = -1;
  std::vector<int> file_index(segments.size());
  for (std::size_t i = 0; i < segments.size(); ++i) {
    file_index[i] = static_cast<int>(i);
    const std::string pointer = "/segments/" + std::to_string(i);
    const json& object = segments[i];
    Segment& segment = rig.segments[i];

    const json& parent = reader.member(object, pointer, "parent");
    if (parent.is_null()) {
      if (root_index >= 0) {
        reader.fail(pointer + "/parent", "second root: \"" + rig.segments[root_index].name +
                                             "\" and \"" + segment.name +
                                             "\" both have parent null");
      }
      root_index = static_cast<int>(i);
      if (object.contains("sensor")) {
        reader.fail(pointer + "/sensor",
                    "the root segment is not driven by a sensor (its motion is given)");
      }
    } else {
      const std::string parent_name = reader.string(parent, pointer + "/parent");
      segment.parent = rig.find_segment(parent_name);
      if (segment.parent < 0)
        reader.fail(pointer + "/parent", "unknown parent \"" + parent_name + "\"");
      if (segment.parent == static_cast<int>(i))
        reader.fail(pointer + "/parent", "segment is its own parent");
      const std::string sensor =
          reader.string(reader.member(object, pointer, "sensor"), pointer + "/sensor");
      segment.sensor = rig.find_sensor(sensor);
      if (segment.sensor < 0)
        reader.fail(pointer + "/sensor", "unknown sensor \"" + sensor + "\" (not in /sensors)");
    }

    if (object.contains("mesh") && !object["mesh"].is_null()) {
      auto mesh = reader.file(object["mesh"], pointer + "/mesh");
      if (std::filesystem::is_directory(mesh)) {
        reader.fail(pointer + "/mesh", "mesh file " + mesh.string() + " is a directory");
      } else if (!std::filesystem::is_regular_file(mesh)) {
        reader.fail(pointer + "/mesh", "mesh file " + mesh.string() + " does not exist");
      }
      segment.mesh_path = mesh.string();
      segment.mesh_path_absolute_in_file =
          std::filesystem::path(object["mesh"].get<std::string>()).is_absolute();
    }

    const json& markers =
        reader.array(reader.member(object, pointer, "markers"), pointer + "/markers");
    if (markers.size() < 3) {
      reader.fail(pointer + "/markers", "a rigid segment needs at least 3 markers, found " +
                                            std::to_string(markers.size()));
    }
    for (std::size_t m = 0; m < markers.size(); ++m) {
      const std::string marker_pointer = pointer + "/markers/" + std::to_string(m);
      std::string name = reader.string(markers[m], marker_pointer);
      if (rig.find_marker(name) >= 0)
        reader.fail(marker_pointer, "marker \"" + name + "\" is listed twice");
      segment.markers.push_back(static_cast<int>(rig.marker_names.size()));
      rig.marker_names.push_back(std::move(name));
    }
  }
  if (root_index < 0)
    reader.fail("/segments", "no root segment (one segment needs \"parent\": null)");

  // Reference pose 0 markers.
  const auto reference_path =
      reader.file(reader.member(root, "", "reference_markers"), "/reference_markers");
  const MarkerData reference = read_markers(reference_path);
  const auto mean = mean_positions(reference);
  rig.reference_mm.resize(rig.marker_names.size());
  for (std::size_t m = 0; m < rig.marker_names.size(); ++m) {
    const int label = reference.find(rig.marker_names[m]);
    if (label < 0) {
      throw InputError(
          reference_path.string(), "labels",
          "no marker \"" + rig.marker_names[m] + "\" (named by " + path.string() + ")");
    }
    if (is_missing(mean[label])) {
      throw InputError(reference_path.string(), "marker \"" + rig.marker_names[m] + "\"",
                       "missing in every frame");
    }
    rig.reference_mm[m] = mean[label];
  }
  for (std::size_t i = 0; i < rig.segments.size(); ++i) {
    std::vector<Eigen::Vector3d> points;
    for (int m : rig.segments[i].markers) points.push_back(rig.reference_mm[m]);
    const double spread = marker_spread_mm(points);
    if (spread < kMinMarkerSpreadMm) {
      reader.fail("/segments/" + std::to_string(i) + "/markers",
                  "markers of \"" + rig.segments[i].name +
                      "\" are collinear or coincident in the reference pose (" +
                      reference_path.string() + "): spread " + std::to_string(spread) + " mm");
    }
  }

  sort_parents_first(rig, file_index, reader);
  return rig;
}

ExampleSet read_examples(const std::filesystem::path& path, const HandRig& hand) {
  JsonReader reader(path);
  const json root = reader.parse();
  reader.format(root, "glovebake-examples/1");
  reader.only_keys(root, "", {"format", "hand", "columns", "time_unit", "examples"});

  // How the holds are written, for every example: a column map and the time column's unit.
  GloveCsvOptions glove_options;
  if (root.contains("columns"))
    glove_options.columns = read_column_map(reader.file(root["columns"], "/columns"));
  if (root.contains("time_unit")) {
    const std::string unit = reader.string(root["time_unit"], "/time_unit");
    if (unit == "ms") {
      glove_options.time_unit = TimeUnit::ms;
    } else if (unit == "us") {
      glove_options.time_unit = TimeUnit::us;
    } else if (unit != "s") {
      reader.fail("/time_unit", "expected \"s\", \"ms\" or \"us\", found \"" + unit + "\"");
    }
  }

  ExampleSet set;
  set.hand_path = reader.file(reader.member(root, "", "hand"), "/hand");
  const json& examples = reader.array(reader.member(root, "", "examples"), "/examples");
  if (examples.empty()) reader.fail("/examples", "no examples");

  for (std::size_t i = 0; i < examples.size(); ++i) {
    const std::string pointer = "/examples/" + std::to_string(i);
    const json& object = reader.object(examples[i], pointer);
    reader.only_keys(object, pointer,
                     {"name", "glove", "markers", "glove_window", "marker_frames"});
    PostureExample example;
    example.name = reader.string(reader.member(object, pointer, "name"), pointer + "/name");
    for (const auto& other : set.examples) {
      if (other.name == example.name)
        reader.fail(pointer + "/name", "example \"" + example.name + "\" appears twice");
    }

    std::optional<std::pair<double, double>> window;
    if (object.contains("glove_window"))
      window = reader.interval(object["glove_window"], pointer + "/glove_window");
    const auto glove_path =
        reader.file(reader.member(object, pointer, "glove"), pointer + "/glove");
    const GloveTake glove = select_sensors(read_glove_csv(glove_path, glove_options), hand.sensors,
                                           glove_path.string());
    example.phi = hold_vector(glove, window, glove_path.string());

    const auto markers_path =
        reader.file(reader.member(object, pointer, "markers"), pointer + "/markers");
    MarkerData markers = read_markers(markers_path);
    example.markers_file = markers_path.string();
    if (object.contains("marker_frames")) {
      const auto frames = reader.interval(object["marker_frames"], pointer + "/marker_frames");
      const double first = markers.first_frame;
      const double last = first + double(markers.frame_count()) - 1;
      if (frames.first < first || frames.second > last ||
          frames.first != std::floor(frames.first) || frames.second != std::floor(frames.second)) {
        reader.fail(pointer + "/marker_frames",
                    "frames must be whole numbers within " + std::to_string(int(first)) + ".." +
                        std::to_string(int(last)) + " of " + markers_path.string());
      }
      const std::size_t f0 = std::size_t(frames.first - first),
                        f1 = std::size_t(frames.second - first);
      MarkerData window_data = markers;
      window_data.times_s.assign(markers.times_s.begin() + f0, markers.times_s.begin() + f1 + 1);
      window_data.positions_mm.assign(
          markers.positions_mm.begin() + f0 * markers.marker_count(),
          markers.positions_mm.begin() + (f1 + 1) * markers.marker_count());
      markers = std::move(window_data);
    }
    const auto mean = mean_positions(markers);
    example.markers_mm.resize(hand.marker_names.size());
    for (std::size_t m = 0; m < hand.marker_names.size(); ++m) {
      const int label = markers.find(hand.marker_names[m]);
      if (label < 0) {
        throw InputError(
            markers_path.string(), "labels",
            "no marker \"" + hand.marker_names[m] + "\" (example \"" + example.name + "\")");
      }
      example.markers_mm[m] = mean[label];  // NaN when never seen; posing needs 3 per segment
    }
    set.examples.push_back(std::move(example));
  }
  return set;
}

}  // namespace glovebake
