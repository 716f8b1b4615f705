// Cairo drawings of arena snapshots and of the cost heatmap (see render.h).

#include "render/render.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>

#include "sim/epuck.h"

namespace swarmgrid {
namespace {

constexpr double kPi = 3.14159265358979323846;

// One drawing target: an image surface written as PNG at the end, or an SVG file surface.
class Canvas {
 public:
  Canvas(const std::string& path, int width, int height) : path_(path) {
    const std::string ext = file_extension(path);
    if (ext == ".svg") {
      svg_ = true;
      surface_ = cairo_svg_surface_create(path.c_str(), width, height);
    } else if (ext == ".png") {
      surface_ = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
    } else {
      throw std::invalid_argument("cannot write " + path +
                                  ": the file name must end in .png or .svg.");
    }
    if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS) {
      const std::string why = cairo_status_to_string(cairo_surface_status(surface_));
      cairo_surface_destroy(surface_);
      throw std::invalid_argument("cannot write " + path + ": " + why + ".");
    }
    cr_ = cairo_create(surface_);
    cairo_set_source_rgb(cr_, 1, 1, 1);
    cairo_paint(cr_);
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  }
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;
  ~Canvas() {
    if (cr_ != nullptr) cairo_destroy(cr_);
    if (surface_ != nullptr) cairo_surface_destroy(surface_);
  }
  cairo_t* cr() const { return cr_; }

  // Writes the file; throws with one sentence on failure.
  void finish() {
    cairo_destroy(cr_);
    cr_ = nullptr;
    cairo_status_t status = CAIRO_STATUS_SUCCESS;
    if (svg_) {
      cairo_surface_finish(surface_);
      status = cairo_surface_status(surface_);
    } else {
      cairo_surface_flush(surface_);
      status = cairo_surface_write_to_png(surface_, path_.c_str());
    }
    if (status != CAIRO_STATUS_SUCCESS) {
      throw std::invalid_argument("cannot write " + path_ + ": " + cairo_status_to_string(status) +
                                  ".");
    }
  }

 private:
  std::string path_;
  bool svg_ = false;
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
};

std::string seconds_text(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", t);
  return buf;
}

void draw_panel(cairo_t* cr, const ArenaFrame& f, double ox, double oy, int panel_px) {
  const PanelGeometry g = panel_geometry(panel_px, f.arena);
  const double side = f.arena * g.scale;
  cairo_save(cr);
  cairo_translate(cr, ox, oy);
  cairo_set_source_rgb(cr, 0, 0, 0);
  text_at(cr, "t = " + seconds_text(f.t) + " s", panel_px / 2.0, g.top / 2.0, 0.5, 0.5,
          std::clamp(panel_px * 0.045, 9.0, 22.0));
  // Arena floor and walls.
  cairo_rectangle(cr, g.left, g.top, side, side);
  cairo_set_source_rgb(cr, 0.97, 0.97, 0.97);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  cairo_set_line_width(cr, std::max(1.0, panel_px / 300.0));
  cairo_stroke(cr);

  // Bollards: a square of the group's colour about the size of the post; its black ring, a
  // few pixels wider, is drawn over the robots so that a 3.7 cm post stays visible.
  for (const ArenaFrame::Bollard& b : f.bollards) {
    const auto [px, py] = g.to_pixel(b.x, b.y, f.arena);
    const double r = std::max(b.r * g.scale, 2.5);
    const Rgb c = group_colour(b.group);
    cairo_rectangle(cr, px - 0.85 * r, py - 0.85 * r, 1.7 * r, 1.7 * r);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, std::max(0.8, 0.15 * r));
    cairo_stroke(cr);
  }

  // Robots: discs of the group's colour, a dark rim and a tick from the centre to the front.
  const double r = std::max(f.robot_radius * g.scale, 1.5);
  for (size_t i = 0; i < f.x.size(); ++i) {
    const auto [px, py] = g.to_pixel(f.x[i], f.y[i], f.arena);
    const Rgb c = group_colour(f.group[i]);
    cairo_new_path(cr);
    cairo_arc(cr, px, py, r, 0, 2 * kPi);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_set_line_width(cr, std::max(0.5, r * 0.15));
    cairo_stroke(cr);
    cairo_move_to(cr, px, py);
    // y is flipped on screen.
    cairo_line_to(cr, px + r * std::cos(f.heading[i]), py - r * std::sin(f.heading[i]));
    cairo_set_line_width(cr, std::max(0.7, r * 0.25));
    cairo_stroke(cr);
  }
  // The bollards' rings last, over any robots crowding them.
  for (const ArenaFrame::Bollard& b : f.bollards) {
    const auto [px, py] = g.to_pixel(b.x, b.y, f.arena);
    const double rb = std::max(b.r * g.scale, 2.5);
    cairo_new_path(cr);
    cairo_arc(cr, px, py, rb + std::max(3.0, 0.5 * rb), 0, 2 * kPi);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, std::max(1.2, 0.25 * rb));
    cairo_stroke(cr);
  }
  cairo_restore(cr);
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

}  // namespace

// Text anchored at (x, y): ax, ay in [0, 1] pick the point of the text's box that sits there.
void text_at(cairo_t* cr, const std::string& s, double x, double y, double ax, double ay,
             double size) {
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_move_to(cr, x - e.width * ax - e.x_bearing, y - e.height * ay - e.y_bearing);
  cairo_show_text(cr, s.c_str());
}

// Round tick values (steps of 1, 2, 2.5 or 5 × 10^k) covering [lo, hi], about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> out;
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  for (double v = std::ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) {
    out.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return out;
}

// Viridis sampled at 10 points (matplotlib's published colour map), interpolated linearly.
Rgb viridis(double t) {
  static const double kStops[10][3] = {
      {0.267, 0.005, 0.329}, {0.283, 0.141, 0.458}, {0.254, 0.265, 0.530}, {0.207, 0.372, 0.553},
      {0.164, 0.471, 0.558}, {0.128, 0.567, 0.551}, {0.135, 0.659, 0.518}, {0.267, 0.749, 0.441},
      {0.478, 0.821, 0.318}, {0.993, 0.906, 0.144}};
  t = std::clamp(t, 0.0, 1.0);
  const double x = t * 9.0;
  const int i = std::min(8, static_cast<int>(x));
  const double f = x - i;
  const double* a = kStops[i];
  const double* c = kStops[i + 1];
  return {a[0] + f * (c[0] - a[0]), a[1] + f * (c[1] - a[1]), a[2] + f * (c[2] - a[2])};
}

std::string file_extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string ext = path.substr(dot);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

ArenaFrame capture_frame(const sim::World& world) {
  ArenaFrame f;
  const sim::Scenario& s = world.scenario();
  f.t = world.time();
  f.arena = s.arena;
  f.robot_radius = sim::epuck::kRadius;
  f.groups = s.groups;
  const int n = world.robots();
  f.x.assign(world.x().begin(), world.x().end());
  f.y.assign(world.y().begin(), world.y().end());
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    f.heading.push_back(std::atan2(world.heading_sin()[k], world.heading_cos()[k]));
    f.group.push_back(world.group_of(i));
  }
  const auto& bollards = world.bollards();
  for (const sim::Disc& b : bollards) f.bollards.push_back({b.x, b.y, b.radius, b.group});
  return f;
}

Rgb group_colour(int g) {
  // Tableau 10: distinct in print and for the common colour-vision deficiencies.
  static const unsigned kHex[10] = {0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd,
                                    0x8c564b, 0xe377c2, 0x7f7f7f, 0xbcbd22, 0x17becf};
  const int k = ((g % 10) + 10) % 10;
  const unsigned h = kHex[k];
  Rgb c{((h >> 16) & 0xff) / 255.0, ((h >> 8) & 0xff) / 255.0, (h & 0xff) / 255.0};
  // Groups 10-19 lighter, 20-29 darker, and so on alternately.
  const int round = g / 10;
  if (round > 0) {
    const double f = 0.45 * (round % 2 == 1 ? 1 : -1);
    auto mix = [f](double v) { return f > 0 ? v + (1 - v) * f : v * (1 + f); };
    c = {mix(c.r), mix(c.g), mix(c.b)};
  }
  return c;
}

PanelGeometry panel_geometry(int panel_px, double arena) {
  const double px = panel_px;
  const double title = std::max(16.0, px * 0.08);
  const double margin = std::max(3.0, px * 0.02);
  const double side = std::max(1.0, std::min(px - 2 * margin, px - title - margin));
  PanelGeometry g;
  g.scale = side / arena;
  g.left = (px - side) / 2;
  g.top = title;
  return g;
}

void write_arena_panels(const std::vector<ArenaFrame>& frames, const std::string& path,
                        int panel_px, int columns, const std::string& title) {
  if (frames.empty()) throw std::invalid_argument("no frames to draw for " + path + ".");
  const int n = static_cast<int>(frames.size());
  const int cols = std::min(n, columns > 0 ? columns : 3);
  const int rows = (n + cols - 1) / cols;
  const int title_px = title.empty() ? 0 : std::max(24, panel_px / 12);
  Canvas canvas(path, cols * panel_px, rows * panel_px + title_px);
  cairo_t* cr = canvas.cr();
  if (!title.empty()) {
    cairo_set_source_rgb(cr, 0, 0, 0);
    text_at(cr, title, cols * panel_px / 2.0, title_px / 2.0, 0.5, 0.5, title_px * 0.55);
  }
  for (int i = 0; i < n; ++i) {
    draw_panel(cr, frames[static_cast<size_t>(i)], (i % cols) * panel_px,
               (i / cols) * panel_px + title_px, panel_px);
  }
  canvas.finish();
}

void write_heatmap_figure(const Heatmap& h, const std::string& path, int width, int height) {
  const size_t nx = h.x_values.size(), ny = h.y_values.size();
  if (nx == 0 || ny == 0) throw std::invalid_argument("the heatmap has no cells to draw.");
  const auto [lo, hi] = ln_cost_range(h);

  Canvas canvas(path, width, height);
  cairo_t* cr = canvas.cr();
  const double left = 95, right = 170, top = 60, bottom = 90;
  const double cell = std::min((width - left - right) / static_cast<double>(nx),
                               (height - top - bottom) / static_cast<double>(ny));
  const double pw = cell * static_cast<double>(nx), ph = cell * static_cast<double>(ny);
  const double x0 = left + (width - left - right - pw) / 2;
  const double y0 = top + (height - top - bottom - ph) / 2;

  // Cells: x to the right, y upwards (row 0 at the bottom); whole-pixel edges, no seams.
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
  for (size_t iy = 0; iy < ny; ++iy) {
    for (size_t ix = 0; ix < nx; ++ix) {
      const double cx = std::round(x0 + cell * static_cast<double>(ix));
      const double cx1 = std::round(x0 + cell * static_cast<double>(ix + 1));
      const double cy = std::round(y0 + ph - cell * static_cast<double>(iy + 1));
      const double cy1 = std::round(y0 + ph - cell * static_cast<double>(iy));
      cairo_rectangle(cr, cx, cy, cx1 - cx, cy1 - cy);
      if (h.ln_cost[iy][ix]) {
        const Rgb c = viridis((*h.ln_cost[iy][ix] - lo) / (hi - lo));
        cairo_set_source_rgb(cr, c.r, c.g, c.b);
        cairo_fill(cr);
      } else {
        cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);  // no result
        cairo_fill(cr);
      }
    }
  }
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_DEFAULT);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.2);
  cairo_rectangle(cr, x0, y0, pw, ph);
  cairo_stroke(cr);

  // The diagonal x = y (the paper's cut-off vl2 = vr2): dashed, white over black.
  {
    std::vector<double> vs;
    for (const Value& v : h.x_values) vs.push_back(v.to_double());
    for (const Value& v : h.y_values) vs.push_back(v.to_double());
    std::sort(vs.begin(), vs.end());
    std::vector<std::pair<double, double>> pts;
    for (double v : vs) {
      const auto fx = cell_position(h.x_values, v), fy = cell_position(h.y_values, v);
      if (fx && fy) pts.emplace_back(x0 + cell * *fx, y0 + ph - cell * *fy);
    }
    if (h.x_values == h.y_values && pts.size() >= 2) {
      // Same values on both axes: run the line corner to corner.
      pts.front() = {x0, y0 + ph};
      pts.back() = {x0 + pw, y0};
    }
    if (pts.size() >= 2) {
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
  }

  // Best cell: a white ring with a dark outline, visible on any colour.
  if (h.best_x >= 0) {
    const double cx = x0 + cell * (h.best_x + 0.5);
    const double cy = y0 + ph - cell * (h.best_y + 0.5);
    const double r = std::clamp(cell * 0.32, 3.0, 16.0);
    cairo_new_path(cr);
    cairo_set_line_width(cr, std::clamp(cell * 0.12, 2.0, 6.0));
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_arc(cr, cx, cy, r, 0, 2 * kPi);
    cairo_stroke_preserve(cr);
    cairo_set_line_width(cr, std::clamp(cell * 0.06, 1.0, 3.0));
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_stroke(cr);
  }

  // Ticks at every value when the labels fit (0.1 for the paper grid), else every 2nd (0.2)…
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  const size_t kx = std::max<size_t>(1, static_cast<size_t>(std::ceil(30.0 / cell)));
  const size_t ky = std::max<size_t>(1, static_cast<size_t>(std::ceil(16.0 / cell)));
  for (size_t ix = 0; ix < nx; ++ix) {
    const double cx = x0 + cell * (static_cast<double>(ix) + 0.5);
    const bool label = ix % kx == 0;
    cairo_move_to(cr, cx, y0 + ph);
    cairo_line_to(cr, cx, y0 + ph + (label ? 6 : 3));
    cairo_stroke(cr);
    if (label) text_at(cr, h.x_values[ix].str(), cx, y0 + ph + 9, 0.5, 0.0, 12);
  }
  for (size_t iy = 0; iy < ny; ++iy) {
    const double cy = y0 + ph - cell * (static_cast<double>(iy) + 0.5);
    const bool label = iy % ky == 0;
    cairo_move_to(cr, x0, cy);
    cairo_line_to(cr, x0 - (label ? 6 : 3), cy);
    cairo_stroke(cr);
    if (label) text_at(cr, h.y_values[iy].str(), x0 - 9, cy, 1.0, 0.5, 12);
  }
  text_at(cr, h.x_label, x0 + pw / 2, y0 + ph + 34, 0.5, 0.0, 17);
  cairo_save(cr);
  cairo_translate(cr, x0 - 62, y0 + ph / 2);
  cairo_rotate(cr, -kPi / 2);
  text_at(cr, h.y_label, 0, 0, 0.5, 0.5, 17);
  cairo_restore(cr);
  text_at(cr, h.title, width / 2.0, 22, 0.5, 0.0, 16);

  // Colour bar.
  const double bx = x0 + pw + 30, bw = 22, by = y0, bh = ph;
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
    text_at(cr, seconds_text(t), bx + bw + 8, ty, 0.0, 0.5, 12);
  }
  cairo_save(cr);
  cairo_translate(cr, bx + bw + 62, by + bh / 2);
  cairo_rotate(cr, kPi / 2);
  text_at(cr, "ln(mean cost)", 0, 0, 0.5, 0.5, 15);
  cairo_restore(cr);

  std::string caption = "dashed: " + h.x_label + " = " + h.y_label;
  if (h.best_x >= 0 && h.ln_cost[static_cast<size_t>(h.best_y)][static_cast<size_t>(h.best_x)]) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f",
                  *h.ln_cost[static_cast<size_t>(h.best_y)][static_cast<size_t>(h.best_x)]);
    caption = "best (ring): " + h.x_label + " = " +
              h.x_values[static_cast<size_t>(h.best_x)].str() + ", " + h.y_label + " = " +
              h.y_values[static_cast<size_t>(h.best_y)].str() + ", ln(mean cost) = " + buf + "; " +
              caption;
  }
  text_at(cr, caption, x0 + pw / 2, y0 + ph + 62, 0.5, 0.0, 12);
  canvas.finish();
}

}  // namespace swarmgrid
