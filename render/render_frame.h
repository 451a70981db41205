#pragma once
// The posed hand seen through the studio camera: ray-traced frames with the passes a
// compositor works with (docs/render.md), and their multi-channel EXR files.

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/mesh.h"
#include "core/motion.h"

namespace glovebake {

struct RenderSettings {
  int samples_per_pixel = 16;  // a square number gives a jittered n × n grid, others n-rooks
  unsigned threads = 0;        // 0: every core
  // Every sample only where the pixel's neighbourhood of centre rays disagrees (segment,
  // coverage, a depth step, a crease); elsewhere the centre ray's passes (docs/render.md).
  bool adaptive = true;
};

/// What is drawn: one mesh per segment (rig frame, mm; an empty one is not drawn), named as in
/// hand.json (the Cryptomatte IDs), seen by `camera`.
struct HandScene {
  std::vector<TriangleMesh> meshes;
  std::vector<std::string> segment_names;
  StudioCamera camera;
  RenderSettings settings;
};

/// One output frame's world motions per segment, and the neighbouring frames' for the motion
/// vectors (empty at the take's ends: no motion that way).
struct FramePoses {
  std::span<const RigidMotion> previous, current, next;
};

/// One frame's passes over `width` × `height`, stored only inside the window of pixels the hand
/// can cover (its screen bounds); outside it there is no surface.
struct RenderedFrame {
  static constexpr int kCryptoRanks = 6;  // the standard's suggested 6 levels: 3 layers
  struct Pixel {
    float rgba[4] = {0, 0, 0, 0};  // premultiplied, linear Rec.709
    float depth_m = 0;            // camera z of the nearest sample (inside: the centre); +inf: none
    float normal[3] = {0, 0, 0};  // camera space (x right, y down, z forward), unit or 0
    float forward[2] = {0, 0};    // pixels to where the surface is at the next frame (v up)
    float backward[2] = {0, 0};   // pixels to where it was at the previous frame (v up)
    float crypto[2 * kCryptoRanks] = {};  // (ID, coverage) pairs, coverage descending
  };
  int width = 0, height = 0;
  int x0 = 0, y0 = 0, window_width = 0, window_height = 0;
  std::vector<Pixel> pixels;  // window rows, top to bottom
  std::size_t rays = 0;

  const Pixel* at(int x, int y) const {
    if (x < x0 || y < y0 || x >= x0 + window_width || y >= y0 + window_height) return nullptr;
    return &pixels[std::size_t(y - y0) * std::size_t(window_width) + std::size_t(x - x0)];
  }
};

/// A scene built once (one acceleration structure per segment mesh), rendered per frame. The
/// ray tracing (Embree) is in libglovebake_render.so, loaded on first use; OutputError when it
/// cannot be loaded.
class HandRenderer {
 public:
  explicit HandRenderer(const HandScene& scene);
  ~HandRenderer();
  HandRenderer(const HandRenderer&) = delete;
  HandRenderer& operator=(const HandRenderer&) = delete;

  RenderedFrame render(const FramePoses& poses) const;

 private:
  void* state_ = nullptr;
};

/// What an EXR's header says besides the pixels.
struct ExrFrameInfo {
  std::string take;
  long frame = 0;
  double time_s = 0.0, fps = 0.0;
  int samples_per_pixel = 0;
  std::vector<std::string> segment_names;  // the Cryptomatte manifest
  StudioCamera camera;
};

/// A plate frame, linear RGB at the camera's image size: integer files (JPEG, PNG, TIFF, DPX)
/// are taken as sRGB-encoded, float files (EXR) as linear.
struct PlateImage {
  int width = 0, height = 0;
  std::vector<float> rgb;  // row-major, 3 per pixel
};

/// Reads a plate frame of any format OpenImageIO reads; InputError naming the file when it
/// cannot be read or is not width × height.
PlateImage read_plate(const std::filesystem::path& path, int width, int height);

/// The comp preview: the frame's premultiplied beauty over the plate (over linear mid grey
/// without one), in linear light, as an 8-bit sRGB PNG, written atomically.
void write_preview_png(const std::filesystem::path& path, const RenderedFrame& frame,
                       const PlateImage* plate);

/// One multi-channel EXR (channels and header in docs/render.md), written atomically.
/// Returns the file's size in bytes.
std::size_t write_frame_exr(const std::filesystem::path& path, const RenderedFrame& frame,
                            const ExrFrameInfo& info);

}  // namespace glovebake
