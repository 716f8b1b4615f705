// The heatmap figure: ln(mean cost) over two axes, the diagonal x = y, the best cell ringed,
// ticks, the colour bar and a caption, as PNG or SVG.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "analysis/heatmap.h"
#include "render/canvas.h"
#include "render/render.h"

namespace swarmgrid {
namespace {

constexpr double kPi = std::numbers::pi;

// Where the grid of cells sits in the image: square cells, centred in the space the margins
// leave.
struct GridBox {
  double x0 = 0, y0 = 0;  // top-left corner, pixels
  double cell = 0;        // side of one cell
  double pw = 0, ph = 0;  // the grid's width and height
  // Pixel of the fractional cell coordinates (fx, fy), fy counted upwards.
  double px(double fx) const { return x0 + cell * fx; }
  double py(double fy) const { return y0 + ph - cell * fy; }
};

GridBox grid_box(const Heatmap& h, int width, int height) {
  const double left = 95, right = 170, top = 60, bottom = 90;
  const auto nx = static_cast<double>(h.x_values.size());
  const auto ny = static_cast<double>(h.y_values.size());
  GridBox b;
  b.cell = std::min((width - left - right) / nx, (height - top - bottom) / ny);
  b.pw = b.cell * nx;
  b.ph = b.cell * ny;
  b.x0 = left + (width - left - right - b.pw) / 2;
  b.y0 = top + (height - top - bottom - b.ph) / 2;
  return b;
}

// Fractional cell index of value v along sorted `values` (cell i spans [i, i + 1]; its centre
// is i + 0.5), linear between cell centres; nullopt outside [first, last].
std::optional<double> cell_position(const std::vector<Value>& values, double v) {
  if (values.empty()) return std::nullopt;
  const double first = values.front().to_double(), last = values.back().to_double();
  if (v < first - 1e-12 || v > last + 1e-12) return std::nullopt;
  if (values.size() == 1) return 0.5;
  for (size_t i = 0; i + 1 < values.size(); ++i) {
    const double a = values[i].to_double(), b = values[i + 1].to_double();
    if (v <= b + 1e-12) return static_cast<double>(i) + 0.5 + (v - a) / (b - a);
  }
  return static_cast<double>(values.size()) - 0.5;
}

// Cells: x to the right, y upwards (row 0 at the bottom); whole-pixel edges, no seams. Grey
// where there is no result. Then the grid's outline.
void draw_cells(cairo_t* cr, const Heatmap& h, const GridBox& b, double lo, double hi) {
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
  for (size_t iy = 0; iy < h.y_values.size(); ++iy) {
    for (size_t ix = 0; ix < h.x_values.size(); ++ix) {
      const double cx = std::round(b.x0 + b.cell * static_cast<double>(ix));
      const double cx1 = std::round(b.x0 + b.cell * static_cast<double>(ix + 1));
      const double cy = std::round(b.y0 + b.ph - b.cell * static_cast<double>(iy + 1));
      const double cy1 = std::round(b.y0 + b.ph - b.cell * static_cast<double>(iy));
      cairo_rectangle(cr, cx, cy, cx1 - cx, cy1 - cy);
      if (h.ln_cost[iy][ix]) {
        const Rgb c = viridis((*h.ln_cost[iy][ix] - lo) / (hi - lo));
        cairo_set_source_rgb(cr, c.r, c.g, c.b);
      } else {
        cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
      }
      cairo_fill(cr);
    }
  }
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_DEFAULT);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.2);
  cairo_rectangle(cr, b.x0, b.y0, b.pw, b.ph);
  cairo_stroke(cr);
}

// The points (x, y) in cell units where x = y inside both axes' ranges, in increasing order.
std::vector<std::pair<double, double>> diagonal_cells(const Heatmap& h) {
  std::vector<double> vs;
  for (const Value& v : h.x_values) vs.push_back(v.to_double());
  for (const Value& v : h.y_values) vs.push_back(v.to_double());
  std::sort(vs.begin(), vs.end());
  std::vector<std::pair<double, double>> cells;
  for (double v : vs) {
    const auto fx = cell_position(h.x_values, v), fy = cell_position(h.y_values, v);
    if (fx && fy) cells.emplace_back(*fx, *fy);
  }
  return cells;
}

// The diagonal x = y (the paper's cut-off vl2 = vr2): dashed, white over black, when the axes'
// ranges overlap enough for a line.
void draw_diagonal(cairo_t* cr, const Heatmap& h, const GridBox& b) {
  std::vector<std::pair<double, double>> pts;
  for (const auto& [fx, fy] : diagonal_cells(h)) pts.emplace_back(b.px(fx), b.py(fy));
  if (h.x_values == h.y_values && pts.size() >= 2) {
    // Same values on both axes: run the line corner to corner.
    pts.front() = {b.x0, b.y0 + b.ph};
    pts.back() = {b.x0 + b.pw, b.y0};
  }
  if (pts.size() < 2) return;
  for (int pass = 0; pass < 2; ++pass) {
    cairo_new_path(cr);
    cairo_move_to(cr, pts.front().first, pts.front().second);
    for (size_t i = 1; i < pts.size(); ++i) cairo_line_to(cr, pts[i].first, pts[i].second);
    if (pass == 0) {
      cairo_set_source_rgb(cr, 0, 0, 0);
      cairo_set_line_width(cr, 3);
      cairo_set_dash(cr, nullptr, 0, 0);
    } else {
      const double dash[2] = {7, 5};
      cairo_set_source_rgb(cr, 1, 1, 1);
      cairo_set_line_width(cr, 1.5);
      cairo_set_dash(cr, dash, 2, 0);
    }
    cairo_stroke(cr);
  }
  cairo_set_dash(cr, nullptr, 0, 0);
}

// The best cell: a white ring with a dark outline, visible on any colour.
void draw_best_cell(cairo_t* cr, const Heatmap& h, const GridBox& b) {
  if (h.best_x < 0) return;
  const double cx = b.x0 + b.cell * (h.best_x + 0.5);
  const double cy = b.y0 + b.ph - b.cell * (h.best_y + 0.5);
  const double r = std::clamp(b.cell * 0.32, 3.0, 16.0);
  cairo_new_path(cr);
  cairo_set_line_width(cr, std::clamp(b.cell * 0.12, 2.0, 6.0));
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_arc(cr, cx, cy, r, 0, 2 * kPi);
  cairo_stroke_preserve(cr);
  cairo_set_line_width(cr, std::clamp(b.cell * 0.06, 1.0, 3.0));
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_stroke(cr);
}

// Ticks at every value when the labels fit (0.1 for the paper grid), else every 2nd (0.2)…;
// the axis names beside them.
void draw_axes(cairo_t* cr, const Heatmap& h, const GridBox& b) {
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  const size_t kx = std::max<size_t>(1, static_cast<size_t>(std::ceil(30.0 / b.cell)));
  const size_t ky = std::max<size_t>(1, static_cast<size_t>(std::ceil(16.0 / b.cell)));
  for (size_t ix = 0; ix < h.x_values.size(); ++ix) {
    const double cx = b.x0 + b.cell * (static_cast<double>(ix) + 0.5);
    const bool label = ix % kx == 0;
    cairo_move_to(cr, cx, b.y0 + b.ph);
    cairo_line_to(cr, cx, b.y0 + b.ph + (label ? 6 : 3));
    cairo_stroke(cr);
    if (label) text_at(cr, h.x_values[ix].str(), cx, b.y0 + b.ph + 9, 0.5, 0.0, 12);
  }
  for (size_t iy = 0; iy < h.y_values.size(); ++iy) {
    const double cy = b.y0 + b.ph - b.cell * (static_cast<double>(iy) + 0.5);
    const bool label = iy % ky == 0;
    cairo_move_to(cr, b.x0, cy);
    cairo_line_to(cr, b.x0 - (label ? 6 : 3), cy);
    cairo_stroke(cr);
    if (label) text_at(cr, h.y_values[iy].str(), b.x0 - 9, cy, 1.0, 0.5, 12);
  }
  text_at(cr, h.x_label, b.x0 + b.pw / 2, b.y0 + b.ph + 34, 0.5, 0.0, 17);
  rotated_text(cr, h.y_label, b.x0 - 62, b.y0 + b.ph / 2, -kPi / 2, 17);
}

// The colour scale from lo (bottom) to hi (top), right of the grid, with its ticks.
void draw_colour_bar(cairo_t* cr, const GridBox& b, double lo, double hi) {
  const double bx = b.x0 + b.pw + 30, bw = 22, by = b.y0, bh = b.ph;
  for (int i = 0; i < static_cast<int>(bh); ++i) {
    const Rgb c = viridis(1.0 - i / bh);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_rectangle(cr, bx, by + i, bw, 1.5);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, bx, by, bw, bh);
  cairo_stroke(cr);
  for (double t : nice_ticks(lo, hi, 6)) {
    const double ty = by + bh * (1 - (t - lo) / (hi - lo));
    cairo_move_to(cr, bx + bw, ty);
    cairo_line_to(cr, bx + bw + 5, ty);
    cairo_stroke(cr);
    text_at(cr, tick_label(t), bx + bw + 8, ty, 0.0, 0.5, 12);
  }
  rotated_text(cr, "ln(mean cost)", bx + bw + 62, by + bh / 2, kPi / 2, 15);
}

}  // namespace

// "best (ring): vl2 = −0.7, vr2 = −1, ln(mean cost) = 24.240; dashed: vl2 = vr2"; the dashed
// line is named only when it is drawn.
std::string heatmap_caption(const Heatmap& h) {
  const bool diagonal = diagonal_cells(h).size() >= 2;
  std::string text = diagonal ? "dashed: " + h.x_label + " = " + h.y_label : "";
  if (h.best_x < 0) return text;
  const auto& best = h.ln_cost[static_cast<size_t>(h.best_y)][static_cast<size_t>(h.best_x)];
  if (!best) return text;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", *best);
  return "best (ring): " + h.x_label + " = " + h.x_values[static_cast<size_t>(h.best_x)].str() +
         ", " + h.y_label + " = " + h.y_values[static_cast<size_t>(h.best_y)].str() +
         ", ln(mean cost) = " + buf + (text.empty() ? "" : "; " + text);
}

void write_heatmap_figure(const Heatmap& h, const std::string& path, int width, int height) {
  if (h.x_values.empty() || h.y_values.empty()) {
    throw std::invalid_argument("the heatmap has no cells to draw.");
  }
  const auto [lo, hi] = ln_cost_range(h);
  Canvas canvas(path, width, height);
  cairo_t* cr = canvas.cr();
  const GridBox box = grid_box(h, width, height);
  draw_cells(cr, h, box, lo, hi);
  draw_diagonal(cr, h, box);
  draw_best_cell(cr, h, box);
  draw_axes(cr, h, box);
  text_at(cr, h.title, width / 2.0, 22, 0.5, 0.0, 16);
  draw_colour_bar(cr, box, lo, hi);
  text_at(cr, heatmap_caption(h), box.x0 + box.pw / 2, box.y0 + box.ph + 62, 0.5, 0.0, 12);
  canvas.finish();
}

}  // namespace swarmgrid
