#include "importers/read_camera.h"

#include <Eigen/Geometry>
#include <cmath>

#include "core/errors.h"
#include "core/markers.h"
#include "importers/json_reader.h"
#include "importers/json_rotation.h"
#include "importers/read_root.h"

namespace glovebake {
namespace {

// "track": {"file": CSV relative to camera.json, "offset_s": track time − take time}: the
// camera's poses (camera → world, a rigid-body CSV) as world→camera on the take's clock.
void read_track(const importers::JsonReader& reader, const importers::json& value,
                const std::filesystem::path& path, StudioCamera& camera) {
  const importers::json& track = reader.object(value, "/track");
  reader.only_keys(track, "/track", {"file", "offset_s"});
  const std::string name = reader.string(reader.member(track, "/track", "file"), "/track/file");
  double offset_s = 0.0;
  if (track.contains("offset_s")) {
    offset_s = reader.number(track["offset_s"], "/track/offset_s");
    if (!std::isfinite(offset_s)) reader.fail("/track/offset_s", "not a finite number");
  }
  const std::filesystem::path file = std::filesystem::path(name).is_absolute()
                                         ? std::filesystem::path(name)
                                         : path.parent_path() / name;
  const RootTrack poses = read_rigid_body_csv(file, "");
  CameraTrack out;
  out.source = file.string();
  for (std::size_t k = 0; k < poses.size(); ++k) {
    if (!poses.tracked[k]) {
      throw InputError(file.string(), "time " + std::to_string(poses.times_s[k]) + " s",
                       "no pose: a camera track needs the camera's pose on every row");
    }
    const RigidMotion& to_world = poses.motions[k];
    RigidMotion to_camera;
    to_camera.rotation = to_world.rotation.conjugate();
    to_camera.translation_mm = -(to_camera.rotation * to_world.translation_mm);
    out.times_s.push_back(poses.times_s[k] - offset_s);
    out.world_to_camera.push_back(to_camera);
  }
  if (out.times_s.empty()) throw InputError(file.string(), "", "the camera track has no rows");
  camera.world_to_camera = out.world_to_camera.front();
  camera.track = std::move(out);
}

}  // namespace

StudioCamera read_camera(const std::filesystem::path& path) {
  using importers::json;
  const importers::JsonReader reader(path);
  const json root = reader.parse();
  reader.format(root, "glovebake-camera/1");
  reader.only_keys(root, "",
                   {"format", "width", "height", "fx", "fy", "cx", "cy", "distortion",
                    "world_to_camera", "track"});
  StudioCamera camera;
  camera.source = path.string();
  const auto number = [&](const json& object, const std::string& pointer, const char* key) {
    const std::string where = pointer + "/" + key;
    const double v = reader.number(reader.member(object, pointer, key), where);
    if (!std::isfinite(v)) reader.fail(where, "not a finite number");
    return v;
  };
  const auto pixels = [&](const char* key) {
    const double v = number(root, "", key);
    if (v < 1 || v != std::floor(v) || v > 1e6)
      reader.fail(std::string("/") + key, "expected a whole number of pixels >= 1");
    return int(v);
  };
  camera.width = pixels("width");
  camera.height = pixels("height");
  camera.fx = number(root, "", "fx");
  camera.fy = number(root, "", "fy");
  if (!(camera.fx > 0)) reader.fail("/fx", "the focal length must be > 0 pixels");
  if (!(camera.fy > 0)) reader.fail("/fy", "the focal length must be > 0 pixels");
  camera.cx = number(root, "", "cx");
  camera.cy = number(root, "", "cy");
  if (camera.cx < 0 || camera.cx > camera.width)
    reader.fail("/cx", "the principal point must lie inside the image (0.." +
                           std::to_string(camera.width) + ")");
  if (camera.cy < 0 || camera.cy > camera.height)
    reader.fail("/cy", "the principal point must lie inside the image (0.." +
                           std::to_string(camera.height) + ")");
  if (root.contains("distortion")) {
    const json& d = reader.object(root["distortion"], "/distortion");
    reader.only_keys(d, "/distortion", {"k1", "k2", "p1", "p2", "k3"});
    const auto term = [&](const char* key) {
      return d.contains(key) ? number(d, "/distortion", key) : 0.0;
    };
    camera.k1 = term("k1");
    camera.k2 = term("k2");
    camera.p1 = term("p1");
    camera.p2 = term("p2");
    camera.k3 = term("k3");
  }
  if (root.contains("track")) {
    if (root.contains("world_to_camera"))
      reader.fail("/track", "a moving camera's poses are its track's: drop /world_to_camera");
    read_track(reader, root["track"], path, camera);
    return camera;
  }
  const std::string w = "/world_to_camera";
  const json& pose = reader.object(reader.member(root, "", "world_to_camera"), w);
  reader.only_keys(pose, w, {"rotation", "translation", "unit"});
  const std::string unit = reader.string(reader.member(pose, w, "unit"), w + "/unit");
  const double scale = millimetres_per(unit);
  if (scale == 0) reader.fail(w + "/unit", "unknown unit \"" + unit + "\" (expected mm, cm or m)");
  const Eigen::Matrix3d r =
      importers::read_rotation(reader, reader.member(pose, w, "rotation"), w + "/rotation");
  const auto t = reader.numbers<3>(reader.member(pose, w, "translation"), w + "/translation");
  camera.world_to_camera.rotation = Eigen::Quaterniond(r).normalized();
  camera.world_to_camera.translation_mm = scale * Eigen::Vector3d(t[0], t[1], t[2]);
  if (!(camera.world_to_camera.translation_mm.lpNorm<Eigen::Infinity>() <= kMaxCoordinateMm))
    reader.fail(w + "/translation", std::string("the translation ") + kCoordinateTooLarge);
  return camera;
}

}  // namespace glovebake
