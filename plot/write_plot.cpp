#include "plot/write_plot.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "core/errors.h"

namespace glovebake {
namespace {

constexpr double kPad = 0.04;     // auto ranges: 4 % of the span each side
constexpr double kCharEm = 0.62;  // DejaVu Sans: digits 0.636 em, lowercase ~0.6 em
constexpr double kTickGap = 6.0;  // px between the axes box and tick labels
constexpr PlotColor kAxisColor{0.25f, 0.25f, 0.25f};
constexpr PlotColor kGridColor{0.89f, 0.89f, 0.89f};
constexpr PlotColor kTextColor{0.1f, 0.1f, 0.1f};
constexpr PlotColor kWhite{1.0f, 1.0f, 1.0f};

bool finite(double v) { return std::isfinite(v); }

// ---- ranges and ticks ----------------------------------------------------------------------

struct Range {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!finite(v)) return;
    min = std::min(min, v);
    max = std::max(max, v);
  }
  bool empty() const { return !(min <= max); }
};

// Given bounds win; missing ones come from the data, padded.
std::array<double, 2> resolve(const PlotAxis& axis, Range data, bool from_zero) {
  if (data.empty()) data = {0.0, 1.0};
  if (data.max == data.min) {
    const double d = data.min == 0.0 ? 0.5 : 0.05 * std::abs(data.min);
    data.min -= d;
    data.max += d;
  }
  const double pad = kPad * (data.max - data.min);
  double lo = finite(axis.min) ? axis.min : (from_zero && data.min == 0.0 ? 0.0 : data.min - pad);
  double hi = finite(axis.max) ? axis.max : data.max + pad;
  if (!(hi > lo)) hi = lo + 1.0;
  return {lo, hi};
}

struct Ticks {
  std::vector<double> values;
  std::vector<std::string> labels;
};

// 1, 2, 5 × 10^k steps giving about `target` ticks (Heckbert's nice numbers).
Ticks nice_ticks(double lo, double hi, int target) {
  const double raw = (hi - lo) / std::max(target, 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / magnitude;
  const double step = (f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0) * magnitude;
  const int decimals = std::max(0, -int(std::floor(std::log10(step) + 1e-9)));
  Ticks ticks;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1.0) {
    double v = k * step;
    if (std::abs(v) < 1e-9 * step) v = 0.0;  // no "-0"
    char text[64];
    std::snprintf(text, sizeof text, "%.*f", decimals, v);
    ticks.values.push_back(v);
    ticks.labels.emplace_back(text);
  }
  return ticks;
}

double estimate_width(const std::string& text, double font_px) {
  return kCharEm * font_px * double(text.size());
}

bool is_bar_panel(const PlotPanel& p) { return !p.categories.empty(); }

Range x_data(const PlotPanel& p) {
  Range r;
  if (is_bar_panel(p)) {
    r.add(0.0);
    for (const PlotBars& b : p.bars)
      for (double v : b.values) r.add(v);
  } else {
    for (const PlotSeries& s : p.series)
      for (std::size_t i = 0; i < s.x.size(); ++i)
        if (finite(s.y[i])) r.add(s.x[i]);
  }
  return r;
}

Range y_data(const PlotPanel& p) {
  Range r;
  for (const PlotSeries& s : p.series)
    for (std::size_t i = 0; i < s.y.size(); ++i)
      if (finite(s.x[i])) r.add(s.y[i]);
  return r;
}

int tick_target(double length_px) { return std::clamp(int(length_px / 80.0), 3, 8); }

// Text sizes derived from a panel's tick font.
int title_font(const PlotPanel& p) { return int(std::lround(p.font_px * 1.15)); }
int label_font(const PlotPanel& p) { return p.font_px; }

struct ResolvedPanel {
  PanelLayout layout;
  Ticks x_ticks, y_ticks;
};

ResolvedPanel resolve_panel(const Plot& plot, const PlotPanel& p) {
  const double title_h = plot.title.empty() ? 8.0 : plot.title_px * 2.0;
  const double W = plot.width_px, H = plot.height_px - title_h;
  const double fl = p.frame[0] * W, ft = title_h + p.frame[1] * H;
  const double fr = p.frame[2] * W, fb = title_h + p.frame[3] * H;
  const double f = p.font_px;

  ResolvedPanel out;
  PanelLayout& L = out.layout;
  const bool bars = is_bar_panel(p);
  const auto [x0, x1] = resolve(p.x, x_data(p), bars);
  L.x_min = x0;
  L.x_max = x1;
  if (bars) {
    L.y_min = 0.0;
    L.y_max = double(p.categories.size());
  } else {
    const auto [y0, y1] = resolve(p.y, y_data(p), false);
    L.y_min = y0;
    L.y_max = y1;
  }

  const double top = ft + (p.title.empty() ? 10.0 : 12.0 + 1.2 * title_font(p));
  const double bottom =
      fb - (kTickGap + 1.2 * f + (p.x.label.empty() ? 0.0 : 6.0 + 1.2 * label_font(p)) + 6.0);
  out.y_ticks = bars ? Ticks{} : nice_ticks(L.y_min, L.y_max, tick_target(bottom - top));
  double left_text = 0.0;
  for (const auto& s : out.y_ticks.labels) left_text = std::max(left_text, estimate_width(s, f));
  for (const auto& s : p.categories) left_text = std::max(left_text, estimate_width(s, f));
  const double left = fl + left_text + 12.0 + (p.y.label.empty() ? 0.0 : label_font(p) * 1.7);

  // Room on the right for half of the last x tick label.
  const Ticks probe = nice_ticks(L.x_min, L.x_max, tick_target(fr - left));
  const double right_text =
      probe.labels.empty() ? 0.0 : 0.5 * estimate_width(probe.labels.back(), f);
  const double right = fr - std::max(14.0, right_text + 4.0);
  out.x_ticks = nice_ticks(L.x_min, L.x_max, tick_target(right - left));

  L.left = left;
  L.top = top;
  L.right = std::max(right, left + 10.0);
  L.bottom = std::max(bottom, top + 10.0);
  return out;
}

// ---- rasteriser ----------------------------------------------------------------------------

struct Clip {
  double x0, y0, x1, y1;
};

// RGB float canvas. A shape is first drawn into a coverage mask (max over its parts, so
// overlapping strokes of one polyline do not darken their anti-aliased edges), then blended.
class Canvas {
 public:
  Canvas(int w, int h, PlotColor background)
      : w_(w), h_(h), rgb_(std::size_t(w) * h * 3), mask_(std::size_t(w) * h, 0.0f) {
    for (std::size_t i = 0; i < std::size_t(w) * h; ++i) {
      rgb_[3 * i] = background.r;
      rgb_[3 * i + 1] = background.g;
      rgb_[3 * i + 2] = background.b;
    }
  }
  float* data() { return rgb_.data(); }
  const float* data() const { return rgb_.data(); }

  void begin(const Clip& clip) {
    clip_ = clip;
    bx0_ = w_;
    by0_ = h_;
    bx1_ = -1;
    by1_ = -1;
  }

  // Stroke of width w (px) from a to b, round caps.
  void segment(double ax, double ay, double bx, double by, double w) {
    const double half = 0.5 * std::max(w, 1.0), scale = std::min(w, 1.0);
    const double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
    visit(std::min(ax, bx) - half - 1, std::min(ay, by) - half - 1, std::max(ax, bx) + half + 1,
          std::max(ay, by) + half + 1, [&](double px, double py) {
            double t = len2 > 0 ? ((px - ax) * dx + (py - ay) * dy) / len2 : 0.0;
            t = std::clamp(t, 0.0, 1.0);
            const double ex = px - (ax + t * dx), ey = py - (ay + t * dy);
            return scale * (half + 0.5 - std::sqrt(ex * ex + ey * ey));
          });
  }
  void disc(double cx, double cy, double r) {
    visit(cx - r - 1, cy - r - 1, cx + r + 1, cy + r + 1,
          [&](double px, double py) { return r + 0.5 - std::hypot(px - cx, py - cy); });
  }
  void ring(double cx, double cy, double r, double w) {
    const double R = r + w;
    visit(cx - R - 1, cy - R - 1, cx + R + 1, cy + R + 1, [&](double px, double py) {
      return 0.5 * w + 0.5 - std::abs(std::hypot(px - cx, py - cy) - r);
    });
  }
  // Axis-aligned rectangle, exact area coverage.
  void rect(double x0, double y0, double x1, double y1) {
    visit(x0 - 1, y0 - 1, x1 + 1, y1 + 1, [&](double px, double py) {
      const double cx = std::min(px + 0.5, x1) - std::max(px - 0.5, x0);
      const double cy = std::min(py + 0.5, y1) - std::max(py - 0.5, y0);
      return std::max(cx, 0.0) * std::max(cy, 0.0);
    });
  }

  void end(PlotColor c, double opacity = 1.0) {
    for (int j = by0_; j <= by1_; ++j) {
      for (int i = bx0_; i <= bx1_; ++i) {
        float& m = mask_[std::size_t(j) * w_ + i];
        if (m <= 0.0f) continue;
        const float a = float(m * opacity);
        float* p = &rgb_[3 * (std::size_t(j) * w_ + i)];
        p[0] += a * (c.r - p[0]);
        p[1] += a * (c.g - p[1]);
        p[2] += a * (c.b - p[2]);
        m = 0.0f;
      }
    }
  }

 private:
  template <class Coverage>
  void visit(double x0, double y0, double x1, double y1, Coverage coverage) {
    const int i0 = std::max(int(std::floor(std::max(x0, clip_.x0))), 0);
    const int j0 = std::max(int(std::floor(std::max(y0, clip_.y0))), 0);
    const int i1 = std::min(int(std::ceil(std::min(x1, clip_.x1))), w_ - 1);
    const int j1 = std::min(int(std::ceil(std::min(y1, clip_.y1))), h_ - 1);
    for (int j = j0; j <= j1; ++j) {
      const double py = j + 0.5;
      // Clip with area coverage, so a clip edge on a pixel boundary is exact.
      const double cy = std::min(py + 0.5, clip_.y1) - std::max(py - 0.5, clip_.y0);
      if (cy <= 0) continue;
      for (int i = i0; i <= i1; ++i) {
        const double px = i + 0.5;
        const double cx = std::min(px + 0.5, clip_.x1) - std::max(px - 0.5, clip_.x0);
        if (cx <= 0) continue;
        const double a =
            std::clamp(coverage(px, py), 0.0, 1.0) * std::min(cx, 1.0) * std::min(cy, 1.0);
        if (a <= 0) continue;
        float& m = mask_[std::size_t(j) * w_ + i];
        m = std::max(m, float(a));
        bx0_ = std::min(bx0_, i);
        by0_ = std::min(by0_, j);
        bx1_ = std::max(bx1_, i);
        by1_ = std::max(by1_, j);
      }
    }
  }

  int w_, h_;
  std::vector<float> rgb_;
  std::vector<float> mask_;
  Clip clip_{0, 0, 0, 0};
  int bx0_ = 0, by0_ = 0, bx1_ = -1, by1_ = -1;
};

void draw_marker(Canvas& c, const Clip& clip, PlotMarker marker, double x, double y, double r,
                 PlotColor color) {
  if (marker == PlotMarker::none) return;
  const double w = std::max(1.5, 0.5 * r);
  const double d = r / std::sqrt(2.0);
  // A white halo first keeps markers readable on top of curves.
  c.begin(clip);
  switch (marker) {
    case PlotMarker::dot:
      c.disc(x, y, r + 1.2);
      break;
    case PlotMarker::ring:
      c.ring(x, y, r, w + 2.4);
      break;
    case PlotMarker::cross:
      c.segment(x - d, y - d, x + d, y + d, w + 2.4);
      c.segment(x - d, y + d, x + d, y - d, w + 2.4);
      break;
    case PlotMarker::none:
      break;
  }
  c.end(kWhite);
  c.begin(clip);
  switch (marker) {
    case PlotMarker::dot:
      c.disc(x, y, r);
      break;
    case PlotMarker::ring:
      c.ring(x, y, r, w);
      break;
    case PlotMarker::cross:
      c.segment(x - d, y - d, x + d, y + d, w);
      c.segment(x - d, y + d, x + d, y - d, w);
      break;
    case PlotMarker::none:
      break;
  }
  c.end(color);
}

// ---- text ----------------------------------------------------------------------------------

struct TextItem {
  double x, y;
  std::string text;
  int size;
  OIIO::ImageBufAlgo::TextAlignX align_x;
  OIIO::ImageBufAlgo::TextAlignY align_y;
  bool vertical = false;  // rotated 90° counter-clockwise, centred on (x, y)
};

using AX = OIIO::ImageBufAlgo::TextAlignX;
using AY = OIIO::ImageBufAlgo::TextAlignY;

class Renderer {
 public:
  Renderer(const Plot& plot, const std::filesystem::path& target)
      : plot_(plot), target_(target), canvas_(plot.width_px, plot.height_px, plot.background) {
    font_ = plot.font.string();
  }

  double text_width(const std::string& text, int size) const {
    const OIIO::ROI r = OIIO::ImageBufAlgo::text_size(text, size, font_);
    return r.defined() ? double(r.width()) : estimate_width(text, size);
  }

  void render() {
    for (const PlotPanel& p : plot_.panels) draw_panel(p, resolve_panel(plot_, p));
    if (!plot_.title.empty()) {
      texts_.push_back({0.5 * plot_.width_px, plot_.title_px * 1.0, plot_.title, plot_.title_px,
                        AX::Center, AY::Center});
    }
    draw_texts();
  }

  std::vector<std::uint8_t> pixels_8bit() const {
    std::vector<std::uint8_t> out(std::size_t(plot_.width_px) * plot_.height_px * 3);
    const float* src = canvas_.data();
    for (std::size_t i = 0; i < out.size(); ++i) {
      out[i] = std::uint8_t(std::lround(std::clamp(src[i], 0.0f, 1.0f) * 255.0f));
    }
    return out;
  }

 private:
  void draw_panel(const PlotPanel& p, const ResolvedPanel& rp) {
    const PanelLayout& L = rp.layout;
    const Clip area{L.left, L.top, L.right, L.bottom};
    const Clip all{0, 0, double(plot_.width_px), double(plot_.height_px)};
    const bool bars = is_bar_panel(p);

    for (const PlotBand& b : p.bands) {
      const double x0 = L.to_pixel(b.x0, 0)[0], x1 = L.to_pixel(b.x1, 0)[0];
      canvas_.begin(area);
      canvas_.rect(std::min(x0, x1), L.top, std::max(x0, x1), L.bottom);
      canvas_.end(b.color);
    }
    // Grid, ticks and tick labels.
    canvas_.begin(area);
    for (double v : rp.x_ticks.values) {
      const double x = L.to_pixel(v, 0)[0];
      canvas_.rect(x - 0.5, L.top, x + 0.5, L.bottom);
    }
    for (double v : rp.y_ticks.values) {
      const double y = L.to_pixel(0, v)[1];
      canvas_.rect(L.left, y - 0.5, L.right, y + 0.5);
    }
    canvas_.end(kGridColor);
    canvas_.begin(all);
    for (std::size_t k = 0; k < rp.x_ticks.values.size(); ++k) {
      const double x = L.to_pixel(rp.x_ticks.values[k], 0)[0];
      canvas_.rect(x - 0.5, L.bottom, x + 0.5, L.bottom + 5);
      texts_.push_back({x, L.bottom + kTickGap + 0.6 * p.font_px, rp.x_ticks.labels[k], p.font_px,
                        AX::Center, AY::Center});
    }
    for (std::size_t k = 0; k < rp.y_ticks.values.size(); ++k) {
      const double y = L.to_pixel(0, rp.y_ticks.values[k])[1];
      canvas_.rect(L.left - 5, y - 0.5, L.left, y + 0.5);
      texts_.push_back({L.left - 8, y, rp.y_ticks.labels[k], p.font_px, AX::Right, AY::Center});
    }
    canvas_.end(kAxisColor);

    if (bars) {
      const int cats = int(p.categories.size()), groups = int(p.bars.size());
      for (int g = 0; g < groups; ++g) {
        const PlotBars& b = p.bars[g];
        assert(b.values.size() == p.categories.size());
        canvas_.begin(area);
        for (int k = 0; k < cats; ++k) {
          if (!finite(b.values[k])) continue;
          const auto rows = L.bar_rows(k, g, cats, groups);
          const double x0 = L.to_pixel(std::max(L.x_min, 0.0), 0)[0],
                       x1 = L.to_pixel(b.values[k], 0)[0];
          canvas_.rect(std::min(x0, x1), rows[0], std::max(x0, x1), rows[1]);
        }
        canvas_.end(b.color);
      }
      for (int k = 0; k < cats; ++k) {
        const double y = L.top + (k + 0.5) * (L.bottom - L.top) / cats;
        texts_.push_back({L.left - 8, y, p.categories[k], p.font_px, AX::Right, AY::Center});
      }
    }

    for (const PlotSeries& s : p.series) {
      assert(s.x.size() == s.y.size());
      if (s.line_width_px > 0) {
        canvas_.begin(area);
        for (std::size_t i = 1; i < s.x.size(); ++i) {
          if (!finite(s.x[i - 1]) || !finite(s.y[i - 1]) || !finite(s.x[i]) || !finite(s.y[i]))
            continue;
          const auto a = L.to_pixel(s.x[i - 1], s.y[i - 1]), b = L.to_pixel(s.x[i], s.y[i]);
          canvas_.segment(a[0], a[1], b[0], b[1], s.line_width_px);
        }
        canvas_.end(s.color);
      }
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (!finite(s.x[i]) || !finite(s.y[i])) continue;
        const auto a = L.to_pixel(s.x[i], s.y[i]);
        draw_marker(canvas_, area, s.marker, a[0], a[1], s.marker_radius_px, s.color);
      }
    }

    // Axes box on top of the data.
    canvas_.begin(all);
    canvas_.rect(L.left - 0.5, L.top - 0.5, L.right + 0.5, L.top + 0.5);
    canvas_.rect(L.left - 0.5, L.bottom - 0.5, L.right + 0.5, L.bottom + 0.5);
    canvas_.rect(L.left - 0.5, L.top - 0.5, L.left + 0.5, L.bottom + 0.5);
    canvas_.rect(L.right - 0.5, L.top - 0.5, L.right + 0.5, L.bottom + 0.5);
    canvas_.end(kAxisColor);

    const double fl = p.frame[0] * plot_.width_px;
    // Text is placed by its centre only: OIIO 2.4's TextAlignY::Top / Bottom are off by a line.
    if (!p.title.empty()) {
      texts_.push_back({0.5 * (L.left + L.right), L.top - 6 - 0.6 * title_font(p), p.title,
                        title_font(p), AX::Center, AY::Center});
    }
    if (!p.x.label.empty()) {
      texts_.push_back({0.5 * (L.left + L.right),
                        L.bottom + kTickGap + 1.2 * p.font_px + 6 + 0.6 * label_font(p), p.x.label,
                        label_font(p), AX::Center, AY::Center});
    }
    if (!p.y.label.empty()) {
      texts_.push_back({fl + label_font(p) * 0.9, 0.5 * (L.top + L.bottom), p.y.label,
                        label_font(p), AX::Center, AY::Center, true});
    }
    if (p.legend != PlotLegend::none) draw_legend(p, L);
  }

  void draw_legend(const PlotPanel& p, const PanelLayout& L) {
    struct Entry {
      std::string label;
      PlotColor color;
      double line_width;
      PlotMarker marker;
      double radius;
      bool bar;
    };
    std::vector<Entry> entries;
    for (const PlotSeries& s : p.series) {
      if (!s.label.empty())
        entries.push_back({s.label, s.color, s.line_width_px, s.marker, s.marker_radius_px, false});
    }
    for (const PlotBars& b : p.bars) {
      if (!b.label.empty()) entries.push_back({b.label, b.color, 0.0, PlotMarker::none, 0.0, true});
    }
    if (entries.empty()) return;
    const int size = p.font_px;
    const double row = size * 1.55, sample = 30.0, pad = 8.0;
    double text_w = 0.0;
    for (const Entry& e : entries) text_w = std::max(text_w, text_width(e.label, size));
    const double bw = pad + sample + 8.0 + text_w + pad,
                 bh = pad + row * double(entries.size()) + pad * 0.5;
    const double margin = 8.0;

    // Corners in preference order; `best` takes the one covering the fewest data points.
    const std::array<PlotLegend, 4> corners{PlotLegend::top_right, PlotLegend::top_left,
                                            PlotLegend::bottom_right, PlotLegend::bottom_left};
    const auto box_at = [&](PlotLegend c) {
      const bool right = c == PlotLegend::top_right || c == PlotLegend::bottom_right;
      const bool top = c == PlotLegend::top_right || c == PlotLegend::top_left;
      const double x0 = right ? L.right - margin - bw : L.left + margin;
      const double y0 = top ? L.top + margin : L.bottom - margin - bh;
      return std::array<double, 4>{x0, y0, x0 + bw, y0 + bh};
    };
    PlotLegend where = p.legend;
    if (where == PlotLegend::best) {
      double best = std::numeric_limits<double>::infinity();
      for (PlotLegend c : corners) {
        const auto b = box_at(c);
        double covered = 0.0;
        for (const PlotSeries& s : p.series) {
          for (std::size_t i = 0; i < s.x.size(); ++i) {
            const auto a = L.to_pixel(s.x[i], s.y[i]);
            // Markers (examples) count more than curve samples: hiding one is worse.
            if (a[0] >= b[0] - 6 && a[0] <= b[2] + 6 && a[1] >= b[1] - 6 && a[1] <= b[3] + 6)
              covered += s.marker == PlotMarker::none ? 1.0 : 50.0;
          }
        }
        const int cats = int(p.categories.size()), groups = int(p.bars.size());
        for (int g = 0; g < groups; ++g) {
          for (int k = 0; k < cats; ++k) {
            if (!finite(p.bars[g].values[k])) continue;
            const auto rows = L.bar_rows(k, g, cats, groups);
            const double x1 = L.to_pixel(p.bars[g].values[k], 0)[0];
            const double ox = std::max(0.0, std::min(x1, b[2]) - std::max(L.left, b[0]));
            const double oy = std::max(0.0, std::min(rows[1], b[3]) - std::max(rows[0], b[1]));
            covered += ox * oy;
          }
        }
        if (covered < best) {
          best = covered;
          where = c;
        }
      }
    }
    const auto b = box_at(where);
    const Clip all{0, 0, double(plot_.width_px), double(plot_.height_px)};
    canvas_.begin(all);
    canvas_.rect(b[0], b[1], b[2], b[3]);
    canvas_.end(kWhite, 0.92);
    canvas_.begin(all);
    canvas_.rect(b[0], b[1], b[2], b[1] + 1);
    canvas_.rect(b[0], b[3] - 1, b[2], b[3]);
    canvas_.rect(b[0], b[1], b[0] + 1, b[3]);
    canvas_.rect(b[2] - 1, b[1], b[2], b[3]);
    canvas_.end({0.7f, 0.7f, 0.7f});
    for (std::size_t k = 0; k < entries.size(); ++k) {
      const Entry& e = entries[k];
      const double y = b[1] + pad + row * (k + 0.5);
      const double x0 = b[0] + pad, x1 = x0 + sample;
      if (e.bar) {
        canvas_.begin(all);
        canvas_.rect(x0 + 4, y - 0.3 * row, x1 - 4, y + 0.3 * row);
        canvas_.end(e.color);
      }
      if (e.line_width > 0) {
        canvas_.begin(all);
        canvas_.segment(x0, y, x1, y, e.line_width);
        canvas_.end(e.color);
      }
      draw_marker(canvas_, all, e.marker, 0.5 * (x0 + x1), y, e.radius, e.color);
      texts_.push_back({x1 + 8, y, e.label, size, AX::Left, AY::Center});
    }
  }

  void draw_texts() {
    const OIIO::ImageSpec spec(plot_.width_px, plot_.height_px, 3, OIIO::TypeDesc::FLOAT);
    OIIO::ImageBuf image(spec, canvas_.data());
    const float colour[3] = {kTextColor.r, kTextColor.g, kTextColor.b};
    const float back[3] = {plot_.background.r, plot_.background.g, plot_.background.b};
    for (const TextItem& t : texts_) {
      bool ok = true;
      if (!t.vertical) {
        ok = OIIO::ImageBufAlgo::render_text(image, int(std::lround(t.x)), int(std::lround(t.y)),
                                             t.text, t.size, font_, colour, t.align_x, t.align_y);
      } else {
        // Render horizontally on a strip of background, rotate it a quarter turn
        // counter-clockwise and paste it centred on (x, y).
        const OIIO::ROI size = OIIO::ImageBufAlgo::text_size(t.text, t.size, font_);
        if (!size.defined())
          throw OutputError(target_.string(), "cannot measure text with font " + font_);
        const int w = size.width() + 8, h = int(t.size * 1.6);
        OIIO::ImageBuf strip(OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::FLOAT));
        OIIO::ImageBufAlgo::fill(strip, back);
        ok = OIIO::ImageBufAlgo::render_text(strip, w / 2, h / 2, t.text, t.size, font_, colour,
                                             AX::Center, AY::Center);
        OIIO::ImageBuf turned = OIIO::ImageBufAlgo::rotate270(strip);
        ok = ok && OIIO::ImageBufAlgo::paste(image, int(std::lround(t.x)) - h / 2,
                                             int(std::lround(t.y)) - w / 2, 0, 0, turned);
      }
      if (!ok)
        throw OutputError(target_.string(),
                          "cannot draw text '" + t.text + "': " + image.geterror());
    }
  }

  const Plot& plot_;
  std::filesystem::path target_;
  Canvas canvas_;
  std::string font_;
  std::vector<TextItem> texts_;
};

}  // namespace

std::vector<PanelLayout> plot_layout(const Plot& plot) {
  std::vector<PanelLayout> out;
  for (const PlotPanel& p : plot.panels) out.push_back(resolve_panel(plot, p).layout);
  return out;
}

namespace {

// In the module: rendered and encoded in memory; the program writes the file (plot_module.cpp),
// so its AtomicFile is the program's own and no output file is ever opened in here. `path` only
// names the target in errors.
std::vector<unsigned char> encode_plot_png(const std::filesystem::path& path, const Plot& plot) {
  assert(plot.width_px > 0 && plot.height_px > 0);
  std::error_code error;
  if (!std::filesystem::is_regular_file(plot.font, error)) {
    throw OutputError(path.string(), "font " + plot.font.string() +
                                         " not found (Debian: apt-get install fonts-dejavu-core)");
  }
  Renderer renderer(plot, path);
  renderer.render();
  const std::vector<std::uint8_t> pixels = renderer.pixels_8bit();

  std::vector<unsigned char> png;
  OIIO::Filesystem::IOVecOutput memory(png);
  OIIO::Filesystem::IOProxy* proxy = &memory;
  OIIO::ImageSpec spec(plot.width_px, plot.height_px, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
  spec.attribute("png:compressionLevel", 9);
  auto out = OIIO::ImageOutput::create("png");
  if (!out || !out->supports("ioproxy"))
    throw OutputError(path.string(), "OpenImageIO cannot encode PNG in memory");
  if (!out->open(path.filename().string(), spec) ||
      !out->write_image(OIIO::TypeDesc::UINT8, pixels.data()) || !out->close()) {
    throw OutputError(path.string(), "PNG encoding failed: " + out->geterror());
  }
  return png;
}

}  // namespace
}  // namespace glovebake

// The module's entry points (plot/plot_module.cpp loads them). Nothing is thrown across the
// module boundary: errors come back as text.
extern "C" {

__attribute__((visibility("default"))) int glovebake_plot_layout(
    const glovebake::Plot* plot, std::vector<glovebake::PanelLayout>* out, std::string* error) {
  try {
    *out = glovebake::plot_layout(*plot);
    return 0;
  } catch (const std::exception& e) {
    *error = e.what();
    return 1;
  }
}

__attribute__((visibility("default"))) int glovebake_plot_encode_png(
    const glovebake::Plot* plot, const char* path, std::vector<unsigned char>* png,
    std::string* error) {
  try {
    *png = glovebake::encode_plot_png(path, *plot);
    return 0;
  } catch (const glovebake::OutputError& e) {
    *error = e.what();
    return 4;
  } catch (const std::exception& e) {
    *error = e.what();
    return 1;
  }
}

}  // extern "C"
