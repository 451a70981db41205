#include "importers/read_model.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <memory>

#include "core/base64.h"
#include "importers/json_reader.h"
#include "posing/fit_coupled.h"
#include "posing/fit_kinematic.h"
#include "posing/select_completion.h"

namespace glovebake {
namespace {

using importers::json;
using importers::JsonReader;

// One packed array of an embedded mesh (write_model: base64 of little-endian float32 / uint32):
// exactly `count` values, or an error naming the member.
template <typename T>
std::vector<T> unpacked(const JsonReader& reader, const json& object, const std::string& pointer,
                        const char* key, std::size_t count) {
  static_assert(std::endian::native == std::endian::little);
  const std::string member = pointer + "/" + key;
  const auto bytes = base64_decode(reader.string(reader.member(object, pointer, key), member));
  if (!bytes) reader.fail(member, "not base64");
  if (bytes->size() != count * sizeof(T)) {
    reader.fail(member, std::to_string(bytes->size()) + " bytes, expected " +
                            std::to_string(count * sizeof(T)) + " (" + std::to_string(count) +
                            " values)");
  }
  std::vector<T> values(count);
  if (count > 0) std::memcpy(values.data(), bytes->data(), bytes->size());
  return values;
}

// "mesh_data" (calibrate --embed-meshes): the segment's mesh in mm, checked as a mesh file is.
std::shared_ptr<const TriangleMesh> read_embedded_mesh(const JsonReader& reader, const json& value,
                                                       const std::string& pointer,
                                                       std::uintmax_t file_size) {
  const json& object = reader.object(value, pointer);
  const auto count = [&](const char* key) {
    const double n = reader.number(reader.member(object, pointer, key), pointer + "/" + key);
    // Refused from the file's size before anything is allocated: base64 takes 4 bytes per 3.
    if (!(n >= 0 && n == std::floor(n) && n * 4.0 <= double(file_size)))
      reader.fail(pointer + "/" + key, "not a count this file can hold");
    return std::size_t(n);
  };
  const std::size_t vertices = count("vertices"), triangles = count("triangles");
  auto mesh = std::make_shared<TriangleMesh>();
  const std::vector<float> positions =
      unpacked<float>(reader, object, pointer, "positions_mm", 3 * vertices);
  for (std::size_t v = 0; v < vertices; ++v) {
    mesh->positions_mm.emplace_back(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
    if (!mesh->positions_mm.back().allFinite())
      reader.fail(pointer + "/positions_mm",
                  "vertex " + std::to_string(v) + ": non-finite position");
  }
  if (object.contains("normals")) {
    const std::vector<float> n = unpacked<float>(reader, object, pointer, "normals", 3 * vertices);
    for (std::size_t v = 0; v < vertices; ++v)
      mesh->normals.emplace_back(n[3 * v], n[3 * v + 1], n[3 * v + 2]);
  }
  if (object.contains("uvs")) {
    const std::vector<float> uv = unpacked<float>(reader, object, pointer, "uvs", 2 * vertices);
    for (std::size_t v = 0; v < vertices; ++v) mesh->uvs.emplace_back(uv[2 * v], uv[2 * v + 1]);
  }
  if (object.contains("colors")) {
    const std::vector<float> c = unpacked<float>(reader, object, pointer, "colors", 4 * vertices);
    for (std::size_t v = 0; v < vertices; ++v)
      mesh->colors.emplace_back(c[4 * v], c[4 * v + 1], c[4 * v + 2], c[4 * v + 3]);
  }
  const std::vector<std::uint32_t> indices =
      unpacked<std::uint32_t>(reader, object, pointer, "indices", 3 * triangles);
  for (std::size_t t = 0; t < triangles; ++t) {
    for (int c = 0; c < 3; ++c) {
      if (indices[3 * t + std::size_t(c)] >= vertices)
        reader.fail(pointer + "/indices", "triangle " + std::to_string(t) + ": vertex index " +
                                              std::to_string(indices[3 * t + std::size_t(c)]) +
                                              " is out of range (" + std::to_string(vertices) +
                                              " vertices)");
    }
    mesh->triangles.push_back({indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]});
  }
  return mesh;
}

// The candidate a "choice" object names, checked against the table it applies to.
CompletionCandidate read_choice(JsonReader& reader, const json& object, const std::string& pointer,
                                const SegmentExamples& table) {
  CompletionCandidate c;
  const std::string method =
      reader.string(reader.member(object, pointer, "method"), pointer + "/method");
  const auto parsed = parse_completion_method(method);
  if (!parsed || *parsed == CompletionMethod::automatic) {
    reader.fail(pointer + "/method", "not a segment's completion method: \"" + method + "\"");
  }
  c.method = *parsed;
  const auto variant = [&](std::size_t count) {
    const double v = reader.number(reader.member(object, pointer, "variant"), pointer + "/variant");
    if (!(v >= 0 && v < double(count) && v == std::floor(v)))
      reader.fail(pointer + "/variant", "no such variant");
    return int(v);
  };
  if (c.method == CompletionMethod::kinematic) c.variant = variant(kinematic_variants().size());
  if (c.method == CompletionMethod::coupled) {
    c.variant = variant(coupled_variants().size());
    const json& slots =
        reader.array(reader.member(object, pointer, "coupled_slots"), pointer + "/coupled_slots");
    if (slots.empty() || slots.size() > std::size_t(CoupledModel::kMaxInputs)) {
      reader.fail(pointer + "/coupled_slots", "expected 1 or 2 coupled sensors");
    }
    for (std::size_t j = 0; j < slots.size(); ++j) {
      const std::string sp = pointer + "/coupled_slots/" + std::to_string(j);
      const double v = reader.number(slots[j], sp);
      if (!(v >= 0 && v < double(table.coupled_sensors.size()) && v == std::floor(v))) {
        reader.fail(sp, "not an index into the table's coupled_sensors");
      }
      c.coupled_slots[j] = int(v);
    }
    if (c.coupled_slots[1] >= 0 && c.coupled_slots[1] == c.coupled_slots[0]) {
      reader.fail(pointer + "/coupled_slots", "a coupled sensor is listed twice");
    }
  }
  return c;
}

}  // namespace

HandModel read_model(const std::filesystem::path& path) {
  JsonReader reader(path);
  const json root = reader.parse();
  std::error_code size_error;
  const std::uintmax_t file_size = std::filesystem::file_size(path, size_error);
  reader.format(root, "glovebake-model/1");
  HandModel model;
  const std::string method = reader.string(reader.member(root, "", "method"), "/method");
  auto parsed = parse_completion_method(method);
  if (!parsed) reader.fail("/method", "unknown completion method \"" + method + "\"");
  model.method = *parsed;
  if (root.contains("extrapolation")) {  // absent in files from before it existed: extend
    const std::string text = reader.string(root["extrapolation"], "/extrapolation");
    auto extrapolation = parse_extrapolation(text);
    if (!extrapolation)
      reader.fail("/extrapolation", "unknown extrapolation \"" + text + "\" (extend, clamp)");
    model.extrapolation = *extrapolation;
  }

  // The rig, as calibrate stored it (already sorted parents first).
  const json& hand = reader.object(reader.member(root, "", "hand"), "/hand");
  HandRig& rig = model.rig;
  rig.name = reader.string(reader.member(hand, "/hand", "name"), "/hand/name");
  rig.mesh_units_to_mm =
      reader.number(reader.member(hand, "/hand", "mesh_units_to_mm"), "/hand/mesh_units_to_mm");
  const json& sensors = reader.array(reader.member(hand, "/hand", "sensors"), "/hand/sensors");
  for (std::size_t i = 0; i < sensors.size(); ++i)
    rig.sensors.push_back(reader.string(sensors[i], "/hand/sensors/" + std::to_string(i)));
  const json& reference =
      reader.object(reader.member(hand, "/hand", "reference_mm"), "/hand/reference_mm");
  const json& segments = reader.array(reader.member(hand, "/hand", "segments"), "/hand/segments");
  if (segments.empty()) reader.fail("/hand/segments", "no segments");
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const std::string pointer = "/hand/segments/" + std::to_string(i);
    const json& object = reader.object(segments[i], pointer);
    Segment segment;
    segment.name = reader.string(reader.member(object, pointer, "name"), pointer + "/name");
    const json& parent = reader.member(object, pointer, "parent");
    if (i == 0) {
      if (!parent.is_null()) reader.fail(pointer + "/parent", "the first segment must be the root");
    } else {
      const std::string parent_name = reader.string(parent, pointer + "/parent");
      segment.parent = rig.find_segment(parent_name);  // earlier segments only: parents first
      if (segment.parent < 0)
        reader.fail(pointer + "/parent",
                    "parent \"" + parent_name + "\" is not an earlier segment");
      const std::string sensor =
          reader.string(reader.member(object, pointer, "sensor"), pointer + "/sensor");
      segment.sensor = rig.find_sensor(sensor);
      if (segment.sensor < 0) reader.fail(pointer + "/sensor", "unknown sensor \"" + sensor + "\"");
    }
    if (object.contains("mesh_data")) {
      if (object.contains("mesh")) reader.fail(pointer, "both \"mesh\" and \"mesh_data\"");
      segment.embedded_mesh =
          read_embedded_mesh(reader, object["mesh_data"], pointer + "/mesh_data", file_size);
    } else if (object.contains("mesh")) {
      // Relative to the model file (an older model's absolute path stays as it is).
      segment.mesh_path = reader.file(object["mesh"], pointer + "/mesh").string();
      segment.mesh_path_absolute_in_file =
          std::filesystem::path(object["mesh"].get<std::string>()).is_absolute();
      std::error_code error;
      if (std::filesystem::is_directory(segment.mesh_path, error))
        reader.fail(pointer + "/mesh", "the mesh " + segment.mesh_path + " is a directory");
      if (!std::filesystem::is_regular_file(segment.mesh_path, error)) {
        reader.fail(pointer + "/mesh",
                    "no mesh file " + segment.mesh_path +
                        " (mesh paths are relative to the model file; moved the meshes?)");
      }
    }
    const json& markers =
        reader.array(reader.member(object, pointer, "markers"), pointer + "/markers");
    if (markers.size() < 3)
      reader.fail(pointer + "/markers", "a rigid segment needs at least 3 markers");
    for (std::size_t m = 0; m < markers.size(); ++m) {
      const std::string marker_pointer = pointer + "/markers/" + std::to_string(m);
      const std::string name = reader.string(markers[m], marker_pointer);
      if (rig.find_marker(name) >= 0)
        reader.fail(marker_pointer, "marker \"" + name + "\" is listed twice");
      auto it = reference.find(name);
      if (it == reference.end())
        reader.fail("/hand/reference_mm", "no position for marker \"" + name + "\"");
      const auto p = reader.numbers<3>(*it, "/hand/reference_mm/" + name);
      segment.markers.push_back(static_cast<int>(rig.marker_names.size()));
      rig.marker_names.push_back(name);
      rig.reference_mm.emplace_back(p[0], p[1], p[2]);
    }
    rig.segments.push_back(std::move(segment));
  }

  const json& tables = reader.array(reader.member(root, "", "tables"), "/tables");
  std::vector<CompletionCandidate> choices;  // per driven segment, when the file has them
  std::vector<double> loo_errors;
  if (tables.size() != rig.segments.size())
    reader.fail("/tables", "expected one table per segment");
  for (std::size_t n = 0; n < tables.size(); ++n) {
    const std::string pointer = "/tables/" + std::to_string(n);
    const json& object = reader.object(tables[n], pointer);
    SegmentExamples table;
    table.sensor = rig.segments[n].sensor;
    const auto origin =
        reader.numbers<3>(reader.member(object, pointer, "origin_mm"), pointer + "/origin_mm");
    table.origin_mm = {origin[0], origin[1], origin[2]};
    if (object.contains("coupled_sensors")) {  // absent in files from before coupled models
      const json& names = reader.array(object["coupled_sensors"], pointer + "/coupled_sensors");
      for (std::size_t c = 0; c < names.size(); ++c) {
        const std::string cp = pointer + "/coupled_sensors/" + std::to_string(c);
        const std::string name = reader.string(names[c], cp);
        const int sensor = rig.find_sensor(name);
        if (sensor < 0) reader.fail(cp, "unknown sensor \"" + name + "\"");
        if (std::find(table.coupled_sensors.begin(), table.coupled_sensors.end(), sensor) !=
            table.coupled_sensors.end()) {
          reader.fail(cp, "sensor \"" + name + "\" is listed twice");
        }
        if (n == 0 || sensor == table.sensor)
          reader.fail(cp, "a coupled sensor needs a driven segment and another sensor");
        table.coupled_sensors.push_back(sensor);
      }
    }
    const json& examples =
        reader.array(reader.member(object, pointer, "examples"), pointer + "/examples");
    if (n > 0 && examples.empty())
      reader.fail(pointer + "/examples", "no examples for a driven segment");
    for (std::size_t k = 0; k < examples.size(); ++k) {
      const std::string ep = pointer + "/examples/" + std::to_string(k);
      const json& e = reader.object(examples[k], ep);
      ExampleTransform t;
      t.name = reader.string(reader.member(e, ep, "name"), ep + "/name");
      const json& phi = reader.member(e, ep, "phi");
      if (n > 0) t.phi = reader.number(phi, ep + "/phi");
      const auto q = reader.numbers<4>(reader.member(e, ep, "q"), ep + "/q");
      t.motion.rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
      if (std::abs(t.motion.rotation.norm() - 1.0) > 1e-6)
        reader.fail(ep + "/q", "not a unit quaternion");
      const auto tm = reader.numbers<3>(reader.member(e, ep, "t_mm"), ep + "/t_mm");
      t.motion.translation_mm = {tm[0], tm[1], tm[2]};
      t.residual_mm = reader.number(reader.member(e, ep, "residual_mm"), ep + "/residual_mm");
      if (e.contains("weight")) {
        t.weight = reader.number(e["weight"], ep + "/weight");
        if (!(t.weight >= 0.0 && t.weight <= 1.0))
          reader.fail(ep + "/weight", "weight must be in 0..1");
      }
      if (!table.coupled_sensors.empty()) {
        const json& values = reader.array(reader.member(e, ep, "coupled_phi"), ep + "/coupled_phi");
        if (values.size() != table.coupled_sensors.size()) {
          reader.fail(ep + "/coupled_phi", "expected one value per coupled sensor");
        }
        for (std::size_t c = 0; c < values.size(); ++c) {
          const double v = reader.number(values[c], ep + "/coupled_phi/" + std::to_string(c));
          if (!std::isfinite(v))
            reader.fail(ep + "/coupled_phi/" + std::to_string(c), "not a finite number");
          t.coupled_phi.push_back(v);
        }
      }
      table.examples.push_back(std::move(t));
    }
    if (n > 0 && std::none_of(table.examples.begin(), table.examples.end(),
                              [](const ExampleTransform& t) { return t.weight > 0.0; })) {
      reader.fail(pointer + "/examples", "every example of a driven segment has weight 0");
    }
    if (n > 0 && selects_per_segment(model.method) && object.contains("choice")) {
      choices.push_back(read_choice(reader, reader.object(object["choice"], pointer + "/choice"),
                                    pointer + "/choice", table));
      const json& loo = reader.member(object["choice"], pointer + "/choice", "loo_error_mm");
      loo_errors.push_back(loo.is_null() ? NAN
                                         : reader.number(loo, pointer + "/choice/loo_error_mm"));
    }
    model.tables.push_back(std::move(table));
  }

  const json& ranges = reader.object(reader.member(root, "", "sensor_ranges"), "/sensor_ranges");
  model.sensor_ranges.resize(rig.sensors.size());
  for (std::size_t s = 0; s < rig.sensors.size(); ++s) {
    auto it = ranges.find(rig.sensors[s]);
    if (it == ranges.end() || !it->is_array() || it->size() != 2) continue;
    if ((*it)[0].is_number()) model.sensor_ranges[s].min = (*it)[0].get<double>();
    if ((*it)[1].is_number()) model.sensor_ranges[s].max = (*it)[1].get<double>();
  }
  if (root.contains("residuals")) {
    const json& residuals = reader.array(root["residuals"], "/residuals");
    for (std::size_t i = 0; i < residuals.size(); ++i) {
      const std::string rp = "/residuals/" + std::to_string(i);
      model.residuals.push_back(
          {reader.string(reader.member(residuals[i], rp, "name"), rp + "/name"),
           reader.number(reader.member(residuals[i], rp, "mean_mm"), rp + "/mean_mm"),
           reader.number(reader.member(residuals[i], rp, "max_mm"), rp + "/max_mm")});
    }
  }
  if (!choices.empty() && choices.size() == rig.segments.size() - 1) {
    CompletionModel& completion = model.completion;
    completion.method = model.method;
    completion.extrapolation = model.extrapolation;
    completion.sensor_count = rig.sensors.size();
    completion.segments.push_back(
        build_candidate_model(model.tables[0], -1, {model.method, -1}, model.extrapolation));
    for (std::size_t n = 1; n < rig.segments.size(); ++n) {
      SegmentModel m = build_candidate_model(model.tables[n], rig.segments[n].parent,
                                             choices[n - 1], model.extrapolation);
      m.loo_error_mm = loo_errors[n - 1];
      completion.segments.push_back(std::move(m));
    }
  } else {  // a paper method, or a file from before the choices were kept: select again
    model.completion = build_completion_model(rig, model.tables, model.method, model.extrapolation);
  }
  return model;
}

}  // namespace glovebake
