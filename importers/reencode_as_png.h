#pragma once
// Internal to the exporter: image re-encoding through the stb copy compiled in tinygltf_impl.cpp.

#include <cstdint>
#include <vector>

namespace glovebake::detail {

/// Decodes any image stb reads (BMP, TGA, PSD, GIF, HDR, PNM, ...) and encodes it as PNG.
/// False when the bytes are not a readable image.
bool reencode_as_png(const std::vector<std::uint8_t>& image, std::vector<std::uint8_t>& png);

}  // namespace glovebake::detail
