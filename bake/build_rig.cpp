#include "bake/build_rig.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <sstream>

#include "core/atomic_file.h"
#include "core/file_name.h"
#include "core/hand_template.h"
#include "core/marker_spread.h"
#include "exporter/write_hand.h"
#include "importers/read_hand.h"
#include "importers/read_marker_map.h"
#include "importers/read_markers.h"
#include "importers/read_mesh.h"
#include "importers/read_sensor_map.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;

// Markers sit on the skin, lifted by their base and radius: further than this from every vertex
// of their segment's mesh, the mesh is not in the markers' frame or pose (or not in mm).
constexpr double kFarMarkerMm = 15.0;

constexpr const char* kMeshExtensions[] = {".ply", ".obj", ".stl", ".off"};

std::string number(double v, int precision = 3) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

// k of "<segment>_<k>", k >= 1; 0 when `label` is no marker of `segment`.
int marker_number(const std::string& label, std::string_view segment) {
  if (label.size() <= segment.size() + 1 || label.compare(0, segment.size(), segment) != 0 ||
      label[segment.size()] != '_')
    return 0;
  const char* first = label.data() + segment.size() + 1;
  const char* last = label.data() + label.size();
  int k = 0;
  const auto [end, error] = std::from_chars(first, last, k);
  if (error != std::errc() || end != last || k < 1 || *first == '0') return 0;
  return k;
}

std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& n : names) text += (text.empty() ? "" : ", ") + n;
  return text;
}

// The meshes folder's files by stem, for the segments' names.
std::map<std::string, std::vector<fs::path>> mesh_files(const fs::path& dir) {
  std::error_code error;
  if (!fs::exists(dir, error)) throw InputError(dir.string(), "", "no such folder");
  if (!fs::is_directory(dir, error))
    throw InputError(dir.string(), "", "is not a folder (expected the meshes folder)");
  std::map<std::string, std::vector<fs::path>> files;
  fs::directory_iterator it(dir, error), end;
  if (error) throw InputError(dir.string(), "", "cannot list: " + error.message());
  for (; it != end; it.increment(error)) {
    if (error) throw InputError(dir.string(), "", "cannot list: " + error.message());
    if (!it->is_regular_file(error)) continue;
    const std::string ext = lower_extension(it->path());
    if (std::find(std::begin(kMeshExtensions), std::end(kMeshExtensions), ext) !=
        std::end(kMeshExtensions))
      files[it->path().stem().string()].push_back(it->path());
  }
  for (auto& [stem, paths] : files) std::sort(paths.begin(), paths.end());
  return files;
}

double nearest_vertex_mm(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double best = INFINITY;
  for (const Eigen::Vector3f& v : mesh.positions_mm)
    best = std::min(best, (v.cast<double>() - p).squaredNorm());
  return std::sqrt(best);
}

Eigen::Vector3d centroid(const HandRig& rig, int segment) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int m : rig.segments[std::size_t(segment)].markers) c += rig.reference_mm[std::size_t(m)];
  return c / double(rig.segments[std::size_t(segment)].markers.size());
}

}  // namespace

int handedness(const HandRig& rig, const std::vector<TriangleMesh>& meshes_mm) {
  const int index = rig.find_segment("index_prox"), little = rig.find_segment("little_prox");
  const int middle = rig.find_segment("middle_prox"), palm = rig.find_segment("palm");
  const int forearm = rig.find_segment("forearm");
  if (index < 0 || little < 0 || middle < 0 || palm < 0 || forearm < 0) return 0;
  const TriangleMesh& palm_mesh = meshes_mm[std::size_t(palm)];
  if (palm_mesh.positions_mm.empty()) return 0;
  Eigen::Vector3d mesh_centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& v : palm_mesh.positions_mm) mesh_centre += v.cast<double>();
  mesh_centre /= double(palm_mesh.positions_mm.size());
  // Rig frame of the sample (samples/README.md): x toward the little finger, y toward the
  // fingertips, z dorsal is right-handed for a right hand; a left hand mirrors it.
  const Eigen::Vector3d ulnar = centroid(rig, little) - centroid(rig, index);
  const Eigen::Vector3d distal = centroid(rig, middle) - centroid(rig, forearm);
  const Eigen::Vector3d dorsal = centroid(rig, palm) - mesh_centre;  // markers on the back
  const Eigen::Vector3d normal = ulnar.cross(distal);
  const double side = normal.dot(dorsal);
  // Too flat to tell: the vectors nearly coplanar (under ~6 degrees from it).
  if (std::abs(side) < 0.1 * normal.norm() * dorsal.norm()) return 0;
  return side > 0 ? 1 : -1;
}

RigResult build_rig(const RigRequest& request) {
  const std::span<const TemplateSegment> segments = template_segments();
  const std::span<const std::string_view> sensors = template_sensors();
  RigResult result;
  HandRig& rig = result.rig;
  rig.name = !request.name.empty()             ? request.name
             : request.side == HandSide::right ? "right hand"
                                               : "left hand";
  rig.mesh_units_to_mm = request.mesh_units_to_mm;
  for (std::string_view s : sensors) rig.sensors.emplace_back(s);
  if (!request.sensor_map.empty()) {
    const SensorMap map = read_sensor_map(request.sensor_map, sensors);
    for (const auto& [ours, theirs] : map.renamed)  // by the template's names: a map may swap
      rig.sensors[std::size_t(std::find(sensors.begin(), sensors.end(), ours) - sensors.begin())] =
          theirs;
  }

  // The template's name of each capture label (the marker map's, else the label itself).
  std::vector<std::string_view> segment_names;
  for (const TemplateSegment& t : segments) segment_names.push_back(t.name);
  MarkerMap marker_map;
  if (!request.marker_map.empty()) marker_map = read_marker_map(request.marker_map, segment_names);
  const auto template_name = [&](const std::string& label) -> std::string {
    for (const auto& [ours, theirs] : marker_map.renamed)
      if (theirs == label) return ours;
    return label;
  };
  // A template marker as the capture should label it.
  const auto expected_label = [&](const std::string& name) -> std::string {
    for (const auto& [ours, theirs] : marker_map.renamed)
      if (ours == name) return theirs + " (" + name + ")";
    return name;
  };

  const MarkerData reference = read_markers(request.reference_markers);
  const std::vector<Eigen::Vector3d> mean = mean_positions(reference);
  const std::string capture = request.reference_markers.string();
  std::vector<bool> matched(reference.marker_count(), false);
  const auto files = request.meshes_dir.empty() ? std::map<std::string, std::vector<fs::path>>()
                                                : mesh_files(request.meshes_dir);
  std::vector<bool> mesh_used;
  std::vector<TriangleMesh> meshes(segments.size());

  for (std::size_t i = 0; i < segments.size(); ++i) {
    const TemplateSegment& t = segments[i];
    Segment segment;
    segment.name = std::string(t.name);
    segment.parent = t.parent.empty() ? -1 : rig.find_segment(t.parent);
    segment.sensor =
        t.sensor.empty()
            ? -1
            : int(std::find(sensors.begin(), sensors.end(), t.sensor) - sensors.begin());
    RigSegmentReport report;
    report.name = segment.name;

    // Markers: every <segment>_<k> of the capture, by k.
    std::vector<std::pair<int, std::size_t>> labels;
    for (std::size_t m = 0; m < reference.marker_count(); ++m) {
      if (const int k = marker_number(template_name(reference.labels[m]), t.name)) {
        labels.emplace_back(k, m);
        matched[m] = true;
      }
    }
    std::sort(labels.begin(), labels.end());
    std::vector<std::string> missing, never_seen;
    for (int k = 1; k <= kTemplateMarkersPerSegment; ++k) {
      if (std::none_of(labels.begin(), labels.end(), [&](const auto& l) { return l.first == k; }))
        missing.push_back(expected_label(segment.name + "_" + std::to_string(k)));
    }
    std::vector<Eigen::Vector3d> points;
    for (const auto& [k, m] : labels) {
      report.markers.push_back(reference.labels[m]);
      if (is_missing(mean[m])) {
        never_seen.push_back(reference.labels[m]);
        continue;
      }
      points.push_back(mean[m]);
    }
    if (labels.size() < std::size_t(kTemplateMarkersPerSegment)) {
      result.problems.emplace_back(
          capture, "labels",
          "segment \"" + segment.name + "\" has " +
              (labels.empty() ? std::string("no markers") : "only " + joined(report.markers)) +
              ": missing " + joined(missing) +
              (marker_map.renamed.empty()
                   ? " (3 markers per segment, labelled <segment>_1, _2, _3)"
                   : " (3 markers per segment, <segment>_1, _2, _3 or the labels " +
                         marker_map.source + " gives them)"));
    }
    for (const std::string& label : never_seen)
      result.problems.emplace_back(capture, "marker \"" + label + "\"", "missing in every frame");
    if (never_seen.empty() && points.size() >= 3 && marker_spread_mm(points) < kMinMarkerSpreadMm) {
      result.problems.emplace_back(
          capture, "segment \"" + segment.name + "\"",
          "markers " + joined(report.markers) + " are collinear or coincident (spread " +
              number(marker_spread_mm(points)) + " mm): the segment's rotation is undefined");
    }
    for (const auto& [k, m] : labels) {
      segment.markers.push_back(int(rig.marker_names.size()));
      rig.marker_names.push_back(reference.labels[m]);
      rig.reference_mm.push_back(mean[m]);
    }

    // The mesh: <segment>.ply|.obj|.stl|.off.
    const auto found = files.find(segment.name);
    const std::string expected = segment.name + ".ply, " + segment.name + ".obj, " + segment.name +
                                 ".stl or " + segment.name + ".off";
    if (request.meshes_dir.empty()) {
      // No meshes yet (glovebake segment makes them from a scan).
    } else if (found == files.end()) {
      result.problems.emplace_back(request.meshes_dir.string(), "segment \"" + segment.name + "\"",
                                   "no mesh: expected " + expected);
    } else if (found->second.size() > 1) {
      std::vector<std::string> names;
      for (const fs::path& p : found->second) names.push_back(p.filename().string());
      result.problems.emplace_back(request.meshes_dir.string(), "segment \"" + segment.name + "\"",
                                   "two meshes: " + joined(names) + "; keep one");
    } else {
      report.mesh = found->second.front();
      segment.mesh_path = report.mesh.string();
      try {
        meshes[i] = read_mesh(report.mesh, request.mesh_units_to_mm);
        report.mesh_check = check_mesh(meshes[i]);
        for (const std::string& f : report.mesh_check.findings)
          result.warnings.push_back(report.mesh.string() + ": " + f);
      } catch (const InputError& e) {
        result.problems.push_back(e);
      }
    }
    rig.segments.push_back(std::move(segment));
    result.segments.push_back(std::move(report));
  }

  // Markers against their meshes, and which hand it is.
  for (std::size_t i = 0; i < rig.segments.size(); ++i) {
    if (meshes[i].positions_mm.empty()) continue;
    RigSegmentReport& report = result.segments[i];
    for (int m : rig.segments[i].markers) {
      const Eigen::Vector3d& p = rig.reference_mm[std::size_t(m)];
      if (is_missing(p)) continue;
      const double d = nearest_vertex_mm(meshes[i], p);
      if (d > report.farthest_marker_mm) {
        report.farthest_marker_mm = d;
        report.farthest_marker = rig.marker_names[std::size_t(m)];
      }
    }
    if (report.farthest_marker_mm > kFarMarkerMm) {
      result.warnings.push_back(capture + ":marker \"" + report.farthest_marker +
                                "\": " + number(report.farthest_marker_mm) + " mm from " +
                                report.mesh.string() +
                                " (markers sit on the skin): is the scan in the reference pose, "
                                "in the markers' frame and in the meshes' unit?");
    }
  }
  if (result.problems.empty()) {
    const int side = handedness(rig, meshes);
    const int expected = request.side == HandSide::right ? 1 : -1;
    if (side == -expected) {
      const char* is = side > 0 ? "right" : "left";
      result.problems.emplace_back(
          capture, "markers",
          std::string("the markers on the meshes are a ") + is +
              " hand (the little finger's side, the fingers' direction and the back of the " +
              "hand), but the template is " + (expected > 0 ? "right" : "left") +
              ": give --template " + is + ", or check the labels of index and little");
    }
  }
  std::vector<std::string> unmatched;
  for (std::size_t m = 0; m < reference.marker_count(); ++m)
    if (!matched[m]) unmatched.push_back(reference.labels[m]);
  if (!unmatched.empty()) {
    result.warnings.push_back(capture +
                              ":labels: matching no segment (left out): " + joined(unmatched));
  }
  std::vector<std::string> stray;
  for (const auto& [stem, paths] : files)
    if (rig.find_segment(stem) < 0)
      for (const fs::path& p : paths) stray.push_back(p.filename().string());
  if (!stray.empty()) {
    result.warnings.push_back(request.meshes_dir.string() +
                              ": meshes matching no segment (left out): " + joined(stray));
  }
  return result;
}

void write_rig(const fs::path& path, const RigRequest& request, const RigResult& result) {
  AtomicFile file(path);
  file.stream() << hand_json(result.rig, request.reference_markers,
                             fs::absolute(path).lexically_normal().parent_path());
  file.stream().flush();
  if (!file.stream()) throw OutputError(file.temp_path().string(), "cannot write");
  try {
    read_hand(file.temp_path());  // what every command will read
  } catch (const InputError& e) {
    if (e.source() != file.temp_path().string()) throw;
    throw InputError(path.string(), e.place(), e.detail());
  }
  file.commit();
}

}  // namespace glovebake
