#pragma once
// The entry points of libglovebake_render.so (internal: render_module.cpp loads them).

#include <string>
#include <vector>

#include "render/contact_sheet.h"
#include "render/render_frame.h"

namespace glovebake {

struct RenderModuleScene {
  const HandScene* scene = nullptr;
  std::vector<float> crypto_ids;  // cryptomatte_id of each segment's name
};

/// The EXR's header attributes besides the channels, as strings, ints and floats.
struct ExrHeader {
  std::vector<std::pair<std::string, std::string>> strings;
  std::vector<std::pair<std::string, int>> ints;
  std::vector<std::pair<std::string, std::vector<float>>> floats;
  int fps_numerator = 0, fps_denominator = 1;
};

// 0: done; else *error says why (4: an output problem).
using RenderOpenFn = int (*)(const RenderModuleScene*, void**, std::string*);
using RenderTraceFn = int (*)(void*, const FramePoses*, RenderedFrame*, std::string*);
using RenderCloseFn = void (*)(void*);
using RenderEncodeExrFn = int (*)(const RenderedFrame*, const ExrHeader*, const char* name,
                                  std::vector<unsigned char>*, std::string*);
// 3: the plate cannot be read or has the wrong size.
using RenderReadPlateFn = int (*)(const char* path, int width, int height, std::vector<float>*,
                                  std::string*);
using RenderEncodeSheetFn = int (*)(const ContactSheet*, const char* name,
                                    std::vector<unsigned char>*, std::string*);
using RenderEncodePreviewFn = int (*)(const RenderedFrame*, const std::vector<float>* plate,
                                      const char* name, std::vector<unsigned char>*, std::string*);

}  // namespace glovebake
