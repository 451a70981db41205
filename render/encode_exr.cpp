// The EXR encoder of libglovebake_render.so (OpenImageIO): one multi-channel scanline file per
// frame, encoded in memory (the program writes it atomically).

#include <Imath/half.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstring>
#include <exception>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "render/render_module_api.h"

namespace glovebake {
namespace {

struct Channel {
  std::string name;
  OIIO::TypeDesc type;
};

// Channel order in memory; OIIO and the file sort them their own way on disk.
std::vector<Channel> channels() {
  std::vector<Channel> list = {
      {"R", OIIO::TypeDesc::HALF},           {"G", OIIO::TypeDesc::HALF},
      {"B", OIIO::TypeDesc::HALF},           {"A", OIIO::TypeDesc::HALF},
      {"Z", OIIO::TypeDesc::FLOAT},          {"N.x", OIIO::TypeDesc::HALF},
      {"N.y", OIIO::TypeDesc::HALF},         {"N.z", OIIO::TypeDesc::HALF},
      {"forward.u", OIIO::TypeDesc::FLOAT},  {"forward.v", OIIO::TypeDesc::FLOAT},
      {"backward.u", OIIO::TypeDesc::FLOAT}, {"backward.v", OIIO::TypeDesc::FLOAT}};
  for (int layer = 0; layer < RenderedFrame::kCryptoRanks / 2; ++layer) {
    const std::string name = std::string("CryptoSegment0") + char('0' + layer) + ".";
    for (const char* c : {"R", "G", "B", "A"}) list.push_back({name + c, OIIO::TypeDesc::FLOAT});
  }
  return list;
}

// One pixel's values in channels() order, each in its channel's type (native: OpenImageIO
// passes them on without converting).
std::size_t pixel_bytes(const std::vector<Channel>& list) {
  std::size_t bytes = 0;
  for (const Channel& c : list) bytes += c.type.size();
  return bytes;
}
unsigned char* put(float value, OIIO::TypeDesc type, unsigned char* out) {
  if (type == OIIO::TypeDesc::HALF) {
    const Imath::half h(value);
    std::memcpy(out, &h, sizeof h);
    return out + sizeof h;
  }
  std::memcpy(out, &value, sizeof value);
  return out + sizeof value;
}
void put(const RenderedFrame::Pixel& p, const std::vector<Channel>& list, unsigned char* out) {
  float values[24];
  float* v = values;
  for (int i = 0; i < 4; ++i) *v++ = p.rgba[i];
  *v++ = p.depth_m;
  for (int i = 0; i < 3; ++i) *v++ = p.normal[i];
  for (int i = 0; i < 2; ++i) *v++ = p.forward[i];
  for (int i = 0; i < 2; ++i) *v++ = p.backward[i];
  for (int i = 0; i < 2 * RenderedFrame::kCryptoRanks; ++i) *v++ = p.crypto[i];
  for (std::size_t c = 0; c < list.size(); ++c) out = put(values[c], list[c].type, out);
}

void encode(const RenderedFrame& frame, const ExrHeader& header, const char* name,
            std::vector<unsigned char>& bytes) {
  const std::vector<Channel> list = channels();
  OIIO::ImageSpec spec(frame.width, frame.height, int(list.size()), OIIO::TypeDesc::HALF);
  spec.channelnames.clear();
  for (const Channel& c : list) {
    spec.channelnames.push_back(c.name);
    spec.channelformats.push_back(c.type);
  }
  spec.alpha_channel = 3;
  spec.z_channel = 4;
  spec.attribute("compression", "zip:1");
  spec.attribute("oiio:ColorSpace", "Linear");
  const int fps[2] = {header.fps_numerator, header.fps_denominator};
  if (fps[0] > 0) spec.attribute("FramesPerSecond", OIIO::TypeRational, fps);
  for (const auto& [key, value] : header.strings) spec.attribute(key, value);
  for (const auto& [key, value] : header.ints) spec.attribute(key, value);
  for (const auto& [key, values] : header.floats)
    spec.attribute(key, OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, int(values.size())), values.data());
  OIIO::Filesystem::IOVecOutput memory(bytes);
  OIIO::Filesystem::IOProxy* proxy = &memory;
  spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
  // OpenEXR compresses a strip's blocks on its own thread pool: every core.
  OIIO::attribute("exr_threads", int(std::max(1u, std::thread::hardware_concurrency())));
  auto out = OIIO::ImageOutput::create("exr");
  if (!out || !out->supports("ioproxy"))
    throw std::runtime_error("OpenImageIO cannot encode EXR in memory");
  if (!out->open(name, spec)) throw std::runtime_error(out->geterror());
  // Strips of rows: the whole frame's 24 float channels would be ~200 MB at 1080p, and a strip
  // of several compression blocks lets OpenEXR compress them on every core.
  constexpr int kStrip = 64;
  const std::size_t pixel_size = pixel_bytes(list);
  const std::size_t row_bytes = std::size_t(frame.width) * pixel_size;
  std::vector<unsigned char> strip(row_bytes * kStrip), background(pixel_size);
  RenderedFrame::Pixel empty;
  empty.depth_m = std::numeric_limits<float>::infinity();
  put(empty, list, background.data());
  for (int y0 = 0; y0 < frame.height; y0 += kStrip) {
    const int y1 = std::min(frame.height, y0 + kStrip);
    for (int y = y0; y < y1; ++y) {
      unsigned char* row = &strip[std::size_t(y - y0) * row_bytes];
      for (int x = 0; x < frame.width; ++x) {
        const RenderedFrame::Pixel* p = frame.at(x, y);
        if (p)
          put(*p, list, row + std::size_t(x) * pixel_size);
        else
          std::memcpy(row + std::size_t(x) * pixel_size, background.data(), pixel_size);
      }
    }
    if (!out->write_scanlines(y0, y1, 0, OIIO::TypeUnknown, strip.data()))
      throw std::runtime_error(out->geterror());
  }
  if (!out->close()) throw std::runtime_error(out->geterror());
}

}  // namespace
}  // namespace glovebake

extern "C" {

__attribute__((visibility("default"))) int glovebake_render_encode_exr(
    const glovebake::RenderedFrame* frame, const glovebake::ExrHeader* header, const char* name,
    std::vector<unsigned char>* bytes, std::string* error) {
  try {
    glovebake::encode(*frame, *header, name, *bytes);
    return 0;
  } catch (const std::exception& e) {
    *error = e.what();
    return 4;
  }
}

}  // extern "C"
