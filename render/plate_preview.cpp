// Plates and comp previews in libglovebake_render.so (OpenImageIO): a plate frame read as linear
// RGB, and the rendered hand laid over it (or over grey) as an sRGB PNG encoded in memory.

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <string>
#include <vector>

#include "render/render_module_api.h"
#include "render/srgb_png.h"

namespace glovebake {
namespace {

// 0, or 3 with the problem in *error (an input problem: the CLI names the file).
int decode_plate(const char* path, int width, int height, std::vector<float>& rgb,
                 std::string& error) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    error = OIIO::geterror();
    return 3;
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width != width || spec.height != height) {
    error = "the plate is " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
            ", the camera's image " + std::to_string(width) + "x" + std::to_string(height);
    return 3;
  }
  std::vector<float> pixels(std::size_t(width) * std::size_t(height) * std::size_t(spec.nchannels));
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data())) {
    error = in->geterror();
    return 3;
  }
  // Integer files (JPEG, PNG, DPX, TIFF) carry display-encoded colour; float files are linear.
  const bool encoded = !spec.format.is_floating_point();
  rgb.assign(std::size_t(width) * std::size_t(height) * 3, 0.0f);
  for (std::size_t p = 0; p < std::size_t(width) * std::size_t(height); ++p) {
    for (int c = 0; c < 3; ++c) {
      const float v =
          pixels[p * std::size_t(spec.nchannels) + std::size_t(std::min(c, spec.nchannels - 1))];
      rgb[3 * p + std::size_t(c)] = encoded ? srgb_to_linear(v) : v;
    }
  }
  return 0;
}

void encode_preview(const RenderedFrame& frame, const std::vector<float>* plate, const char* name,
                    std::vector<unsigned char>& png) {
  const std::size_t n = std::size_t(frame.width) * std::size_t(frame.height);
  std::vector<unsigned char> pixels(n * 3);
  constexpr float kGrey = 0.18f;  // linear mid grey where there is no plate
  for (int y = 0; y < frame.height; ++y) {
    for (int x = 0; x < frame.width; ++x) {
      const std::size_t p = std::size_t(y) * std::size_t(frame.width) + std::size_t(x);
      const RenderedFrame::Pixel* hand = frame.at(x, y);
      for (int c = 0; c < 3; ++c) {
        const float under = plate ? (*plate)[3 * p + std::size_t(c)] : kGrey;
        // Premultiplied "over", in linear light.
        const float over = hand ? hand->rgba[c] + (1.0f - hand->rgba[3]) * under : under;
        pixels[3 * p + std::size_t(c)] = srgb_byte(over);
      }
    }
  }
  encode_rgb_png(frame.width, frame.height, pixels, name, png);
}

}  // namespace
}  // namespace glovebake

extern "C" {

__attribute__((visibility("default"))) int glovebake_render_read_plate(const char* path, int width,
                                                                       int height,
                                                                       std::vector<float>* rgb,
                                                                       std::string* error) {
  try {
    return glovebake::decode_plate(path, width, height, *rgb, *error);
  } catch (const std::exception& e) {
    *error = e.what();
    return 3;
  }
}

__attribute__((visibility("default"))) int glovebake_render_encode_preview(
    const glovebake::RenderedFrame* frame, const std::vector<float>* plate, const char* name,
    std::vector<unsigned char>* png, std::string* error) {
  try {
    glovebake::encode_preview(*frame, plate, name, *png);
    return 0;
  } catch (const std::exception& e) {
    *error = e.what();
    return 4;
  }
}

}  // extern "C"
