#include "render/srgb_png.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <stdexcept>

namespace glovebake {

void encode_rgb_png(int width, int height, const std::vector<unsigned char>& rgb, const char* name,
                    std::vector<unsigned char>& png) {
  OIIO::Filesystem::IOVecOutput memory(png);
  OIIO::Filesystem::IOProxy* proxy = &memory;
  OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
  spec.attribute("oiio:ColorSpace", "sRGB");
  auto out = OIIO::ImageOutput::create("png");
  if (!out || !out->supports("ioproxy"))
    throw std::runtime_error("OpenImageIO cannot encode PNG in memory");
  if (!out->open(name, spec) || !out->write_image(OIIO::TypeDesc::UINT8, rgb.data()) ||
      !out->close())
    throw std::runtime_error(out->geterror());
}

}  // namespace glovebake
