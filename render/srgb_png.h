#pragma once
// Inside libglovebake_render.so: sRGB encoding and 8-bit PNGs encoded in memory (OpenImageIO),
// for the comp previews and the contact sheet.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace glovebake {

inline float srgb_to_linear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}
inline float linear_to_srgb(float c) {
  c = std::clamp(c, 0.0f, 1.0f);
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}
inline unsigned char srgb_byte(float linear) {
  return static_cast<unsigned char>(std::lround(255.0f * linear_to_srgb(linear)));
}

/// `rgb` (8-bit sRGB, row-major) as a PNG in `png`; throws std::runtime_error.
void encode_rgb_png(int width, int height, const std::vector<unsigned char>& rgb, const char* name,
                    std::vector<unsigned char>& png);

}  // namespace glovebake
