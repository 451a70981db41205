// The contact sheet of libglovebake_render.so (OpenImageIO): tiles, labels and the sensor strip
// drawn into one image and encoded as PNG in memory.

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <string>
#include <vector>

#include "render/contact_sheet.h"
#include "render/render_module_api.h"
#include "render/srgb_png.h"

namespace glovebake {
namespace {

constexpr int kGap = 12, kLabel = 24, kTitle = 40, kStrip = 200;
constexpr float kBackground = 0.06f, kTileGrey = 0.18f;

// A colour per curve, spread around the hue circle (linear RGB).
void curve_colour(std::size_t i, std::size_t n, float out[3]) {
  const float h = 6.0f * float(i) / float(std::max<std::size_t>(n, 1));
  for (int c = 0; c < 3; ++c) {
    const float k = std::fmod(h + 4.0f - 2.0f * float(c), 6.0f);
    const float v = 1.0f - std::clamp(std::min(k, 4.0f - k), 0.0f, 1.0f);
    out[c] = 0.08f + 0.8f * v;
  }
}

void draw(const ContactSheet& sheet, const char* name, std::vector<unsigned char>& png) {
  if (sheet.tiles.empty()) throw std::runtime_error("a contact sheet needs frames");
  const int tw = sheet.tiles[0].frame.width, th = sheet.tiles[0].frame.height;
  const int columns = std::max(1, std::min(sheet.columns, int(sheet.tiles.size())));
  const int rows = (int(sheet.tiles.size()) + columns - 1) / columns;
  const int width = kGap + columns * (tw + kGap);
  const int strip_top = kTitle + rows * (th + kLabel + kGap) + kGap;
  const int height = strip_top + kStrip + kGap;
  OIIO::ImageBuf canvas(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::FLOAT));
  const float background[3] = {kBackground, kBackground, kBackground};
  OIIO::ImageBufAlgo::fill(canvas, background);
  const std::string font = sheet.font.string();
  const float white[3] = {0.9f, 0.9f, 0.9f}, grey[3] = {0.35f, 0.35f, 0.35f};
  const auto text = [&](int x, int y, const std::string& s, int size) {
    if (!OIIO::ImageBufAlgo::render_text(canvas, x, y, s, size, font, white))
      throw std::runtime_error("drawing text with " + font + ": " + canvas.geterror());
  };
  text(kGap, kTitle - 12, sheet.title, 22);
  for (std::size_t i = 0; i < sheet.tiles.size(); ++i) {
    const SheetTile& tile = sheet.tiles[i];
    const int x0 = kGap + int(i % std::size_t(columns)) * (tw + kGap);
    const int y0 = kTitle + int(i / std::size_t(columns)) * (th + kLabel + kGap);
    for (int y = 0; y < th; ++y) {
      for (int x = 0; x < tw; ++x) {
        const RenderedFrame::Pixel* p = tile.frame.at(x, y);
        float rgb[3];
        for (int c = 0; c < 3; ++c)
          rgb[c] = p ? p->rgba[c] + (1 - p->rgba[3]) * kTileGrey : kTileGrey;
        canvas.setpixel(x0 + x, y0 + y, rgb);
      }
    }
    text(x0 + 4, y0 + th + kLabel - 6, std::to_string(i + 1) + "  " + tile.label, 15);
  }
  // The strip: every curve over the take, a mark (and the tile's number) at each tile's frame.
  const int sx0 = kGap, sx1 = width - kGap, sy0 = strip_top, sy1 = strip_top + kStrip;
  const float frame_span = float(std::max<long>(1, sheet.take_frames - 1));
  const auto x_of = [&](long f) {
    return sx0 + int(std::lround(float(f) / frame_span * float(sx1 - sx0)));
  };
  OIIO::ImageBufAlgo::render_box(canvas, sx0, sy0, sx1, sy1, grey);
  for (std::size_t i = 0; i < sheet.tiles.size(); ++i) {
    const int x = x_of(sheet.tiles[i].take_frame);
    OIIO::ImageBufAlgo::render_line(canvas, x, sy0, x, sy1, grey);
    const bool at_right_edge = x + 24 > sx1;
    text(at_right_edge ? x - 18 : x + 3, sy0 + 16, std::to_string(i + 1), 13);
  }
  for (std::size_t k = 0; k < sheet.curves.size(); ++k) {
    float colour[3];
    curve_colour(k, sheet.curves.size(), colour);
    const std::vector<float>& v = sheet.curves[k].values;
    for (std::size_t f = 1; f < v.size(); ++f) {
      if (!std::isfinite(v[f - 1]) || !std::isfinite(v[f])) continue;
      const auto y_of = [&](float value) {
        return sy1 - 4 - int(std::lround(std::clamp(value, 0.0f, 1.0f) * float(kStrip - 8)));
      };
      OIIO::ImageBufAlgo::render_line(canvas, x_of(long(f - 1)), y_of(v[f - 1]), x_of(long(f)),
                                      y_of(v[f]), colour);
    }
  }
  std::vector<unsigned char> pixels(std::size_t(width) * std::size_t(height) * 3);
  std::vector<float> row(std::size_t(width) * 3);
  for (int y = 0; y < height; ++y) {
    canvas.get_pixels(OIIO::ROI(0, width, y, y + 1), OIIO::TypeDesc::FLOAT, row.data());
    for (std::size_t i = 0; i < row.size(); ++i)
      pixels[std::size_t(y) * row.size() + i] = srgb_byte(row[i]);
  }
  encode_rgb_png(width, height, pixels, name, png);
}

}  // namespace
}  // namespace glovebake

extern "C" {

__attribute__((visibility("default"))) int glovebake_render_encode_sheet(
    const glovebake::ContactSheet* sheet, const char* name, std::vector<unsigned char>* png,
    std::string* error) {
  try {
    glovebake::draw(*sheet, name, *png);
    return 0;
  } catch (const std::exception& e) {
    *error = e.what();
    return 4;
  }
}

}  // extern "C"
