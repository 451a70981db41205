#pragma once
// PNG plots (evaluate --plots): a plain description of a figure — panels with x/y series or
// horizontal grouped bars, axes, legend, titles — rasterised by our own anti-aliased line, dot
// and rectangle drawing, text by OpenImageIO with a TrueType font, written as an 8-bit RGB PNG.

#include <array>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace glovebake {

/// sRGB colour, components 0..1, written to the PNG as round(255 · c).
struct PlotColor {
  float r = 0.0f, g = 0.0f, b = 0.0f;
  friend bool operator==(const PlotColor&, const PlotColor&) = default;
};

enum class PlotMarker {
  none,
  dot,    // filled disc of marker_radius_px
  cross,  // "x" of half-size marker_radius_px, strokes 0.5 · marker_radius_px wide
  ring,   // circle outline, stroke 0.5 · marker_radius_px wide (the centre stays unpainted)
};

/// Points in data units, drawn in order: a polyline when line_width_px > 0 (a non-finite
/// coordinate breaks the line), a marker on every finite point when marker != none.
struct PlotSeries {
  std::string label;         // legend entry; empty: not listed
  std::vector<double> x, y;  // same size
  PlotColor color;
  double line_width_px = 0.0;
  PlotMarker marker = PlotMarker::none;
  double marker_radius_px = 5.0;
};

/// One group of horizontal bars: one value per category of the panel (NaN: no bar).
struct PlotBars {
  std::string label;
  PlotColor color;
  std::vector<double> values;
};

/// A vertical band across the plot area (x in data units), e.g. shading outside a range.
struct PlotBand {
  double x0 = 0.0, x1 = 0.0;
  PlotColor color;
};

struct PlotAxis {
  std::string label;
  // NaN: from the data (the series' finite points, the bars and 0), widened by 4 % each side.
  double min = std::numeric_limits<double>::quiet_NaN();
  double max = std::numeric_limits<double>::quiet_NaN();
};

enum class PlotLegend { none, best, top_left, top_right, bottom_left, bottom_right };

/// One axes box. Either series (x/y) or bars: bars run along x from 0, one row per category,
/// the categories listed top to bottom on the y axis (y.min / y.max are then ignored).
struct PlotPanel {
  /// Where, as fractions of the figure below its title: {left, top, right, bottom}, 0..1.
  std::array<double, 4> frame{0.0, 0.0, 1.0, 1.0};
  std::string title;
  PlotAxis x, y;
  std::vector<PlotBand> bands;
  std::vector<PlotSeries> series;  // drawn in order: later ones on top
  std::vector<std::string> categories;
  std::vector<PlotBars> bars;
  PlotLegend legend = PlotLegend::none;  // best: the corner covering the fewest data points
  int font_px = 14;                      // tick labels; titles and axis labels scale from it
};

/// DejaVu Sans (Debian fonts-dejavu-core).
inline constexpr const char* kDefaultPlotFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

struct Plot {
  int width_px = 1000, height_px = 700;
  std::string title;  // centred above the panels
  int title_px = 22;
  PlotColor background{1.0f, 1.0f, 1.0f};
  std::vector<PlotPanel> panels;
  std::filesystem::path font = kDefaultPlotFont;  // TrueType file for all text
};

/// Where things land, in pixels (x right, y down; pixel (i, j) covers [i, i+1) × [j, j+1)).
struct PanelLayout {
  double left = 0, top = 0, right = 0, bottom = 0;    // the plot area (inside the axes box)
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;  // resolved axis ranges (data units)
  /// Pixel position of data point (x, y).
  std::array<double, 2> to_pixel(double x, double y) const {
    return {left + (x - x_min) / (x_max - x_min) * (right - left),
            bottom - (y - y_min) / (y_max - y_min) * (bottom - top)};
  }
  /// Bars: the pixel rows [top, bottom) of bar `group` in category `category`.
  std::array<double, 2> bar_rows(int category, int group, int category_count,
                                 int group_count) const {
    const double band = (bottom - top) / (category_count > 1 ? category_count : 1);
    const double bar = band * 0.8 / (group_count > 1 ? group_count : 1);
    const double y0 = top + category * band + band * 0.1 + group * bar;
    return {y0, y0 + bar};
  }
};

/// The layout write_plot_png draws with, per panel (no font needed: text room is estimated).
std::vector<PanelLayout> plot_layout(const Plot& plot);

/// Both functions draw in a module loaded on first use (libglovebake_plot.so, the only part of
/// glovebake linked with OpenImageIO, whose dependencies take about a second to load), found
/// through $GLOVEBAKE_PLOT_MODULE, beside the installed program (../lib/glovebake/) or in the
/// build tree; OutputError when it cannot be loaded. The module renders and encodes in memory;
/// the file is written by the calling program (its AtomicFile, interrupt clean-up included).
///
/// Renders `plot` and writes it to `path` as PNG, atomically (encoded in memory, then written
/// through a temporary beside `path` and renamed).
/// Throws OutputError when the font is missing ("install fonts-dejavu-core") or the file cannot
/// be written (e.g. a missing folder: then nothing is left behind).
/// Preconditions (asserts): sizes > 0, series x/y of equal size, bars one value per category.
void write_plot_png(const std::filesystem::path& path, const Plot& plot);

}  // namespace glovebake
