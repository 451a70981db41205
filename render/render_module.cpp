// HandRenderer and write_frame_exr for the program: forwarded to libglovebake_render.so
// (Embree and OpenImageIO), loaded on first use so that no other command pays their start-up.
// The module traces and encodes; the file is written here, by the program's own AtomicFile.

#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/load_module.h"
#include "render/contact_sheet.h"
#include "render/cryptomatte.h"
#include "render/render_frame.h"
#include "render/render_module_api.h"

namespace glovebake {
namespace {

struct Module {
  RenderOpenFn open = nullptr;
  RenderTraceFn trace = nullptr;
  RenderCloseFn close = nullptr;
  RenderEncodeExrFn encode_exr = nullptr;
  RenderReadPlateFn read_plate = nullptr;
  RenderEncodePreviewFn encode_preview = nullptr;
  RenderEncodeSheetFn encode_sheet = nullptr;
  std::string problem;
};

const Module& render_module() {
  static const Module module = [] {
    const LoadedModule loaded =
        load_module("render", "GLOVEBAKE_RENDER_MODULE", GLOVEBAKE_BUILD_RENDER_MODULE,
                    {"glovebake_render_open", "glovebake_render_trace", "glovebake_render_close",
                     "glovebake_render_encode_exr", "glovebake_render_read_plate",
                     "glovebake_render_encode_preview", "glovebake_render_encode_sheet"});
    Module m;
    m.problem = loaded.problem;
    m.open = reinterpret_cast<RenderOpenFn>(module_symbol(loaded, "glovebake_render_open"));
    m.trace = reinterpret_cast<RenderTraceFn>(module_symbol(loaded, "glovebake_render_trace"));
    m.close = reinterpret_cast<RenderCloseFn>(module_symbol(loaded, "glovebake_render_close"));
    m.encode_exr =
        reinterpret_cast<RenderEncodeExrFn>(module_symbol(loaded, "glovebake_render_encode_exr"));
    m.read_plate =
        reinterpret_cast<RenderReadPlateFn>(module_symbol(loaded, "glovebake_render_read_plate"));
    m.encode_preview = reinterpret_cast<RenderEncodePreviewFn>(
        module_symbol(loaded, "glovebake_render_encode_preview"));
    m.encode_sheet = reinterpret_cast<RenderEncodeSheetFn>(
        module_symbol(loaded, "glovebake_render_encode_sheet"));
    return m;
  }();
  return module;
}

const Module& loaded_module(const std::string& output) {
  const Module& m = render_module();
  if (!m.open)
    throw OutputError(output.empty() ? "libglovebake_render.so" : output,
                      "cannot load the rendering module: tried " + m.problem);
  return m;
}

// fps as a rational (EXR's framesPerSecond): the NTSC rates exactly, others to 1/1000.
std::pair<int, int> rational_fps(double fps) {
  for (int base : {24, 30, 48, 60, 120})
    if (std::abs(fps - base * 1000.0 / 1001.0) < 1e-6) return {base * 1000, 1001};
  const long numerator = std::lround(fps * 1000.0);
  const long divisor = std::gcd(numerator, 1000L);
  return {int(numerator / divisor), int(1000 / divisor)};
}

}  // namespace

HandRenderer::HandRenderer(const HandScene& scene) {
  if (scene.meshes.size() != scene.segment_names.size())
    throw std::invalid_argument("HandRenderer: one name per segment mesh");
  if (scene.settings.samples_per_pixel < 1)
    throw std::invalid_argument("HandRenderer: at least one sample per pixel");
  const Module& m = loaded_module("");
  RenderModuleScene in;
  in.scene = &scene;
  for (const std::string& name : scene.segment_names) in.crypto_ids.push_back(cryptomatte_id(name));
  std::string error;
  if (m.open(&in, &state_, &error) != 0) throw std::runtime_error(error);
}

HandRenderer::~HandRenderer() {
  if (state_) render_module().close(state_);
}

RenderedFrame HandRenderer::render(const FramePoses& poses) const {
  RenderedFrame frame;
  std::string error;
  if (render_module().trace(state_, &poses, &frame, &error) != 0) throw std::runtime_error(error);
  return frame;
}

PlateImage read_plate(const std::filesystem::path& path, int width, int height) {
  const Module& m = loaded_module("");
  PlateImage plate;
  plate.width = width;
  plate.height = height;
  std::string error;
  if (m.read_plate(path.c_str(), width, height, &plate.rgb, &error) != 0) {
    const std::string prefix = path.string() + ": ";
    throw InputError(path.string(), "",
                     error.rfind(prefix, 0) == 0 ? error.substr(prefix.size()) : error);
  }
  return plate;
}

void write_preview_png(const std::filesystem::path& path, const RenderedFrame& frame,
                       const PlateImage* plate) {
  const Module& m = loaded_module(path.string());
  std::vector<unsigned char> png;
  std::string error;
  if (m.encode_preview(&frame, plate ? &plate->rgb : nullptr, path.filename().c_str(), &png,
                       &error) != 0)
    throw OutputError(path.string(), "cannot encode the preview: " + error);
  AtomicFile file(path, true);
  file.stream().write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
  file.commit();
}

void write_contact_sheet(const std::filesystem::path& path, const ContactSheet& sheet) {
  const Module& m = loaded_module(path.string());
  std::error_code ec;
  if (!std::filesystem::is_regular_file(sheet.font, ec))
    throw OutputError(path.string(), "font " + sheet.font.string() +
                                         " is missing (Debian: apt-get install fonts-dejavu-core)");
  std::vector<unsigned char> png;
  std::string error;
  if (m.encode_sheet(&sheet, path.filename().c_str(), &png, &error) != 0)
    throw OutputError(path.string(), "cannot draw the contact sheet: " + error);
  AtomicFile file(path, true);
  file.stream().write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
  file.commit();
}

std::size_t write_frame_exr(const std::filesystem::path& path, const RenderedFrame& frame,
                            const ExrFrameInfo& info) {
  const Module& m = loaded_module(path.string());
  ExrHeader header;
  std::tie(header.fps_numerator, header.fps_denominator) = rational_fps(info.fps);
  const CryptomatteHeader crypto = cryptomatte_header("CryptoSegment", info.segment_names);
  header.strings = crypto.attributes;
  header.strings.emplace_back("glovebake/take", info.take);
  header.strings.emplace_back(
      "glovebake/passes",
      "RGBA premultiplied linear Rec.709; Z camera depth (m, +inf: no surface); N camera-space "
      "normal (x right, y down, z forward); forward/backward: pixels to the next/previous "
      "frame's position, u right, v up; CryptoSegment: segment names (manifest)");
  header.ints.emplace_back("glovebake/frame", int(info.frame));
  header.ints.emplace_back("glovebake/samples_per_pixel", info.samples_per_pixel);
  header.floats.push_back({"glovebake/time_s", {float(info.time_s)}});
  const StudioCamera& c = info.camera;
  header.floats.push_back({"glovebake/camera_intrinsics",
                           {float(c.fx), float(c.fy), float(c.cx), float(c.cy), float(c.k1),
                            float(c.k2), float(c.p1), float(c.p2), float(c.k3)}});
  const Eigen::Matrix3d r = c.world_to_camera.rotation.toRotationMatrix();
  std::vector<float> world_to_camera;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) world_to_camera.push_back(float(r(row, col)));
    world_to_camera.push_back(float(c.world_to_camera.translation_mm[row]));
  }
  header.floats.push_back({"glovebake/world_to_camera_mm", world_to_camera});
  std::vector<unsigned char> bytes;
  std::string error;
  const int status = m.encode_exr(&frame, &header, path.filename().c_str(), &bytes, &error);
  if (status != 0) throw OutputError(path.string(), "cannot encode the EXR: " + error);
  AtomicFile file(path, true);
  file.stream().write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  file.commit();
  return bytes.size();
}

}  // namespace glovebake
