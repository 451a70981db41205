#include "bake/take_sheet.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "bake/render_take.h"
#include "core/errors.h"
#include "plot/write_plot.h"
#include "render/contact_sheet.h"

namespace glovebake {
namespace {

// From above the rig (+Z), fingers (+Y) to the right, every posed vertex of `frames` inside
// 90 % of a 16:9 image `width_px` wide.
StudioCamera view_from_above(std::span<const TriangleMesh> meshes, const PoseTrack& track,
                             std::span<const long> frames, int width_px) {
  StudioCamera c;
  c.source = "the default view from above";
  c.width = width_px;
  c.height = int(std::lround(width_px * 9.0 / 16.0));
  c.fx = c.fy = 1.1 * width_px;
  c.cx = 0.5 * (c.width - 1);
  c.cy = 0.5 * (c.height - 1);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  std::vector<Eigen::Vector3d> points;
  for (long f : frames)
    for (std::size_t s = 0; s < meshes.size(); ++s)
      for (const auto& p : meshes[s].positions_mm) {
        points.push_back(track.at(std::size_t(f), s).apply(p.cast<double>()));
        lo = lo.cwiseMin(points.back());
        hi = hi.cwiseMax(points.back());
      }
  const Eigen::Matrix3d R = (Eigen::Matrix3d() << 0, 1, 0, 1, 0, 0, 0, 0, -1).finished();
  c.world_to_camera.rotation = Eigen::Quaterniond(R);
  if (points.empty()) return c;
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  // The height above the centre at which every point is inside: z_cam ≥ f |offset| / half.
  double height = 1.0;
  for (const Eigen::Vector3d& p : points) {
    const double above = p.z() - centre.z();
    height = std::max({height, c.fx * std::abs(p.y() - centre.y()) / (0.45 * c.width) + above,
                       c.fy * std::abs(p.x() - centre.x()) / (0.45 * c.height) + above});
  }
  const Eigen::Vector3d eye = centre + Eigen::Vector3d(0, 0, height);
  c.world_to_camera.translation_mm = -(R * eye);
  return c;
}

std::string label(long frame, double fps) {
  std::ostringstream text;
  text.setf(std::ios::fixed);
  text.precision(3);
  text << "frame " << frame << "   " << double(frame) / fps << " s";
  return text.str();
}

}  // namespace

StudioCamera scaled_camera(const StudioCamera& camera, int width_px) {
  const double s = double(width_px) / camera.width;
  StudioCamera c = camera;
  c.width = width_px;
  c.height = std::max(1, int(std::lround(camera.height * s)));
  c.fx *= s;
  c.fy *= s;
  c.cx = (camera.cx + 0.5) * s - 0.5;  // pixel centres at whole numbers, as OpenCV's
  c.cy = (camera.cy + 0.5) * s - 0.5;
  return c;
}

SheetResult write_take_sheet(const HandModel& model, std::span<const TriangleMesh> meshes,
                             const SheetRequest& request, const std::filesystem::path& output) {
  if (request.count < 1) throw SettingsError("--count: at least one frame");
  const PosedTakeForRender posed =
      pose_take_for_render(model, request.take, request.root, request.settings);
  SheetResult result;
  result.take = posed.prepared.name;
  result.fps = posed.prepared.take.fps;
  result.take_frames = posed.track.frame_count();
  result.notes = posed.prepared.notes;
  result.warnings = posed.prepared.warnings;
  if (result.take_frames == 0) throw InputError(request.take, "", "the take has no frames to show");
  const long last = long(result.take_frames) - 1;
  const int count = int(std::min<long>(request.count, last + 1));
  for (int i = 0; i < count; ++i)
    result.frames.push_back(count == 1 ? 0 : long(std::lround(double(i) * last / (count - 1))));

  const StudioCamera camera =
      request.camera ? scaled_camera(*request.camera, request.tile_width_px)
                     : view_from_above(meshes, posed.track, result.frames, request.tile_width_px);
  const HandRenderer renderer(
      hand_scene(model, meshes, camera, {request.samples_per_pixel, request.settings.threads}));

  ContactSheet sheet;
  sheet.columns = request.columns;
  sheet.take_frames = long(result.take_frames);
  sheet.font = kDefaultPlotFont;
  std::ostringstream title;
  title << result.take << ": " << result.take_frames << " frames at " << result.fps << " Hz, "
        << double(last) / result.fps << " s";
  sheet.title = title.str();
  const std::size_t n = posed.track.segment_count;
  // A moving camera: the tiles as it saw each frame (its pose on the take's own clock).
  std::vector<RigidMotion> cameras;
  if (request.camera && request.camera->track) {
    for (long f : result.frames)
      cameras.push_back(camera_pose_for_frame(
          *request.camera, posed.prepared.take.start_s + double(f) / result.fps, f));
  }
  for (std::size_t i = 0; i < result.frames.size(); ++i) {
    const long f = result.frames[i];
    SheetTile tile;
    const std::span<const RigidMotion> motions(&posed.track.motions[std::size_t(f) * n], n);
    const std::vector<RigidMotion> moved =
        cameras.empty() ? std::vector<RigidMotion>(motions.begin(), motions.end())
                        : seen_from(camera, cameras[i], motions);
    tile.frame = renderer.render({{}, moved, {}});
    tile.label = label(f, result.fps);
    tile.take_frame = f;
    sheet.tiles.push_back(std::move(tile));
  }
  // The driving sensors, each scaled to its own range over the take.
  const GloveTake& glove = posed.prepared.take.uniform;
  std::vector<bool> drives(glove.sensor_count(), false);
  for (const Segment& s : model.rig.segments)
    if (s.sensor >= 0 && std::size_t(s.sensor) < drives.size())
      drives[std::size_t(s.sensor)] = true;
  for (std::size_t k = 0; k < glove.sensor_count(); ++k) {
    if (!drives[k]) continue;
    const auto channel = glove.channel(k);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (double v : channel)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    SheetCurve curve;
    curve.name = glove.sensors[k];
    for (double v : channel)
      curve.values.push_back(!std::isfinite(v) ? std::numeric_limits<float>::quiet_NaN()
                             : hi > lo         ? float((v - lo) / (hi - lo))
                                               : 0.5f);
    sheet.curves.push_back(std::move(curve));
  }
  write_contact_sheet(output, sheet);
  return result;
}

}  // namespace glovebake
