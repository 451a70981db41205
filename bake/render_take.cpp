#include "bake/render_take.h"

#include <charconv>
#include <cstdio>
#include <sstream>

#include "bake/place_root.h"
#include "bake/prepare_take.h"
#include "core/errors.h"
#include "posing/pose.h"

namespace glovebake {
namespace {

long whole(const std::string& part, const std::string& text, const std::string& option) {
  long value = 0;
  const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), value);
  if (part.empty() || ec != std::errc() || end != part.data() + part.size())
    throw SettingsError(option + " " + text + ": '" + part +
                        "' is not a whole number (expected A:B:STEP, e.g. 0:100:2)");
  return value;
}

std::string hertz(double fps) {
  std::ostringstream text;
  text << fps << " Hz";
  return text.str();
}

}  // namespace

FrameRange parse_frame_range(const std::string& text, const std::string& option) {
  std::vector<std::string> parts(1);
  for (char c : text) {
    if (c == ':')
      parts.emplace_back();
    else
      parts.back() += c;
  }
  if (parts.size() > 3) throw SettingsError(option + " " + text + ": expected A:B:STEP, A:B or A");
  FrameRange range;
  range.first = whole(parts[0], text, option);
  range.last = parts.size() > 1 ? whole(parts[1], text, option) : range.first;
  range.step = parts.size() > 2 ? whole(parts[2], text, option) : 1;
  if (range.first < 0 || range.last < range.first)
    throw SettingsError(option + " " + text + ": expected 0 ≤ A ≤ B");
  if (range.step < 1) throw SettingsError(option + " " + text + ": STEP must be at least 1");
  return range;
}

std::string frame_file_name(const std::string& take, long frame) {
  char number[32];
  std::snprintf(number, sizeof number, "%04ld", frame);
  return take + "." + number + ".exr";
}

RenderResult render_take(const HandModel& model, std::span<const TriangleMesh> meshes,
                         const RenderRequest& request, const RenderProgressFn& progress) {
  const BakeSettings& settings = request.settings;
  PreparedTake prepared = prepare_take(model, request.take, settings.stream,
                                       settings.rezero_example, settings.threads, settings.reading);
  place_take(model.rig, request.take, request.root, settings.root, prepared);
  RenderResult result;
  result.take = prepared.name;
  result.fps = prepared.take.fps;
  result.notes = prepared.notes;
  result.warnings = prepared.warnings;
  const PoseTrack track = pose_take(model.rig, model.completion, prepared.take.uniform,
                                    prepared.take.fps, prepared.root_motions, settings.threads);
  result.take_frames = track.frame_count();
  if (result.take_frames == 0)
    throw InputError(request.take, "", "the take has no frames to render");
  const long last_frame = long(result.take_frames) - 1;
  FrameRange range = request.frames.value_or(FrameRange{0, last_frame, 1});
  if (range.last > last_frame) {
    throw SettingsError("--frames " + std::to_string(range.first) + ":" +
                        std::to_string(range.last) + ":" + std::to_string(range.step) + ": " +
                        request.take + " has " + std::to_string(result.take_frames) +
                        " frames at " + hertz(result.fps) + " (0 to " + std::to_string(last_frame) +
                        ")");
  }
  for (long f = range.first; f <= range.last; f += range.step) result.frames.push_back(f);

  HandScene scene;
  scene.meshes.assign(meshes.begin(), meshes.end());
  for (const Segment& s : model.rig.segments) scene.segment_names.push_back(s.name);
  scene.camera = request.camera;
  scene.settings = request.render;
  scene.settings.threads = settings.threads;
  const HandRenderer renderer(scene);

  ExrFrameInfo info;
  info.take = result.take;
  info.fps = result.fps;
  info.samples_per_pixel = request.render.samples_per_pixel;
  info.segment_names = scene.segment_names;
  info.camera = request.camera;
  const std::size_t n = track.segment_count;
  const auto motions = [&](long frame) {
    return std::span<const RigidMotion>(&track.motions[std::size_t(frame) * n], n);
  };
  if (progress) progress({0, result.frames.size()});
  for (std::size_t i = 0; i < result.frames.size(); ++i) {
    const long f = result.frames[i];
    FramePoses poses;
    poses.current = motions(f);
    if (f > 0) poses.previous = motions(f - 1);
    if (f < last_frame) poses.next = motions(f + 1);
    const RenderedFrame frame = renderer.render(poses);
    result.rays += frame.rays;
    info.frame = f;
    info.time_s = double(f) / result.fps;
    const std::filesystem::path file = request.output_dir / frame_file_name(result.take, f);
    result.bytes += write_frame_exr(file, frame, info);
    result.files.push_back(file);
    if (progress) progress({i + 1, result.frames.size()});
  }
  return result;
}

}  // namespace glovebake
