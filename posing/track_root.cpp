#include "posing/track_root.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <vector>

#include "core/errors.h"

namespace glovebake {

RigidMotion blend_about(const RigidMotion& a, const RigidMotion& b, double u,
                        const Eigen::Vector3d& pivot_mm) {
  const Eigen::Vector3d pa = a.apply(pivot_mm), pb = b.apply(pivot_mm);
  RigidMotion out;
  out.rotation = a.rotation.slerp(u, b.rotation).normalized();
  const Eigen::Vector3d p = pa + u * (pb - pa);
  out.translation_mm = p - out.rotation * pivot_mm;
  return out;
}

Eigen::Vector3d root_pivot_mm(const HandRig& rig) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (const int m : rig.segments.at(0).markers) {
    if (!rig.reference_mm[m].allFinite()) continue;
    sum += rig.reference_mm[m];
    ++n;
  }
  return n ? Eigen::Vector3d(sum / n) : Eigen::Vector3d::Zero();
}

RootTrack track_root_markers(const HandRig& rig, const MarkerData& markers,
                             std::span<const std::string> labels, const std::string& source,
                             const RegisterOptions& options) {
  const Segment& root = rig.segments.at(0);
  if (!labels.empty() && labels.size() != root.markers.size()) {
    throw InputError(source, "labels",
                     "--root-markers names " + std::to_string(labels.size()) +
                         " markers, the root segment " + root.name + " has " +
                         std::to_string(root.markers.size()));
  }
  std::vector<int> columns;
  std::vector<Eigen::Vector3d> from;
  std::string missing;
  for (std::size_t i = 0; i < root.markers.size(); ++i) {
    const std::string& label = labels.empty() ? rig.marker_names[root.markers[i]] : labels[i];
    const int column = markers.find(label);
    if (column < 0) missing += (missing.empty() ? "" : ", ") + label;
    columns.push_back(column);
    from.push_back(rig.reference_mm[root.markers[i]]);
  }
  if (!missing.empty()) {
    throw InputError(source, "labels",
                     "no marker " + missing + " (the root segment " + root.name +
                         "'s markers; name the file's own with --root-markers)");
  }

  RootTrack track = RootTrack::untracked(source, markers.times_s, root_pivot_mm(rig));
  track.residual_mm.assign(markers.frame_count(), std::nan(""));
  std::vector<Eigen::Vector3d> to(columns.size());
  const std::string place = "segment " + root.name;
  std::size_t tracked = 0;
  for (std::size_t f = 0; f < markers.frame_count(); ++f) {
    int present = 0;
    for (std::size_t i = 0; i < columns.size(); ++i) {
      to[i] = markers.at(f, static_cast<std::size_t>(columns[i]));
      present += to[i].allFinite() && from[i].allFinite();
    }
    if (present < 3) continue;
    try {
      const RigidFit fit = register_points(from, to, {rig.name, source, place}, options);
      track.motions[f] = fit.motion;
      track.residual_mm[f] = fit.rms_mm;
      track.tracked[f] = 1;
      ++tracked;
    } catch (const InputError&) {
      // Coincident or collinear markers in this frame (e.g. two swapped onto one): a gap.
    }
  }
  if (tracked == 0) {
    throw InputError(source, "markers",
                     "no frame has 3 of the root segment " + root.name + "'s markers (" +
                         std::to_string(markers.frame_count()) + " frames)");
  }
  return track;
}

RootTrack relative_to_rest(RootTrack poses, double rest_s, const Eigen::Vector3d& pivot_mm) {
  poses.pivot_mm = pivot_mm;
  const auto& t = poses.times_s;
  // The tracked poses on either side of rest_s, with nothing untracked between them.
  std::size_t after = std::lower_bound(t.begin(), t.end(), rest_s) - t.begin();
  const auto fail = [&](const std::string& what) {
    std::ostringstream s;
    s << std::setprecision(6) << "--root-rest " << rest_s << " s: " << what;
    throw InputError(poses.source, "time", s.str());
  };
  if (t.empty() || after == t.size() || (after == 0 && t[0] != rest_s))
    fail("outside the file's times (" +
         (t.empty() ? std::string("none")
                    : std::to_string(t.front()) + " to " + std::to_string(t.back()) + " s)"));
  RigidMotion rest;
  if (t[after] == rest_s) {
    if (!poses.tracked[after]) fail("the body is not tracked then");
    rest = poses.motions[after];
  } else {
    const std::size_t before = after - 1;
    if (!poses.tracked[before] || !poses.tracked[after]) fail("the body is not tracked then");
    const double u = (rest_s - t[before]) / (t[after] - t[before]);
    rest = blend_about(poses.motions[before], poses.motions[after], u, Eigen::Vector3d::Zero());
  }
  const RigidMotion from_rest = rest.inverse();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (poses.tracked[i]) poses.motions[i] = poses.motions[i] * from_rest;
  }
  return poses;
}

}  // namespace glovebake
