#pragma once
// A take at a glance (`glovebake sheet`): evenly spaced frames of the posed hand in a grid, with
// frame numbers and times, over the driving sensors' curves (render/contact_sheet.h).

#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "bake/bake_takes.h"
#include "core/camera.h"
#include "core/mesh.h"
#include "posing/calibrate.h"

namespace glovebake {

struct SheetRequest {
  std::string take;
  std::string root;  // world placement (place_root.h); empty: the root at its reference pose
  BakeSettings settings;
  std::optional<StudioCamera> camera;  // absent: from above (rig +Z), framing the hand
  int count = 12;                      // frames shown, evenly spaced, first and last included
  int columns = 4;
  int tile_width_px = 480;  // each frame is the camera's image scaled to this width
  int samples_per_pixel = 4;
};

struct SheetResult {
  std::string take;
  double fps = 0.0;
  std::size_t take_frames = 0;
  std::vector<long> frames;  // the frames shown
  std::vector<std::string> notes, warnings;
};

/// Draws the sheet to `output` (PNG, atomically). SettingsError for a count below 1.
SheetResult write_take_sheet(const HandModel& model, std::span<const TriangleMesh> meshes,
                             const SheetRequest& request, const std::filesystem::path& output);

/// `camera` scaled to an image `width_px` wide (same field of view, same lens).
StudioCamera scaled_camera(const StudioCamera& camera, int width_px);

}  // namespace glovebake
