#include "bake/render_take.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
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

std::string frame_file_name(const std::string& take, long frame, const std::string& extension) {
  char number[32];
  std::snprintf(number, sizeof number, "%04ld", frame);
  return take + "." + number + extension;
}

std::string plate_file(const std::string& pattern, long frame) {
  std::string out;
  int conversions = 0;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') {
      out += pattern[i];
      continue;
    }
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      out += '%';
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    const bool zeros = j < pattern.size() && pattern[j] == '0';
    if (zeros) ++j;
    int width = 0;
    while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])))
      width = 10 * width + (pattern[j++] - '0');
    if (j >= pattern.size() || pattern[j] != 'd' || width > 12) {
      conversions = -1;
      break;
    }
    std::string number = std::to_string(frame);
    if (number.size() < std::size_t(width))
      number.insert(0, std::size_t(width) - number.size(), zeros ? '0' : ' ');
    out += number;
    ++conversions;
    i = j;
  }
  if (conversions != 1)
    throw SettingsError("--plate " + pattern +
                        ": expected one frame number conversion, %d or %04d (e.g. plate.%04d.jpg)");
  return out;
}

std::vector<RigidMotion> seen_from(const StudioCamera& camera, const RigidMotion& at,
                                   std::span<const RigidMotion> motions) {
  const RigidMotion d = camera.world_to_camera.inverse() * at;  // D = C0⁻¹ ∘ C_t
  std::vector<RigidMotion> out(motions.size());
  for (std::size_t s = 0; s < motions.size(); ++s) out[s] = d * motions[s];
  return out;
}

PosedTakeForRender pose_take_for_render(const HandModel& model, const std::string& take,
                                        const std::string& root, const BakeSettings& settings) {
  PosedTakeForRender out;
  out.prepared = prepare_take(model, take, settings.stream, settings.rezero_example,
                              settings.threads, settings.reading);
  place_take(model.rig, take, root, settings.root, out.prepared);
  out.track = pose_take(model.rig, model.completion, out.prepared.take.uniform,
                        out.prepared.take.fps, out.prepared.root_motions, settings.threads);
  return out;
}

HandScene hand_scene(const HandModel& model, std::span<const TriangleMesh> meshes,
                     const StudioCamera& camera, RenderSettings settings) {
  HandScene scene;
  scene.meshes.assign(meshes.begin(), meshes.end());
  for (const Segment& s : model.rig.segments) scene.segment_names.push_back(s.name);
  scene.camera = camera;
  scene.settings = settings;
  return scene;
}

RenderResult render_take(const HandModel& model, std::span<const TriangleMesh> meshes,
                         const RenderRequest& request, const RenderProgressFn& progress) {
  const BakeSettings& settings = request.settings;
  const PosedTakeForRender posed =
      pose_take_for_render(model, request.take, request.root, settings);
  const PreparedTake& prepared = posed.prepared;
  const PoseTrack& track = posed.track;
  RenderResult result;
  result.take = prepared.name;
  result.fps = prepared.take.fps;
  result.notes = prepared.notes;
  result.warnings = prepared.warnings;
  result.take_frames = track.frame_count();
  if (result.take_frames == 0)
    throw InputError(request.take, "", "the take has no frames to render");
  const long last_frame = long(result.take_frames) - 1;
  const bool with_plate = !request.plate.empty();
  if (with_plate && !(request.plate_fps > 0))
    throw SettingsError("--plate needs the plate's rate: --plate-fps HZ");
  const double take_fps = result.fps, span_s = double(last_frame) / take_fps;
  const double out_fps = with_plate ? request.plate_fps : take_fps;
  result.fps = out_fps;
  // Output frame n's take time: the take's frame n, or the plate's.
  const auto time_of = [&](long n) {
    return with_plate ? request.plate_offset_s + double(n) / out_fps : double(n) / take_fps;
  };
  const auto within = [&](double t) { return t >= -1e-9 && t <= span_s + 1e-9; };
  FrameRange range{0, last_frame, 1};
  if (with_plate) {
    range.first = long(std::ceil((0.0 - request.plate_offset_s) * out_fps - 1e-9));
    range.last = long(std::floor((span_s - request.plate_offset_s) * out_fps + 1e-9));
  }
  if (request.frames) range = *request.frames;
  const auto describe = [&](const FrameRange& r) {
    return "--frames " + std::to_string(r.first) + ":" + std::to_string(r.last) + ":" +
           std::to_string(r.step);
  };
  if (!with_plate && range.last > last_frame) {
    throw SettingsError(describe(range) + ": " + request.take + " has " +
                        std::to_string(result.take_frames) + " frames at " + hertz(take_fps) +
                        " (0 to " + std::to_string(last_frame) + ")");
  }
  for (long n = range.first; n <= range.last; n += range.step) {
    if (with_plate && !within(time_of(n))) {
      std::ostringstream why;
      why << describe(range) << ": plate frame " << n << " is at take time " << time_of(n)
          << " s (--plate-offset " << request.plate_offset_s << " + " << n << " / " << out_fps
          << " Hz), outside " << request.take << " (0 to " << span_s << " s)";
      throw SettingsError(why.str());
    }
    result.frames.push_back(n);
  }
  if (result.frames.empty()) {
    throw SettingsError("--plate-offset " + std::to_string(request.plate_offset_s) +
                        ": no plate frame falls within the take");
  }
  std::vector<std::string> plates;
  for (long n : result.frames) {
    if (!with_plate) break;
    plates.push_back(plate_file(request.plate, n));
    std::error_code ec;
    if (!std::filesystem::is_regular_file(plates.back(), ec))
      throw InputError(plates.back(), "", "plate frame " + std::to_string(n) + " is missing");
  }

  // The first plate frame's size now, so a plate of the wrong size stops before any frame.
  std::optional<PlateImage> first_plate;
  if (with_plate)
    first_plate = read_plate(plates.front(), request.camera.width, request.camera.height);

  RenderSettings render = request.render;
  render.threads = settings.threads;
  const HandScene scene = hand_scene(model, meshes, request.camera, render);
  const HandRenderer renderer(scene);

  ExrFrameInfo info;
  info.take = result.take;
  info.fps = out_fps;
  info.samples_per_pixel = request.render.samples_per_pixel;
  info.segment_names = scene.segment_names;
  info.camera = request.camera;
  // The world motions at take time t: the take's key there, or between its two keys.
  const std::size_t n_segments = track.segment_count;
  const auto motions_at = [&](double t) {
    const double q = std::clamp(t * take_fps, 0.0, double(last_frame));
    const long k = std::min(long(std::floor(q)), last_frame);
    const double a = q - double(k);
    std::vector<RigidMotion> out(n_segments);
    for (std::size_t s = 0; s < n_segments; ++s) {
      const RigidMotion& m0 = track.at(std::size_t(k), s);
      if (a < 1e-9 || k == last_frame) {
        out[s] = m0;
        continue;
      }
      const RigidMotion& m1 = track.at(std::size_t(k + 1), s);
      out[s].rotation = m0.rotation.slerp(a, m1.rotation);
      out[s].translation_mm = (1 - a) * m0.translation_mm + a * m1.translation_mm;
    }
    return out;
  };
  // A moving camera: its pose at every output frame (on the take's own clock, as root files),
  // checked before the first frame; the neighbours' where the track has them, for the motion
  // vectors (else the frame's own: no camera motion that way).
  const double clock_s = prepared.take.start_s;
  std::vector<RigidMotion> cameras;
  for (long n : result.frames)
    cameras.push_back(camera_pose_for_frame(request.camera, clock_s + time_of(n), n));
  const auto seen = [&](std::vector<RigidMotion> motions, const RigidMotion& camera_pose) {
    return request.camera.track ? seen_from(request.camera, camera_pose, motions) : motions;
  };
  if (progress) progress({0, result.frames.size()});
  for (std::size_t i = 0; i < result.frames.size(); ++i) {
    const long n = result.frames[i];
    const double t = time_of(n);
    const auto neighbour = [&](long m) {
      return camera_pose_at(request.camera, clock_s + time_of(m)).value_or(cameras[i]);
    };
    const std::vector<RigidMotion> current = seen(motions_at(t), cameras[i]);
    std::vector<RigidMotion> previous, next;
    if (within(time_of(n - 1))) previous = seen(motions_at(time_of(n - 1)), neighbour(n - 1));
    if (within(time_of(n + 1))) next = seen(motions_at(time_of(n + 1)), neighbour(n + 1));
    const RenderedFrame frame = renderer.render({previous, current, next});
    info.camera.world_to_camera = cameras[i];
    result.rays += frame.rays;
    info.frame = n;
    info.time_s = t;
    const std::filesystem::path file = request.output_dir / frame_file_name(result.take, n);
    result.bytes += write_frame_exr(file, frame, info);
    result.files.push_back(file);
    if (with_plate || request.preview) {
      std::optional<PlateImage> plate;
      if (i == 0)
        plate = std::move(first_plate);  // read above for its size
      else if (with_plate)
        plate = read_plate(plates[i], request.camera.width, request.camera.height);
      const std::filesystem::path png =
          request.output_dir / frame_file_name(result.take, n, ".png");
      write_preview_png(png, frame, plate ? &*plate : nullptr);
      result.bytes += std::filesystem::file_size(png);
      result.previews.push_back(png);
    }
    if (progress) progress({i + 1, result.frames.size()});
  }
  return result;
}

}  // namespace glovebake
