// The PNG plot writer: read back with OpenImageIO, data land on the pixels the layout says.

#include "plot/write_plot.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "core/errors.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using testing::TempDir;

struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<unsigned char> pixels;
  std::array<int, 3> at(double x, double y) const {  // the pixel containing point (x, y)
    const int i = int(std::floor(x)), j = int(std::floor(y));
    const std::size_t k = (std::size_t(j) * width + i) * channels;
    return {pixels[k], pixels[k + 1], pixels[k + 2]};
  }
};

Image read_png(const std::filesystem::path& path) {
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) {
    ADD_FAILURE() << "cannot open " << path << ": " << OIIO::geterror();
    return {};
  }
  Image image;
  const OIIO::ImageSpec& spec = in->spec();
  image.width = spec.width;
  image.height = spec.height;
  image.channels = spec.nchannels;
  EXPECT_EQ(in->format_name(), std::string("png"));
  image.pixels.resize(std::size_t(spec.width) * spec.height * spec.nchannels);
  EXPECT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, image.pixels.data()));
  return image;
}

std::array<int, 3> rgb8(PlotColor c) {
  return {int(std::lround(c.r * 255)), int(std::lround(c.g * 255)), int(std::lround(c.b * 255))};
}

constexpr PlotColor kRed{0.9f, 0.1f, 0.1f};
constexpr PlotColor kBlue{0.1f, 0.2f, 0.8f};
constexpr PlotColor kGreen{0.0f, 0.6f, 0.3f};
const std::array<int, 3> kWhite8{255, 255, 255};

// x 0..10, y 0..1, no legend: a blue line at y = 0.25, a red dot at (5, 0.5), a green cross at
// (7, 0.75), a green ring at (3, 0.75).
Plot test_plot() {
  Plot plot;
  plot.width_px = 480;
  plot.height_px = 320;
  plot.title = "known answers";
  PlotPanel panel;
  panel.x = {"x label", 0.0, 10.0};
  panel.y = {"y label", 0.0, 1.0};
  PlotSeries line;
  line.x = {0.0, 10.0};
  line.y = {0.25, 0.25};
  line.color = kBlue;
  line.line_width_px = 3.0;
  PlotSeries dot;
  dot.x = {5.0};
  dot.y = {0.5};
  dot.color = kRed;
  dot.marker = PlotMarker::dot;
  dot.marker_radius_px = 6.0;
  PlotSeries cross = dot, ring = dot;
  cross.x = {7.0};
  cross.y = {0.75};
  cross.color = kGreen;
  cross.marker = PlotMarker::cross;
  ring.x = {3.0};
  ring.y = {0.75};
  ring.color = kGreen;
  ring.marker = PlotMarker::ring;
  panel.series = {line, dot, cross, ring};
  plot.panels = {panel};
  return plot;
}

TEST(WritePlot, SeriesLandWhereTheLayoutMapsThem) {
  TempDir dir;
  const Plot plot = test_plot();
  write_plot_png(dir / "p.png", plot);
  const Image image = read_png(dir / "p.png");
  ASSERT_EQ(image.width, 480);
  ASSERT_EQ(image.height, 320);
  ASSERT_EQ(image.channels, 3);

  const std::vector<PanelLayout> layout = plot_layout(plot);
  ASSERT_EQ(layout.size(), 1u);
  const PanelLayout& L = layout[0];
  EXPECT_EQ(L.x_min, 0.0);  // given ranges are kept
  EXPECT_EQ(L.x_max, 10.0);
  EXPECT_GT(L.left, 0.0);
  EXPECT_LT(L.right, 480.0);
  EXPECT_LT(L.left + 200, L.right);
  // The ends of the axes are the plot area's edges.
  EXPECT_DOUBLE_EQ(L.to_pixel(0.0, 0.0)[0], L.left);
  EXPECT_DOUBLE_EQ(L.to_pixel(0.0, 0.0)[1], L.bottom);
  EXPECT_DOUBLE_EQ(L.to_pixel(10.0, 1.0)[0], L.right);
  EXPECT_DOUBLE_EQ(L.to_pixel(10.0, 1.0)[1], L.top);

  const auto at = [&](double x, double y) {
    const auto p = L.to_pixel(x, y);
    return image.at(p[0], p[1]);
  };
  EXPECT_EQ(at(5.0, 0.5), rgb8(kRed));    // dot centre
  EXPECT_EQ(at(1.5, 0.25), rgb8(kBlue));  // on the line, between grid lines
  EXPECT_EQ(at(8.5, 0.25), rgb8(kBlue));
  EXPECT_EQ(at(7.0, 0.75), rgb8(kGreen));  // cross centre
  EXPECT_NE(at(3.0, 0.75), rgb8(kGreen));  // a ring leaves its centre ...
  const auto ring_edge = L.to_pixel(3.0, 0.75);
  EXPECT_EQ(image.at(ring_edge[0] + 6.0, ring_edge[1] + 0.5), rgb8(kGreen));  // ... and draws at r
  // Away from every series and grid line: background; 9 px below the dot (radius 6, halo
  // 1.2): background.
  EXPECT_EQ(at(8.7, 0.9), kWhite8);
  const auto dot = L.to_pixel(5.0, 0.5);
  EXPECT_EQ(image.at(dot[0], dot[1] + 9.5), kWhite8);
  // The line is 3 px wide: 4 px above it is background.
  const auto on_line = L.to_pixel(1.5, 0.25);
  EXPECT_EQ(image.at(on_line[0], on_line[1] - 4.0), kWhite8);
  // Outside the plot area the line is clipped.
  EXPECT_EQ(image.at(L.left - 20.0, on_line[1]), kWhite8);
}

TEST(WritePlot, TitleAndLabelsAreDrawn) {
  TempDir dir;
  Plot plot = test_plot();
  write_plot_png(dir / "labelled.png", plot);
  plot.title = "";
  plot.panels[0].x.label = "";
  write_plot_png(dir / "bare.png", plot);
  const Image labelled = read_png(dir / "labelled.png"), bare = read_png(dir / "bare.png");
  const auto dark_in = [](const Image& image, int x0, int y0, int x1, int y1) {
    int count = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) count += image.at(x, y)[0] < 100;
    return count;
  };
  // The title band holds text only when there is a title.
  EXPECT_GT(dark_in(labelled, 0, 0, 480, 30), 50);
  EXPECT_EQ(dark_in(bare, 0, 0, 480, 8), 0);
  // Below the x tick labels (1.2 font sizes under the axes box): the x label, if any.
  const PanelLayout with = plot_layout(test_plot())[0], without = plot_layout(plot)[0];
  EXPECT_GT(dark_in(labelled, int(with.left), int(with.bottom) + 26, int(with.right), 320), 20);
  EXPECT_EQ(dark_in(bare, int(without.left), int(without.bottom) + 26, int(without.right), 320), 0);
  // Tick labels left of the plot area, the rotated y label at the left edge.
  EXPECT_GT(dark_in(bare, int(without.left) - 40, int(without.top), int(without.left) - 6,
                    int(without.bottom)),
            20);
  EXPECT_GT(dark_in(bare, 0, int(without.top), 22, int(without.bottom)), 20);
}

TEST(WritePlot, AutomaticRangesCoverTheData) {
  Plot plot;
  PlotPanel panel;
  PlotSeries s;
  s.x = {-3.0, 2.0, NAN, 7.0};
  s.y = {0.9, 0.7, 100.0, 0.95};  // the NaN x hides its y
  s.line_width_px = 1.0;
  panel.series = {s};
  plot.panels = {panel};
  const PanelLayout L = plot_layout(plot)[0];
  EXPECT_LT(L.x_min, -3.0);
  EXPECT_GT(L.x_max, 7.0);
  EXPECT_NEAR(L.x_min, -3.0 - 0.4, 1e-12);  // 4 % of the span each side
  EXPECT_LT(L.y_min, 0.7);
  EXPECT_GT(L.y_max, 0.95);
  EXPECT_LT(L.y_max, 1.0);
}

TEST(WritePlot, BarsRunFromZeroPerCategory) {
  TempDir dir;
  Plot plot;
  plot.width_px = 500;
  plot.height_px = 300;
  PlotPanel panel;
  panel.categories = {"first", "second_long_name"};
  panel.bars = {{"a", kRed, {4.0, 8.0}}, {"b", kBlue, {2.0, NAN}}};
  panel.legend = PlotLegend::best;
  plot.panels = {panel};
  write_plot_png(dir / "bars.png", plot);
  const Image image = read_png(dir / "bars.png");
  const PanelLayout L = plot_layout(plot)[0];
  EXPECT_EQ(L.x_min, 0.0);
  EXPECT_GT(L.x_max, 8.0);
  const auto bar_pixel = [&](int category, int group, double x) {
    const auto rows = L.bar_rows(category, group, 2, 2);
    return image.at(L.to_pixel(x, 0)[0], 0.5 * (rows[0] + rows[1]));
  };
  EXPECT_EQ(bar_pixel(0, 0, 2.0), rgb8(kRed));   // inside bar a of "first" (0..4)
  EXPECT_EQ(bar_pixel(0, 1, 1.0), rgb8(kBlue));  // inside bar b of "first" (0..2)
  EXPECT_EQ(bar_pixel(0, 1, 3.3), kWhite8);      // beyond its end
  EXPECT_EQ(bar_pixel(1, 0, 7.0), rgb8(kRed));
  EXPECT_EQ(bar_pixel(1, 1, 0.9), kWhite8);  // NaN: no bar
  EXPECT_GT(L.left, 100.0);                  // room for "second_long_name" left of the plot area
}

TEST(WritePlot, MissingFolderIsAnOutputErrorAndLeavesNothing) {
  TempDir dir;
  EXPECT_THROW(write_plot_png(dir / "missing" / "p.png", test_plot()), OutputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "missing"));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(WritePlot, MissingFontIsAnOutputErrorNamingThePackage) {
  TempDir dir;
  Plot plot = test_plot();
  plot.font = dir / "no-such-font.ttf";
  try {
    write_plot_png(dir / "p.png", plot);
    ADD_FAILURE() << "expected OutputError";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("fonts-dejavu-core"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(WritePlot, SamePlotSameBytesAndOverwrite) {
  TempDir dir;
  write_plot_png(dir / "a.png", test_plot());
  write_plot_png(dir / "b.png", test_plot());
  EXPECT_EQ(testing::read_text(dir / "a.png"), testing::read_text(dir / "b.png"));
  Plot other = test_plot();
  other.width_px = 300;
  write_plot_png(dir / "a.png", other);  // replaces the file, no temporary left
  EXPECT_EQ(read_png(dir / "a.png").width, 300);
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    files += entry.is_regular_file();
  EXPECT_EQ(files, 2u);
}

}  // namespace
}  // namespace glovebake
