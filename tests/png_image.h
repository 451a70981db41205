#pragma once
// A PNG as 8-bit pixels, read with OpenImageIO: what the tests of pictures (plots, the viewer's
// screenshots) compare. Test targets that include it link OpenImageIO.

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <vector>

namespace glovebake::testing {

struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<unsigned char> pixels;
  /// The RGB of the pixel at (x, y), pixel units from the top left.
  std::array<int, 3> at(double x, double y) const {
    const std::size_t k =
        (std::size_t(std::floor(y)) * width + std::size_t(std::floor(x))) * channels;
    return {pixels[k], pixels[k + 1], pixels[k + 2]};
  }
};

/// The image in `path`; an empty image and a test failure when it cannot be read.
inline Image read_png(const std::filesystem::path& path) {
  Image image;
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) {
    ADD_FAILURE() << "cannot open " << path;
    return image;
  }
  const OIIO::ImageSpec& spec = in->spec();
  image.width = spec.width;
  image.height = spec.height;
  image.channels = spec.nchannels;
  image.pixels.resize(std::size_t(spec.width) * spec.height * spec.nchannels);
  EXPECT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, image.pixels.data()));
  return image;
}

}  // namespace glovebake::testing
