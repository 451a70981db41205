#pragma once
// A take at a glance (`glovebake sheet`): evenly spaced rendered frames in a grid, each with its
// frame number and time, over a strip of the sensor curves with the frames marked.

#include <filesystem>
#include <string>
#include <vector>

#include "render/render_frame.h"

namespace glovebake {

struct SheetTile {
  RenderedFrame frame;  // drawn over mid grey
  std::string label;    // e.g. "frame 120  1.000 s"
  long take_frame = 0;  // where its mark goes on the strip
};

struct SheetCurve {
  std::string name;
  std::vector<float> values;  // per take frame, scaled to 0..1 (NaN: a gap)
};

struct ContactSheet {
  std::string title;
  int columns = 4;
  std::vector<SheetTile> tiles;  // all of one size
  std::vector<SheetCurve> curves;
  long take_frames = 0;
  std::filesystem::path font;  // TrueType file for the text (DejaVu Sans)
};

/// Draws the sheet as an 8-bit sRGB PNG, written atomically (OutputError when the font is
/// missing or the file cannot be written). In libglovebake_render.so, like the frames.
void write_contact_sheet(const std::filesystem::path& path, const ContactSheet& sheet);

}  // namespace glovebake
