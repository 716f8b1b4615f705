// Best-so-far ln(mean cost) against simulations used, one line per method search.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "render/canvas.h"
#include "render/convergence.h"
#include "render/render.h"

namespace swarmgrid {
namespace {

struct Plot {
  double l, r, t, b;
  double x_max, y_lo, y_hi;
  double X(double v) const { return l + (r - l) * v / x_max; }
  double Y(double v) const { return b - (b - t) * (v - y_lo) / (y_hi - y_lo); }
};

Plot plot_range(const std::vector<ConvergenceLine>& lines,
                const std::vector<ConvergenceReference>& refs, int width, int height) {
  double x_max = 0, lo = INFINITY, hi = -INFINITY;
  for (const ConvergenceLine& line : lines) {
    for (const ConvergencePoint& p : line.points) {
      x_max = std::max(x_max, static_cast<double>(p.simulations));
      lo = std::min(lo, p.ln_mean_cost);
      hi = std::max(hi, p.ln_mean_cost);
    }
  }
  if (!std::isfinite(lo)) {
    throw std::invalid_argument(
        "the convergence figure has no point to draw: no method search "
        "has a completed batch with results.");
  }
  for (const ConvergenceReference& r : refs) {
    lo = std::min(lo, r.ln_mean_cost);
    hi = std::max(hi, r.ln_mean_cost);
  }
  const double pad = std::max(0.05 * (hi - lo), 0.05);
  x_max = x_max > 0 ? 1.03 * x_max : 1;  // the last point clear of the frame
  return {90, width - 30.0, 50, height - 130.0, x_max, lo - pad, hi + pad};
}

void draw_axes(cairo_t* cr, const Plot& a) {
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, a.l, a.t, a.r - a.l, a.b - a.t);
  cairo_stroke(cr);
  for (double v : nice_ticks(0, a.x_max, 6)) {
    cairo_move_to(cr, a.X(v), a.b);
    cairo_line_to(cr, a.X(v), a.b + 5);
    cairo_stroke(cr);
    text_at(cr, tick_label(v), a.X(v), a.b + 8, 0.5, 0.0, 11);
  }
  for (double v : nice_ticks(a.y_lo, a.y_hi, 6)) {
    if (v < a.y_lo || v > a.y_hi) continue;
    cairo_move_to(cr, a.l, a.Y(v));
    cairo_line_to(cr, a.l - 5, a.Y(v));
    cairo_stroke(cr);
    text_at(cr, tick_label(v), a.l - 8, a.Y(v), 1.0, 0.5, 11);
  }
  text_at(cr, "simulations used", (a.l + a.r) / 2, a.b + 28, 0.5, 0.0, 13);
  rotated_text(cr, "best-so-far ln(mean cost)", 24, (a.t + a.b) / 2, -std::numbers::pi / 2, 13);
}

// Reference colours come after the lines' so no reference shares a method's colour.
Rgb reference_colour(size_t i, size_t lines) {
  return group_colour(static_cast<int>(lines + i));
}

void draw_curves(cairo_t* cr, const Plot& a, const std::vector<ConvergenceLine>& lines,
                 const std::vector<ConvergenceReference>& refs) {
  cairo_save(cr);
  cairo_rectangle(cr, a.l, a.t, a.r - a.l, a.b - a.t);
  cairo_clip(cr);
  const double dash[] = {7, 5};
  for (size_t i = 0; i < refs.size(); ++i) {
    const Rgb c = reference_colour(i, lines.size());
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_set_line_width(cr, 1.4);
    cairo_set_dash(cr, dash, 2, 0);
    cairo_move_to(cr, a.l, a.Y(refs[i].ln_mean_cost));
    cairo_line_to(cr, a.r, a.Y(refs[i].ln_mean_cost));
    cairo_stroke(cr);
  }
  cairo_set_dash(cr, nullptr, 0, 0);
  for (size_t i = 0; i < lines.size(); ++i) {
    const auto& pts = lines[i].points;
    if (pts.empty()) continue;
    const Rgb c = group_colour(static_cast<int>(i));
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_set_line_width(cr, 2);
    cairo_new_path(cr);
    for (size_t k = 0; k < pts.size(); ++k) {
      const double y = a.Y(pts[k].ln_mean_cost);
      if (k > 0)
        cairo_line_to(cr, a.X(static_cast<double>(pts[k].simulations)),
                      a.Y(pts[k - 1].ln_mean_cost));
      cairo_line_to(cr, a.X(static_cast<double>(pts[k].simulations)), y);
    }
    cairo_stroke(cr);
    for (const ConvergencePoint& p : pts) {
      cairo_arc(cr, a.X(static_cast<double>(p.simulations)), a.Y(p.ln_mean_cost), 2.5, 0,
                2 * std::numbers::pi);
      cairo_fill(cr);
    }
  }
  cairo_restore(cr);
}

// Below the plot: each method's colour, then each reference's (dashed).
void draw_legend(cairo_t* cr, const std::vector<ConvergenceLine>& lines,
                 const std::vector<ConvergenceReference>& refs, double y) {
  double x = 30;
  const double dash[] = {7, 5};
  auto entry = [&](const std::string& label, Rgb c, bool dashed) {
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_set_line_width(cr, dashed ? 1.4 : 3);
    if (dashed) cairo_set_dash(cr, dash, 2, 0);
    cairo_move_to(cr, x, y);
    cairo_line_to(cr, x + 28, y);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text_at(cr, label, x + 34, y, 0.0, 0.5, 12);
    cairo_text_extents_t e;
    cairo_set_font_size(cr, 12);
    cairo_text_extents(cr, label.c_str(), &e);
    x += 34 + e.x_advance + 24;
  };
  for (size_t i = 0; i < lines.size(); ++i)
    entry(lines[i].label, group_colour(static_cast<int>(i)), false);
  if (!refs.empty()) {
    x = 30;
    y += 24;
  }
  for (size_t i = 0; i < refs.size(); ++i)
    entry(refs[i].label, reference_colour(i, lines.size()), true);
}

}  // namespace

void write_convergence_figure(const std::vector<ConvergenceLine>& lines,
                              const std::vector<ConvergenceReference>& references,
                              const std::string& path, int width, int height) {
  const Plot a = plot_range(lines, references, width, height);
  Canvas canvas(path, width, height);
  cairo_t* cr = canvas.cr();
  cairo_set_source_rgb(cr, 0, 0, 0);
  text_at(cr, "Method searches: best-so-far ln(mean cost) against simulations used", width / 2.0,
          16, 0.5, 0.0, 16);
  draw_axes(cr, a);
  draw_curves(cr, a, lines, references);
  draw_legend(cr, lines, references, a.b + 66);
  canvas.finish();
}

}  // namespace swarmgrid
