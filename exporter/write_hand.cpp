#include "exporter/write_hand.h"

#include <cassert>
#include <nlohmann/json.hpp>

namespace glovebake {
namespace {

using Json = nlohmann::ordered_json;

std::string relative_to(const std::filesystem::path& dir, const std::filesystem::path& file) {
  const std::filesystem::path absolute = std::filesystem::absolute(file).lexically_normal();
  const std::filesystem::path relative =
      absolute.lexically_relative(std::filesystem::absolute(dir).lexically_normal());
  return (relative.empty() ? absolute : relative).generic_string();
}

}  // namespace

std::string hand_json(const HandRig& rig, const std::filesystem::path& reference_markers,
                      const std::filesystem::path& dir) {
  assert(rig.mesh_units_to_mm == 1.0 || rig.mesh_units_to_mm == 1000.0);
  Json segments = Json::array();
  for (const Segment& segment : rig.segments) {
    Json entry = {
        {"name", segment.name},
        {"parent", segment.parent < 0 ? Json(nullptr) : Json(rig.segments[segment.parent].name)}};
    if (!segment.mesh_path.empty()) entry["mesh"] = relative_to(dir, segment.mesh_path);
    Json markers = Json::array();
    for (int m : segment.markers) markers.push_back(rig.marker_names[std::size_t(m)]);
    entry["markers"] = std::move(markers);
    if (segment.sensor >= 0) entry["sensor"] = rig.sensors[std::size_t(segment.sensor)];
    segments.push_back(std::move(entry));
  }
  const Json root = {{"format", "glovebake-hand/1"},
                     {"name", rig.name},
                     {"units", rig.mesh_units_to_mm == 1000.0 ? "m" : "mm"},
                     {"sensors", rig.sensors},
                     {"reference_markers", relative_to(dir, reference_markers)},
                     {"segments", std::move(segments)}};
  return root.dump(2) + "\n";
}

}  // namespace glovebake
