// The one translation unit that compiles tinygltf (with Draco decoding) and stb.
// Debian's libtinygltf.so is not linked: libdraco.so exports its own older tinygltf and stb
// symbols. stb is compiled static (file-local) here so it cannot collide with libdraco's copy.

#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_ENABLE_DRACO
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#include <tiny_gltf.h>
#pragma GCC diagnostic pop

#include "importers/reencode_as_png.h"

namespace glovebake::detail {
namespace {

void append_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(context);
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  out->insert(out->end(), bytes, bytes + size);
}

}  // namespace

bool reencode_as_png(const std::vector<std::uint8_t>& image, std::vector<std::uint8_t>& png) {
  int width = 0, height = 0, channels = 0;
  stbi_uc* pixels = stbi_load_from_memory(image.data(), static_cast<int>(image.size()), &width,
                                          &height, &channels, 0);
  if (pixels == nullptr) return false;
  png.clear();
  const int ok =
      stbi_write_png_to_func(append_bytes, &png, width, height, channels, pixels, width * channels);
  stbi_image_free(pixels);
  return ok != 0;
}

}  // namespace glovebake::detail
