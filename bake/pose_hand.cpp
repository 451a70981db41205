#include "bake/pose_hand.h"

#include <algorithm>
#include <sstream>

#include "bake/range_check.h"
#include "exporter/estimate_pivots.h"
#include "posing/pose.h"

namespace glovebake {

std::vector<Eigen::Vector3d> example_pivots_mm(const HandModel& model) {
  const std::size_t segments = model.rig.segments.size();
  const std::size_t examples = segments ? model.tables[0].examples.size() : 0;
  PoseTrack track;
  track.name = "examples";
  track.fps = 1.0;
  track.segment_count = segments;
  track.motions.resize(examples * segments);
  std::vector<LocalMotion> local(segments);
  for (std::size_t k = 0; k < examples; ++k) {
    for (std::size_t n = 0; n < segments; ++n) {
      const ExampleTransform& e = model.tables[n].examples[k];
      local[n] = e.motion;
    }
    pose(model.completion, local, std::span(track.motions).subspan(k * segments, segments));
  }
  return estimate_pivots_mm(model.rig, std::span(&track, 1));
}

std::vector<TriangleMesh> posed_meshes(std::span<const TriangleMesh> meshes,
                                       std::span<const RigidMotion> world) {
  const auto [normals, uvs, colors] = shared_attributes(meshes);
  std::vector<TriangleMesh> out(meshes.size());
  for (std::size_t n = 0; n < meshes.size(); ++n) {
    const TriangleMesh& m = meshes[n];
    TriangleMesh& posed = out[n];
    if (m.vertex_count() == 0) continue;
    for (const Eigen::Vector3f& p : m.positions_mm)
      posed.positions_mm.push_back(world[n].apply(p.cast<double>()).cast<float>());
    if (normals) {
      for (const Eigen::Vector3f& v : m.normals)
        posed.normals.push_back((world[n].rotation * v.cast<double>()).normalized().cast<float>());
    }
    if (uvs) posed.uvs = m.uvs;
    if (colors) posed.colors = m.colors;
    posed.triangles = m.triangles;
  }
  return out;
}

TriangleMesh posed_mesh(std::span<const TriangleMesh> meshes, std::span<const RigidMotion> world) {
  TriangleMesh out;
  for (const TriangleMesh& m : posed_meshes(meshes, world)) {
    const auto offset = static_cast<std::uint32_t>(out.positions_mm.size());
    out.positions_mm.insert(out.positions_mm.end(), m.positions_mm.begin(), m.positions_mm.end());
    out.normals.insert(out.normals.end(), m.normals.begin(), m.normals.end());
    out.uvs.insert(out.uvs.end(), m.uvs.begin(), m.uvs.end());
    out.colors.insert(out.colors.end(), m.colors.begin(), m.colors.end());
    for (const auto& t : m.triangles)
      out.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  }
  return out;
}

std::vector<std::string> out_of_range_warnings(const HandModel& model,
                                               std::span<const double> phi) {
  std::vector<std::string> warnings;
  std::vector<bool> driving(model.rig.sensors.size(), false);
  for (const Segment& s : model.rig.segments) {
    if (s.sensor >= 0) driving[s.sensor] = true;
  }
  for (std::size_t i = 0; i < driving.size(); ++i) {
    const SensorRange& r = model.sensor_ranges[i];
    if (driving[i] && (phi[i] < r.min || phi[i] > r.max)) {
      SensorExcess excess;  // the same words as a take's (bake/range_check.h)
      excess.sensor = i;
      excess.frames = 1;
      excess.min = excess.max = phi[i];
      excess.span = r.max - r.min;
      excess.below = std::max(0.0, r.min - phi[i]);
      excess.above = std::max(0.0, phi[i] - r.max);
      std::ostringstream text;
      text << "sensor '" << model.rig.sensors[i] << "' = " << phi[i]
           << " is outside the examples' range: " << excess_text(model, excess) << " ("
           << (model.extrapolation == Extrapolation::clamp ? "clamped" : "extrapolated") << ")";
      warnings.push_back(text.str());
    }
  }
  return warnings;
}

}  // namespace glovebake
