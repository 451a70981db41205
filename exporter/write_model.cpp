#include "exporter/write_model.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/base64.h"
#include "posing/select_completion.h"

namespace glovebake {
namespace {

using json = nlohmann::json;

json vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
json optional_number(double v) { return std::isfinite(v) ? json(v) : json(); }

// Mesh paths relative to the model file's folder (generic '/' separators), so a model moved with
// its meshes, or mounted elsewhere on a farm node, still finds them.
std::string mesh_path_from(const std::filesystem::path& model_dir, const std::string& mesh) {
  const std::filesystem::path absolute = std::filesystem::absolute(mesh).lexically_normal();
  const std::filesystem::path relative = absolute.lexically_relative(model_dir);
  return (relative.empty() ? absolute : relative).generic_string();
}

// Little-endian float32 / uint32 arrays in base64, as glTF buffers hold them: exact and compact.
template <typename T>
std::string packed(const T* data, std::size_t count) {
  static_assert(std::endian::native == std::endian::little);
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(data);
  return base64_encode({bytes, count * sizeof(T)});
}

json mesh_json(const TriangleMesh& mesh) {
  json out = {
      {"vertices", mesh.positions_mm.size()},
      {"triangles", mesh.triangles.size()},
      {"positions_mm", packed(mesh.positions_mm.data()->data(), 3 * mesh.positions_mm.size())}};
  if (!mesh.normals.empty())
    out["normals"] = packed(mesh.normals.data()->data(), 3 * mesh.normals.size());
  if (!mesh.uvs.empty()) out["uvs"] = packed(mesh.uvs.data()->data(), 2 * mesh.uvs.size());
  if (!mesh.colors.empty())
    out["colors"] = packed(mesh.colors.data()->data(), 4 * mesh.colors.size());
  out["indices"] = packed(mesh.triangles.data()->data(), 3 * mesh.triangles.size());
  return out;
}

json rig_json(const HandRig& rig, const std::filesystem::path& model_dir) {
  json segments = json::array();
  for (const Segment& s : rig.segments) {
    json markers = json::array();
    for (int m : s.markers) markers.push_back(rig.marker_names[m]);
    json segment = {{"name", s.name},
                    {"parent", s.parent < 0 ? json() : json(rig.segments[s.parent].name)},
                    {"markers", markers}};
    if (s.sensor >= 0) segment["sensor"] = rig.sensors[s.sensor];
    if (s.embedded_mesh) {
      segment["mesh_data"] = mesh_json(*s.embedded_mesh);
    } else if (!s.mesh_path.empty()) {
      segment["mesh"] = mesh_path_from(model_dir, s.mesh_path);
    }
    segments.push_back(segment);
  }
  json reference = json::object();
  for (std::size_t m = 0; m < rig.marker_names.size(); ++m)
    reference[rig.marker_names[m]] = vec3(rig.reference_mm[m]);
  return {{"name", rig.name},
          {"mesh_units_to_mm", rig.mesh_units_to_mm},
          {"sensors", rig.sensors},
          {"segments", segments},
          {"reference_mm", reference}};
}

json choice_json(const SegmentModel& m) {
  const CompletionCandidate c = candidate_of(m);
  json choice = {{"method", std::string(method_name(c.method))}};
  if (c.variant >= 0) choice["variant"] = c.variant;
  if (c.method == CompletionMethod::coupled) {
    json slots = json::array();
    for (int slot : c.coupled_slots) {
      if (slot >= 0) slots.push_back(slot);
    }
    choice["coupled_slots"] = slots;
  }
  choice["loo_error_mm"] = optional_number(m.loo_error_mm);
  return choice;
}

}  // namespace

void write_model(const std::filesystem::path& path, const HandModel& model) {
  const HandRig& rig = model.rig;
  json tables = json::array();
  for (std::size_t n = 0; n < model.tables.size(); ++n) {
    const SegmentExamples& table = model.tables[n];
    json examples = json::array();
    for (const ExampleTransform& e : table.examples) {
      json example = {{"name", e.name},
                      {"phi", optional_number(e.phi)},
                      {"q",
                       {e.motion.rotation.w(), e.motion.rotation.x(), e.motion.rotation.y(),
                        e.motion.rotation.z()}},
                      {"t_mm", vec3(e.motion.translation_mm)},
                      {"residual_mm", e.residual_mm}};
      if (e.weight != 1.0) example["weight"] = e.weight;  // rejected (calibrate --reject)
      if (!table.coupled_sensors.empty()) example["coupled_phi"] = e.coupled_phi;
      examples.push_back(example);
    }
    json t = {{"segment", rig.segments[n].name},
              {"origin_mm", vec3(table.origin_mm)},
              {"examples", examples}};
    if (n > 0 && selects_per_segment(model.method) && n < model.completion.segments.size()) {
      t["choice"] = choice_json(model.completion.segments[n]);
    }
    if (!table.coupled_sensors.empty()) {  // the coupled models' inputs (beyond the paper)
      json names = json::array();
      for (int c : table.coupled_sensors) names.push_back(rig.sensors[std::size_t(c)]);
      t["coupled_sensors"] = names;
    }
    tables.push_back(t);
  }
  json ranges = json::object();
  for (std::size_t s = 0; s < rig.sensors.size() && s < model.sensor_ranges.size(); ++s) {
    ranges[rig.sensors[s]] = {optional_number(model.sensor_ranges[s].min),
                              optional_number(model.sensor_ranges[s].max)};
  }
  json residuals = json::array();
  for (const auto& r : model.residuals)
    residuals.push_back({{"name", r.name}, {"mean_mm", r.mean_mm}, {"max_mm", r.max_mm}});

  const json root = {
      {"format", "glovebake-model/1"},
      {"method", std::string(method_name(model.method))},
      {"extrapolation", std::string(extrapolation_name(model.extrapolation))},
      {"hand", rig_json(rig, std::filesystem::absolute(path).parent_path().lexically_normal())},
      {"tables", tables},
      {"sensor_ranges", ranges},
      {"residuals", residuals}};
  AtomicFile file(path);
  file.stream() << root.dump(1) << "\n";
  file.commit();
}

}  // namespace glovebake
