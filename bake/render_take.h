#pragma once
// A glove take rendered through the studio camera (`glovebake render`): the stream stage and
// world placement as bake does them, full-rate poses (never reduced keys), one multi-channel
// EXR per output frame (render/render_frame.h, docs/render.md).

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "bake/bake_takes.h"
#include "core/camera.h"
#include "core/mesh.h"
#include "core/motion.h"
#include "posing/calibrate.h"
#include "render/render_frame.h"

namespace glovebake {

/// Output frames first, first + step, ... up to last inclusive (`--frames A:B:STEP`), counted
/// at the output rate: frame k is at time k / fps.
struct FrameRange {
  long first = 0, last = 0, step = 1;
};

/// Parses "A:B:STEP", "A:B" or "A" (whole numbers, A ≤ B, STEP ≥ 1); SettingsError naming
/// `option` otherwise.
FrameRange parse_frame_range(const std::string& text, const std::string& option);

struct RenderRequest {
  std::string take;
  std::string root;  // the tracked forearm (place_root.h), empty: the root at its reference pose
  std::filesystem::path output_dir;  // must exist
  BakeSettings settings;             // method, reading, stream stage, root settings
  StudioCamera camera;
  RenderSettings render;
  std::optional<FrameRange> frames;  // absent: every frame of the take (of the plate over it)
  /// The filmed plate: a printf-style pattern of its frames' files (plate.%04d.jpg), any format
  /// OpenImageIO reads, at the camera's image size; empty: none. With a plate the output frames
  /// are the plate's: frame n (the number in its file name) is at take time
  /// plate_offset_s + n / plate_fps, its pose interpolated between the take's keys.
  std::string plate;
  double plate_fps = 0.0;
  double plate_offset_s = 0.0;
  bool preview = false;  // write DIR/<take>.<frame>.png (always with a plate)
};

struct RenderProgress {
  std::size_t done = 0, total = 0;  // frames
};
using RenderProgressFn = std::function<void(const RenderProgress&)>;

struct RenderResult {
  std::string take;  // the file stem: the frames' names
  double fps = 0.0;  // the output rate (the take's key rate)
  std::size_t take_frames = 0;
  std::vector<std::filesystem::path> files;     // one per rendered frame, in order
  std::vector<std::filesystem::path> previews;  // the comp previews, when written
  std::vector<long> frames;
  std::uintmax_t bytes = 0;
  std::size_t rays = 0;
  std::vector<std::string> notes, warnings;  // the stream stage's and world placement's
};

/// A take read, through the stream stage, placed and posed at its key rate: what render and
/// sheet draw. Throws InputError naming the take or root file.
struct PosedTakeForRender {
  PreparedTake prepared;
  PoseTrack track;  // one frame per key, at prepared.take.fps
};
PosedTakeForRender pose_take_for_render(const HandModel& model, const std::string& take,
                                        const std::string& root, const BakeSettings& settings);

/// What render and sheet draw: the rig's segment meshes and names, seen by `camera`.
HandScene hand_scene(const HandModel& model, std::span<const TriangleMesh> meshes,
                     const StudioCamera& camera, RenderSettings settings);

/// World motions `motions` moved so that the scene's still camera (camera.world_to_camera)
/// sees them as the camera at `at` (a moving camera's pose at a frame) sees the originals: each
/// composed with camera.world_to_camera⁻¹ ∘ at. How render and sheet follow a camera track.
std::vector<RigidMotion> seen_from(const StudioCamera& camera, const RigidMotion& at,
                                   std::span<const RigidMotion> motions);

/// "<take>.<frame><extension>", the frame zero-padded to 4 digits.
std::string frame_file_name(const std::string& take, long frame,
                            const std::string& extension = ".exr");

/// The file of plate frame `frame`: `pattern` with its one %d conversion (%d, %4d, %04d)
/// replaced; SettingsError naming --plate for a pattern without exactly one.
std::string plate_file(const std::string& pattern, long frame);

/// Renders the request's frames into output_dir. SettingsError for frames beyond the take
/// (naming its frame count or, with a plate, its time span), InputError for a missing or
/// mis-sized plate frame (every one's presence and the first's size checked before the first
/// frame is written), InputError for the take and root files, OutputError for the
/// frames (each written atomically: an interrupted render leaves whole frames only).
RenderResult render_take(const HandModel& model, std::span<const TriangleMesh> meshes,
                         const RenderRequest& request, const RenderProgressFn& progress = {});

}  // namespace glovebake
