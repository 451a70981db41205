#include "bake/predict_markers.h"

#include "posing/pose.h"

namespace glovebake {

MarkerData predict_markers(const HandModel& model, const PreparedTake& prepared) {
  const GloveTake& take = prepared.take.uniform;
  const PoseTrack track =
      pose_take(model.rig, model.completion, take, prepared.take.fps, prepared.root_motions);
  MarkerData markers;
  markers.labels = model.rig.marker_names;
  markers.times_s = take.times_s;
  markers.rate_hz = prepared.take.fps;
  markers.positions_mm.reserve(take.frame_count() * markers.labels.size());
  std::vector<RigidMotion> world(model.rig.segments.size());
  for (std::size_t f = 0; f < track.frame_count(); ++f) {
    for (std::size_t n = 0; n < world.size(); ++n) world[n] = track.at(f, n);
    auto posed = posed_markers(model.rig, world);
    markers.positions_mm.insert(markers.positions_mm.end(), posed.begin(), posed.end());
  }
  return markers;
}

}  // namespace glovebake
