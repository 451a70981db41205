#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "animation/take_rate.h"
#include "bake/batch.h"
#include "bake/place_root.h"
#include "cli/bake_options.h"
#include "cli/commands.h"
#include "core/errors.h"
#include "core/file_name.h"
#include "core/input_file.h"
#include "importers/check_mesh.h"
#include "importers/read_glove_csv.h"
#include "importers/read_gltf_motion.h"
#include "importers/read_hand.h"
#include "importers/read_markers.h"
#include "importers/read_mesh.h"
#include "importers/read_model.h"
#include "importers/read_root.h"
#include "posing/select_completion.h"

namespace glovebake::cli {
namespace {

using nlohmann::ordered_json;

/// A marker CSV has `<M>_x,<M>_y,<M>_z` columns or a `# units:` line; anything else is a glove CSV.
bool is_marker_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("# units:", 0) == 0) return true;
    if (line.empty() || line[0] == '#') continue;
    return line.find("_x,") != std::string::npos && line.find("_y,") != std::string::npos;
  }
  return false;
}

ordered_json mesh_summary(const TriangleMesh& mesh) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(INFINITY), hi = -lo;
  for (const auto& p : mesh.positions_mm) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const MeshReport report = check_mesh(mesh);
  return {{"vertices", report.vertices},
          {"triangles", report.triangles},
          {"bounds_min_mm", {lo.x(), lo.y(), lo.z()}},
          {"bounds_max_mm", {hi.x(), hi.y(), hi.z()}},
          {"normals", !mesh.normals.empty()},
          {"uvs", !mesh.uvs.empty()},
          {"colors", !mesh.colors.empty()},
          {"closed", report.closed},
          {"outward", report.outward},
          {"self_intersecting", report.self_intersecting},
          {"degenerate_triangles", report.degenerate_triangles},
          {"volume_mm3", report.volume_mm3},
          {"area_mm2", report.area_mm2},
          {"findings", report.findings}};
}

ordered_json inspect_markers(const std::filesystem::path& path) {
  const MarkerData data = read_markers(path);
  for (const std::string& w : data.warnings) std::cerr << "glovebake: warning: " << w << "\n";
  ordered_json markers = ordered_json::array();
  std::size_t missing_total = 0;
  for (std::size_t m = 0; m < data.marker_count(); ++m) {
    std::size_t missing = 0, longest_gap = 0, gap = 0;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
    for (std::size_t f = 0; f < data.frame_count(); ++f) {
      const auto& p = data.at(f, m);
      if (is_missing(p)) {
        ++missing;
        longest_gap = std::max(longest_gap, ++gap);
        continue;
      }
      gap = 0;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    missing_total += missing;
    ordered_json entry = {{"label", data.labels[m]},
                          {"missing_frames", missing},
                          {"longest_gap_frames", longest_gap}};
    if (missing < data.frame_count()) {
      entry["min_mm"] = {lo.x(), lo.y(), lo.z()};
      entry["max_mm"] = {hi.x(), hi.y(), hi.z()};
    }
    markers.push_back(entry);
  }
  return {{"kind", "markers"},
          {"file", path.string()},
          {"frames", data.frame_count()},
          {"markers", data.marker_count()},
          {"rate_hz", data.rate_hz},
          {"first_frame", data.first_frame},
          {"duration_s", data.frame_count() ? data.times_s.back() - data.times_s.front() : 0.0},
          {"source_units", data.source_units},
          {"missing_samples", missing_total},
          {"per_marker", markers}};
}

ordered_json inspect_glove(const std::filesystem::path& path, const TakeReading& reading) {
  GloveCsvOptions options;
  options.columns = reading.columns;
  options.time_unit = reading.time_unit.value_or(TimeUnit::s);  // described, not refused
  GloveCsvForm form;
  const GloveTake take = read_glove_csv(path, options, &form);
  if (!reading.time_unit) {
    if (const auto unit = looks_like_time_unit(take.times_s)) {
      std::cerr << "glovebake: warning: " << path.string() << ":line " << form.header_line
                << ", column '" << form.time_column << "': the time steps look like "
                << time_unit_name(*unit) << ", not seconds; bake refuses the take without "
                << "--time-unit (give --time-unit " << time_unit_name(*unit) << " here too)\n";
    }
  }
  ordered_json sensors = ordered_json::array();
  for (std::size_t s = 0; s < take.sensor_count(); ++s) {
    auto column = take.channel(s);
    double lo = INFINITY, hi = -INFINITY;
    std::size_t dropouts = 0;
    for (double v : column) {
      if (std::isnan(v)) {
        ++dropouts;
        continue;
      }
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    ordered_json entry = {{"name", take.sensors[s]}, {"dropouts", dropouts}};
    if (dropouts < column.size()) entry["min"] = lo, entry["max"] = hi;
    sensors.push_back(entry);
  }
  std::size_t repeats = 0;
  for (std::size_t f = 1; f < take.frame_count(); ++f)
    repeats += take.times_s[f] == take.times_s[f - 1];
  const TakeRate rate = measure_rate(take.times_s);
  ordered_json renamed = ordered_json::object();
  for (const auto& [theirs, ours] : form.renamed) renamed[theirs] = ours;
  return {{"kind", "glove take"},
          {"file", path.string()},
          {"frames", take.frame_count()},
          {"sensors", take.sensor_count()},
          {"rate_hz", rate.rate_hz},
          {"median_rate_hz", rate.median_hz},
          {"rate_snapped", rate.snapped},
          {"step_jitter_ms", rate.jitter_ms},
          {"longest_step_ms", rate.max_step_ms},
          {"duration_s", take.times_s.back() - take.times_s.front()},
          {"repeated_timestamps", repeats},
          {"separator", separator_name(form.separator)},
          {"bom", form.bom},
          {"quoted_header", form.quoted},
          {"decimal_comma", form.decimal_comma},
          {"time_column", form.time_column},
          {"time_unit", time_unit_name(form.time_unit)},
          {"renamed_columns", renamed},
          {"per_sensor", sensors}};
}

ordered_json inspect_hand(const std::filesystem::path& path) {
  const HandRig rig = read_hand(path);
  ordered_json segments = ordered_json::array();
  for (const Segment& s : rig.segments) {
    ordered_json entry = {
        {"name", s.name},
        {"parent", s.parent < 0 ? ordered_json() : ordered_json(rig.segments[s.parent].name)},
        {"sensor", s.sensor < 0 ? ordered_json() : ordered_json(rig.sensors[s.sensor])},
        {"markers", s.markers.size()}};
    if (!s.mesh_path.empty()) {
      entry["mesh"] = s.mesh_path;
      entry["mesh_check"] = mesh_summary(read_mesh(s.mesh_path, rig.mesh_units_to_mm));
    }
    segments.push_back(entry);
  }
  return {{"kind", "hand rig"},
          {"file", path.string()},
          {"name", rig.name},
          {"sensors", rig.sensors},
          {"markers", rig.marker_names.size()},
          {"segments", segments}};
}

// A calibrated model: per segment its method (and variant), leave-one-out error, examples used
// and rejected, sensor range and mesh (file or embedded, checked).
ordered_json inspect_model(const std::filesystem::path& path) {
  const HandModel model = read_model(path);
  const HandRig& rig = model.rig;
  ordered_json segments = ordered_json::array();
  std::size_t rejected_pairs = 0;
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    const Segment& s = rig.segments[n];
    const SegmentModel& m = model.completion.segments[n];
    ordered_json entry = {
        {"name", s.name},
        {"parent", s.parent < 0 ? ordered_json() : ordered_json(rig.segments[s.parent].name)}};
    if (s.parent >= 0) {
      entry["sensor"] = rig.sensors[std::size_t(s.sensor)];
      const CompletionCandidate choice = candidate_of(m);
      entry["method"] = std::string(method_name(choice.method));
      if (choice.variant >= 0) entry["variant"] = choice.variant;
      if (const CoupledModel* coupled = m.coupled()) {
        ordered_json sensors = ordered_json::array();
        for (int j = 0; j < coupled->inputs; ++j)
          sensors.push_back(rig.sensors[std::size_t(coupled->sensor[std::size_t(j)])]);
        entry["coupled_sensors"] = sensors;
      }
      entry["loo_error_mm"] =
          std::isfinite(m.loo_error_mm) ? ordered_json(m.loo_error_mm) : ordered_json();
      ordered_json rejected = ordered_json::array();
      std::size_t used = 0;
      for (const ExampleTransform& e : model.tables[n].examples) {
        if (e.weight > 0.0) {
          ++used;
        } else {
          rejected.push_back(e.name);
        }
      }
      rejected_pairs += rejected.size();
      entry["examples_used"] = used;
      entry["rejected"] = rejected;
      const SensorRange& range = model.sensor_ranges[std::size_t(s.sensor)];
      entry["sensor_range"] = {range.min, range.max};
    }
    if (s.embedded_mesh) {
      entry["mesh"] = "embedded";
      entry["mesh_check"] = mesh_summary(*s.embedded_mesh);
    } else if (!s.mesh_path.empty()) {
      entry["mesh"] = s.mesh_path;
      entry["mesh_check"] = mesh_summary(read_mesh(s.mesh_path, rig.mesh_units_to_mm));
    }
    segments.push_back(entry);
  }
  ordered_json residuals = ordered_json::array();
  for (const ExampleResidual& r : model.residuals)
    residuals.push_back({{"name", r.name}, {"mean_mm", r.mean_mm}, {"max_mm", r.max_mm}});
  return {{"kind", "hand model"},
          {"file", path.string()},
          {"name", rig.name},
          {"method", std::string(method_name(model.method))},
          {"extrapolation", std::string(extrapolation_name(model.extrapolation))},
          {"examples", model.residuals.size()},
          {"rejected_pairs", rejected_pairs},
          {"segments", segments},
          {"residuals", residuals}};
}

// batch's report: how many takes in each state, the failed ones with their errors, totals.
ordered_json inspect_batch_report(const std::filesystem::path& path) {
  const BatchReport report = read_batch_report(path);
  ordered_json states = ordered_json::object(), failed = ordered_json::array();
  std::size_t frames = 0, keys = 0, warned = 0;
  std::uintmax_t bytes = 0;
  double seconds = 0.0;
  for (const BatchEntry& take : report.takes) {
    states[take.status] = states.value(take.status, 0) + 1;
    if (take.status == "failed") failed.push_back({{"take", take.take}, {"error", take.error}});
    frames += take.frames;
    keys += take.keys;
    bytes += take.bytes;
    seconds += take.seconds;
    warned += !take.warnings.empty();
  }
  return {{"kind", "batch report"},
          {"file", path.string()},
          {"model", report.model},
          {"takes", report.takes.size()},
          {"states", states},
          {"failed", failed},
          {"takes_with_warnings", warned},
          {"frames", frames},
          {"keys", keys},
          {"bytes", bytes},
          {"bake_seconds", seconds}};
}

ordered_json inspect_examples(const std::filesystem::path& path) {
  // The manifest names its hand; read that first (errors point at whichever file is wrong).
  std::filesystem::path hand_path;
  {
    std::ifstream in(path);
    auto root = nlohmann::json::parse(in, nullptr, false);
    if (root.is_object() && root.contains("hand") && root["hand"].is_string()) {
      hand_path = path.parent_path() / root["hand"].get<std::string>();
    }
  }
  if (hand_path.empty()) throw InputError(path.string(), "/hand", "missing \"hand\"");
  const HandRig rig = read_hand(hand_path);
  const ExampleSet set = read_examples(path, rig);
  ordered_json examples = ordered_json::array();
  for (const auto& e : set.examples) {
    std::size_t missing = 0;
    for (const auto& p : e.markers_mm) missing += is_missing(p);
    examples.push_back({{"name", e.name}, {"phi", e.phi}, {"missing_markers", missing}});
  }
  return {{"kind", "posture examples"},
          {"file", path.string()},
          {"hand", set.hand_path.string()},
          {"examples", examples}};
}

ordered_json inspect_mesh(const std::filesystem::path& path) {
  ordered_json j = {{"kind", "mesh"}, {"file", path.string()}, {"units", "as stored (assumed mm)"}};
  j.update(mesh_summary(read_mesh(path, 1.0)));
  return j;
}

// How inspect reads root files (world placement): --model gives the rig whose root markers a
// marker file is registered against; a rigid-body CSV needs none.
struct RootReading {
  std::optional<HandRig> rig;
  RootSettings settings;
};

ordered_json inspect_root(const std::filesystem::path& path, const RootReading& root) {
  std::vector<std::string> warnings;
  const bool body = is_rigid_body_csv(path);
  const RootTrack track = body ? read_rigid_body_csv(path, root.settings.units)
                               : read_root_track(*root.rig, path.string(), root.settings, warnings);
  for (const std::string& w : warnings) std::cerr << "glovebake: warning: " << w << "\n";
  const RootReport r = describe_root(track, !body);
  ordered_json j = {{"kind", r.kind},       {"file", path.string()}, {"frames", r.frames},
                    {"tracked", r.tracked}, {"rate_hz", r.rate_hz},  {"first_s", r.first_s},
                    {"last_s", r.last_s}};
  ordered_json gaps = ordered_json::array();
  for (const RootReport::Gap& g : r.gaps)
    gaps.push_back({{"first", g.first}, {"last", g.last}, {"t0_s", g.t0_s}, {"t1_s", g.t1_s}});
  j["gaps"] = gaps;
  if (!body) {
    j["residual_median_mm"] = r.residual_median_mm;
    j["residual_max_mm"] = r.residual_max_mm;
    j["bad_fit_frames"] = r.bad_fit_frames;
  }
  return j;
}

// A glTF file as a viewer reads it: nodes, meshes, cameras, and per animation its duration,
// channels and keys.
ordered_json inspect_gltf(const std::filesystem::path& path) {
  const GltfMotion motion = read_gltf_motion(path);
  std::size_t vertices = 0, triangles = 0;
  for (const GltfNodeInfo& node : motion.nodes) {
    vertices += node.vertex_count;
    triangles += node.triangle_count;
  }
  std::error_code error;
  std::uintmax_t bytes = std::filesystem::file_size(path, error);
  const auto bin = std::filesystem::path(path).replace_extension(".bin");
  if (lower_extension(path) == ".gltf" && std::filesystem::is_regular_file(bin, error))
    bytes += std::filesystem::file_size(bin, error);
  ordered_json j = {{"kind", "glTF"},
                    {"file", path.string()},
                    {"bytes", bytes},
                    {"nodes", motion.nodes.size()},
                    {"skins", motion.skins.size()},
                    {"vertices", vertices},
                    {"triangles", triangles},
                    {"extensions_required", motion.extensions_required}};
  ordered_json animations = ordered_json::array();
  for (const GltfAnimationSamples& a : motion.animations) {
    std::size_t keys = 0;
    for (const GltfChannel& c : a.channels) keys += c.times_s.size();
    animations.push_back({{"name", a.name},
                          {"duration_s", a.times_s.empty() ? 0.0 : a.times_s.back()},
                          {"key_times", a.times_s.size()},
                          {"channels", a.channels.size()},
                          {"keys", keys}});
  }
  j["animations"] = animations;
  return j;
}

ordered_json inspect(const std::filesystem::path& path, const TakeReading& reading,
                     const RootReading& root) {
  check_input_file(path);
  const std::string ext = lower_extension(path);
  if (ext == ".json") {
    const std::string format = json_format(path);
    if (format == "glovebake-hand/1") return inspect_hand(path);
    if (format == "glovebake-examples/1") return inspect_examples(path);
    if (format == "glovebake-model/1") return inspect_model(path);
    if (format == kBatchReportFormat) return inspect_batch_report(path);
    throw InputError(path.string(), "/format", "unknown format \"" + format + "\"");
  }
  if (is_rigid_body_csv(path)) return inspect_root(path, root);
  const bool markers = ext == ".trc" || ext == ".c3d" || (ext == ".csv" && is_marker_csv(path));
  if (markers) return root.rig ? inspect_root(path, root) : inspect_markers(path);
  if (ext == ".csv") return inspect_glove(path, reading);
  if (ext == ".ply" || ext == ".obj" || ext == ".stl" || ext == ".off") return inspect_mesh(path);
  if (ext == ".glb" || ext == ".gltf") return inspect_gltf(path);
  throw InputError(path.string(), "",
                   "unknown file type '" + ext +
                       "' (expected .json, .trc, .c3d, .csv, .ply, .obj, .stl, .off, .glb, .gltf)");
}

std::string number(double v) {
  std::ostringstream s;
  s << std::setprecision(6) << v;
  return s.str();
}

void print_text(const ordered_json& j, std::ostream& out) {
  const std::string kind = j["kind"];
  out << j["file"].get<std::string>() << ": " << kind << "\n";
  if (kind == "root markers" || kind == "rigid body") {
    out << "  " << j["frames"] << " frames at " << number(j["rate_hz"]) << " Hz, "
        << number(j["first_s"]) << " to " << number(j["last_s"]) << " s, tracked in "
        << j["tracked"] << ", " << j["gaps"].size() << (j["gaps"].size() == 1 ? " gap" : " gaps")
        << "\n";
    for (const auto& g : j["gaps"]) {
      out << "  gap: frames " << g["first"] << ".." << g["last"] << " (" << number(g["t0_s"])
          << " to " << number(g["t1_s"]) << " s between tracked poses)\n";
    }
    if (kind == "root markers") {
      out << "  registration residual median " << number(j["residual_median_mm"]) << " mm, max "
          << number(j["residual_max_mm"]) << " mm";
      if (!j["bad_fit_frames"].empty())
        out << "; " << j["bad_fit_frames"].size() << " frames fit badly (markers slid or swapped)";
      out << "\n";
    }
  } else if (kind == "markers") {
    out << "  " << j["markers"] << " markers, " << j["frames"] << " frames at "
        << number(j["rate_hz"]) << " Hz (" << number(j["duration_s"]) << " s), units "
        << j["source_units"].get<std::string>() << " (shown in mm), " << j["missing_samples"]
        << " missing samples\n";
    for (const auto& m : j["per_marker"]) {
      out << "  " << std::left << std::setw(24) << m["label"].get<std::string>();
      if (m.contains("min_mm")) {
        out << " x " << number(m["min_mm"][0]) << ".." << number(m["max_mm"][0]) << "  y "
            << number(m["min_mm"][1]) << ".." << number(m["max_mm"][1]) << "  z "
            << number(m["min_mm"][2]) << ".." << number(m["max_mm"][2]);
      }
      if (m["missing_frames"].get<std::size_t>()) {
        out << "  missing " << m["missing_frames"] << " (longest gap " << m["longest_gap_frames"]
            << ")";
      }
      out << "\n";
    }
  } else if (kind == "glove take") {
    out << "  " << j["sensors"] << " sensors, " << j["frames"] << " frames at "
        << number(j["rate_hz"]) << " Hz (" << number(j["duration_s"]) << " s), "
        << j["repeated_timestamps"] << " repeated timestamps\n";
    if (j["median_rate_hz"].get<double>() > 0)
      out << "  rate: median step " << number(1e3 / j["median_rate_hz"].get<double>())
          << " ms = " << number(j["median_rate_hz"]) << " Hz, "
          << (j["rate_snapped"].get<bool>() ? "snapped to " : "no common rate within 0.1 %: ")
          << number(j["rate_hz"]) << " Hz; step jitter "
          << number(std::round(j["step_jitter_ms"].get<double>() * 1e4) / 1e4)  // to 0.1 µs
          << " ms rms, longest step " << number(j["longest_step_ms"]) << " ms\n";
    out << "  form: " << j["separator"].get<std::string>() << " separated"
        << (j["bom"].get<bool>() ? ", UTF-8 byte order mark" : "")
        << (j["quoted_header"].get<bool>() ? ", quoted header" : "")
        << (j["decimal_comma"].get<bool>() ? ", decimal comma" : "") << ", time column '"
        << j["time_column"].get<std::string>() << "' in " << j["time_unit"].get<std::string>();
    const auto& renamed = j["renamed_columns"];
    if (!renamed.empty()) out << ", " << renamed.size() << " columns renamed (";
    std::size_t shown = 0;
    for (const auto& [theirs, ours] : renamed.items()) {
      if (shown == 3) {
        out << ", ...";
        break;
      }
      out << (shown++ ? ", '" : "'") << theirs << "' read as '" << ours.get<std::string>() << "'";
    }
    if (!renamed.empty()) out << ")";
    out << "\n";
    for (const auto& s : j["per_sensor"]) {
      out << "  " << std::left << std::setw(20) << s["name"].get<std::string>();
      if (s.contains("min")) out << " " << number(s["min"]) << ".." << number(s["max"]);
      if (s["dropouts"].get<std::size_t>()) out << "  dropouts " << s["dropouts"];
      out << "\n";
    }
  } else if (kind == "hand rig") {
    out << "  \"" << j["name"].get<std::string>() << "\": " << j["segments"].size() << " segments, "
        << j["markers"] << " markers, " << j["sensors"].size() << " sensors\n";
    for (const auto& s : j["segments"]) {
      out << "  " << std::left << std::setw(14) << s["name"].get<std::string>() << " parent "
          << std::setw(12) << (s["parent"].is_null() ? "-" : s["parent"].get<std::string>())
          << " sensor " << std::setw(18)
          << (s["sensor"].is_null() ? "-" : s["sensor"].get<std::string>());
      if (s.contains("mesh_check")) {
        const auto& m = s["mesh_check"];
        out << " mesh " << m["triangles"] << " triangles"
            << (m["closed"].get<bool>() ? ", closed" : ", OPEN");
        for (const auto& f : m["findings"]) out << "; " << f.get<std::string>();
      }
      out << "\n";
    }
  } else if (kind == "hand model") {
    out << "  \"" << j["name"].get<std::string>() << "\": method " << j["method"].get<std::string>()
        << ", extrapolation " << j["extrapolation"].get<std::string>() << ", " << j["examples"]
        << " examples, " << j["rejected_pairs"] << " (example, segment) pairs rejected\n";
    for (const auto& s : j["segments"]) {
      out << "  " << std::left << std::setw(14) << s["name"].get<std::string>();
      if (s.contains("method")) {
        std::string method = s["method"].get<std::string>();
        if (s.contains("variant")) method += " " + s["variant"].dump();
        out << " " << std::setw(12) << method << " loo "
            << (s["loo_error_mm"].is_null() ? std::string("-") : number(s["loo_error_mm"]) + " mm")
            << ", " << s["examples_used"] << " examples";
        if (!s["rejected"].empty()) {
          out << ", rejected";
          for (const auto& r : s["rejected"]) out << " " << r.get<std::string>();
        }
      } else {
        out << " root";
      }
      if (s.contains("mesh_check")) {
        const auto& m = s["mesh_check"];
        out << "; mesh " << (s["mesh"] == "embedded" ? "embedded, " : "") << m["triangles"]
            << " triangles" << (m["closed"].get<bool>() ? ", closed" : ", OPEN");
        for (const auto& f : m["findings"]) out << "; " << f.get<std::string>();
      }
      out << "\n";
    }
  } else if (kind == "batch report") {
    out << "  " << j["takes"] << " takes (";
    bool first = true;
    for (const auto& [state, count] : j["states"].items()) {
      out << (first ? "" : ", ") << count << " " << state;
      first = false;
    }
    out << "), " << j["frames"] << " frames, " << j["bytes"] << " bytes written, "
        << j["takes_with_warnings"] << " takes with warnings\n";
    for (const auto& f : j["failed"]) {
      out << "  failed: " << f["take"].get<std::string>() << ": " << f["error"].get<std::string>()
          << "\n";
    }
  } else if (kind == "posture examples") {
    out << "  " << j["examples"].size() << " examples for " << j["hand"].get<std::string>() << "\n";
    for (const auto& e : j["examples"]) {
      out << "  " << std::left << std::setw(24) << e["name"].get<std::string>();
      if (e["missing_markers"].get<std::size_t>())
        out << " missing markers " << e["missing_markers"];
      out << "\n";
    }
  } else if (kind == "glTF") {
    out << "  " << j["nodes"] << " nodes, " << j["skins"] << " skins, " << j["vertices"]
        << " vertices, " << j["triangles"] << " triangles, " << j["bytes"] << " bytes";
    for (const auto& e : j["extensions_required"]) out << ", requires " << e.get<std::string>();
    out << "\n";
    for (const auto& a : j["animations"]) {
      out << "  animation " << std::left << std::setw(20) << a["name"].get<std::string>() << " "
          << number(a["duration_s"]) << " s, " << a["key_times"] << " key times, " << a["channels"]
          << " channels, " << a["keys"] << " keys\n";
    }
  } else if (kind == "mesh") {
    out << "  " << j["vertices"] << " vertices, " << j["triangles"] << " triangles, bounds ["
        << number(j["bounds_min_mm"][0]) << ", " << number(j["bounds_min_mm"][1]) << ", "
        << number(j["bounds_min_mm"][2]) << "] .. [" << number(j["bounds_max_mm"][0]) << ", "
        << number(j["bounds_max_mm"][1]) << ", " << number(j["bounds_max_mm"][2]) << "]\n"
        << "  " << (j["closed"].get<bool>() ? "closed" : "open") << ", "
        << (j["outward"].get<bool>() ? "outward" : "not outward") << ", volume "
        << number(j["volume_mm3"]) << ", area " << number(j["area_mm2"]) << "\n";
    for (const auto& f : j["findings"]) out << "  finding: " << f.get<std::string>() << "\n";
  }
}

int run_inspect(Args& args) {
  const bool as_json = args.flag("--json");
  const TakeReading reading = read_take_reading(args);
  RootReading root;
  if (auto model = args.option("--model")) root.rig = read_model(*model).rig;
  root.settings.marker_labels = args.options("--root-markers");
  if (auto units = args.option("--root-units")) {
    if (millimetres_per(*units) == 0)
      throw UsageError("--root-units expects mm, cm or m, got '" + *units + "'");
    root.settings.units = *units;
  }
  auto files = args.positionals();
  args.finish();
  if (files.empty()) throw UsageError("expected at least one file");
  if (!root.settings.marker_labels.empty() && !root.rig)
    throw UsageError("--root-markers needs --model MODEL.json (the rig whose root they are)");
  ordered_json all = ordered_json::array();
  for (const auto& file : files) {
    ordered_json j = inspect(file, reading, root);
    if (as_json) {
      all.push_back(std::move(j));
    } else {
      print_text(j, std::cout);
    }
  }
  if (as_json) std::cout << (all.size() == 1 ? all[0] : all).dump(2) << "\n";
  return 0;
}

}  // namespace

const Command kInspectCommand = {
    "inspect", "summarise any file: rig, examples, model, markers, glove CSV, mesh, glTF, report",
    "usage: glovebake inspect FILE... [--json]\n\n"
    "Summarises each file by its kind: hand rig, examples, calibrated model (per segment its\n"
    "method, leave-one-out error, rejected examples and mesh check) or batch report (takes per\n"
    "state, the failed ones with their errors, totals) (.json), markers (.trc, .c3d, .csv\n"
    "with <M>_x columns), glove take (.csv with a time column), mesh (.ply, .obj, .stl, .off),\n"
    "a baked glTF (.glb, .gltf: nodes, meshes, animations with duration, channels and keys):\n"
    "counts, labels, rate, ranges (mm), units, gaps, dropouts and mesh checks. For a glove\n"
    "take also how it is written (separator, byte order mark, quoting, decimal comma, the time\n"
    "column) and its rate: the median step, the key rate it snaps to, the steps' jitter.\n"
    "\noptions:\n"
    "  --json   print one JSON object per file (an array for several files)\n"
    "  --columns FILE.json  how glove takes are read: the glove's column names → the rig's\n"
    "  --time-unit s|ms|us  the unit of a glove take's time column (default s)\n"
    "  --model MODEL.json  marker files are root files of this model (world placement): rate,\n"
    "                    span, gaps and the root markers' registration residual per frame\n"
    "  --root-markers A,B,C  with --model: the file's labels of the root segment's markers\n"
    "  --root-units mm|cm|m  a rigid-body CSV (time,x,y,z,qw,qx,qy,qz) without '# units:'\n\n"
    "example: glovebake inspect hand/hand.json hand/takes/fist_to_open.csv\n",
    run_inspect};

}  // namespace glovebake::cli
