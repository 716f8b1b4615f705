// Line plots of a validation search: mean ± std of u(t) or pc(t) over trials, one panel per
// (groups, bollards), one line per robots-per-group value.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "analysis/validation.h"
#include "render/canvas.h"
#include "render/render.h"

namespace swarmgrid {
namespace {

// u reaches 10^5 and more: three significant digits keep those labels short.
std::string axis_label(double v) {
  if (std::abs(v) < 1e5) return tick_label(v);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

template <typename T>
void add_distinct(std::vector<T>& list, T value) {
  if (std::find(list.begin(), list.end(), value) == list.end()) list.push_back(value);
}

// The panels (rows: group counts, columns: with/without bollards), the line colours (robots
// per group) and the axes' ranges shared by every panel.
struct PlotGrid {
  std::vector<int> groups;
  std::vector<bool> bollards;
  std::vector<int> robots_per_group;
  double t_max = 0, y_max = 0;
};

PlotGrid plot_grid(const std::vector<ValidationRow>& rows, bool pc) {
  PlotGrid g;
  for (const ValidationRow& r : rows) {
    add_distinct(g.groups, r.groups);
    add_distinct(g.bollards, r.bollards);
    add_distinct(g.robots_per_group, r.robots_per_group);
    if (!r.t.empty()) g.t_max = std::max(g.t_max, r.t.back());
    const auto& m = pc ? r.pc_mean : r.u_mean;
    const auto& s = pc ? r.pc_std : r.u_std;
    for (size_t i = 0; i < m.size(); ++i) g.y_max = std::max(g.y_max, m[i] + s[i]);
  }
  std::sort(g.groups.begin(), g.groups.end());
  std::sort(g.bollards.begin(), g.bollards.end());
  std::sort(g.robots_per_group.begin(), g.robots_per_group.end());
  if (pc) g.y_max = 1.0;
  if (!(g.y_max > 0)) g.y_max = 1;
  if (!(g.t_max > 0)) g.t_max = 1;
  return g;
}

constexpr int kPanelW = 520, kPanelH = 330, kTop = 50, kLegend = 64;

// The plot area of one panel, pixels, and its value-to-pixel maps.
struct PlotArea {
  double l, r, t, b;
  double t_max, y_max;
  double X(double v) const { return l + (r - l) * v / t_max; }
  double Y(double v) const { return b - (b - t) * v / y_max; }
};

// Title, frame, ticks and axis names of one panel.
void draw_panel_axes(cairo_t* cr, const PlotArea& a, double ox, double oy, const std::string& title,
                     bool pc) {
  cairo_set_source_rgb(cr, 0, 0, 0);
  text_at(cr, title, (a.l + a.r) / 2, oy + 8, 0.5, 0.0, 14);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, a.l, a.t, a.r - a.l, a.b - a.t);
  cairo_stroke(cr);
  for (double v : nice_ticks(0, a.t_max, 6)) {
    cairo_move_to(cr, a.X(v), a.b);
    cairo_line_to(cr, a.X(v), a.b + 5);
    cairo_stroke(cr);
    text_at(cr, axis_label(v), a.X(v), a.b + 8, 0.5, 0.0, 11);
  }
  for (double v : nice_ticks(0, a.y_max, 5)) {
    cairo_move_to(cr, a.l, a.Y(v));
    cairo_line_to(cr, a.l - 5, a.Y(v));
    cairo_stroke(cr);
    text_at(cr, axis_label(v), a.l - 8, a.Y(v), 1.0, 0.5, 11);
  }
  text_at(cr, "t (s)", (a.l + a.r) / 2, a.b + 26, 0.5, 0.0, 12);
  rotated_text(cr, pc ? "pc" : "u", ox + 18, (a.t + a.b) / 2, -std::numbers::pi / 2, 13);
}

// Each configuration of the panel: its spread band, then the mean line over it.
void draw_panel_curves(cairo_t* cr, const PlotArea& a, const std::vector<ValidationRow>& rows,
                       const PlotGrid& g, int groups, bool bollards, bool pc) {
  cairo_save(cr);
  cairo_rectangle(cr, a.l, a.t, a.r - a.l, a.b - a.t);
  cairo_clip(cr);
  for (const ValidationRow& row : rows) {
    if (row.groups != groups || row.bollards != bollards || row.t.empty()) continue;
    const auto k =
        std::find(g.robots_per_group.begin(), g.robots_per_group.end(), row.robots_per_group) -
        g.robots_per_group.begin();
    const Rgb c = group_colour(static_cast<int>(k));
    const auto& m = pc ? row.pc_mean : row.u_mean;
    const auto& s = pc ? row.pc_std : row.u_std;
    cairo_new_path(cr);
    for (size_t i = 0; i < m.size(); ++i) cairo_line_to(cr, a.X(row.t[i]), a.Y(m[i] + s[i]));
    for (size_t i = m.size(); i-- > 0;) cairo_line_to(cr, a.X(row.t[i]), a.Y(m[i] - s[i]));
    cairo_close_path(cr);
    cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.18);
    cairo_fill(cr);
    cairo_new_path(cr);
    for (size_t i = 0; i < m.size(); ++i) cairo_line_to(cr, a.X(row.t[i]), a.Y(m[i]));
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_set_line_width(cr, 1.6);
    cairo_stroke(cr);
  }
  cairo_restore(cr);
}

// Below the panels: the colour of each robots-per-group value, and what line and band mean.
void draw_legend(cairo_t* cr, const PlotGrid& g, double y) {
  double lx = 20;
  cairo_set_source_rgb(cr, 0, 0, 0);
  text_at(cr, "robots per group:", lx, y, 0.0, 0.5, 13);
  lx += 140;
  for (size_t k = 0; k < g.robots_per_group.size(); ++k) {
    const Rgb c = group_colour(static_cast<int>(k));
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_set_line_width(cr, 3);
    cairo_move_to(cr, lx, y);
    cairo_line_to(cr, lx + 28, y);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text_at(cr, std::to_string(g.robots_per_group[k]), lx + 34, y, 0.0, 0.5, 13);
    lx += 80;
  }
  cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
  text_at(cr, "line: mean; band: ± one standard deviation over trials", 20, y + 24, 0.0, 0.5, 12);
}

}  // namespace

void write_validation_figure(const std::vector<ValidationRow>& rows, bool pc,
                             const std::string& path) {
  const PlotGrid g = plot_grid(rows, pc);
  const int cols = static_cast<int>(g.bollards.size()), nrows = static_cast<int>(g.groups.size());
  const int width = cols * kPanelW, height = kTop + nrows * kPanelH + kLegend;
  Canvas canvas(path, width, height);
  cairo_t* cr = canvas.cr();
  cairo_set_source_rgb(cr, 0, 0, 0);
  text_at(cr,
          pc ? "Clustered proportion pc(t): mean ± std over trials"
             : "Group second moment u(t): mean ± std over trials",
          width / 2.0, 16, 0.5, 0.0, 17);
  for (int gi = 0; gi < nrows; ++gi) {
    for (int bi = 0; bi < cols; ++bi) {
      const int groups = g.groups[static_cast<size_t>(gi)];
      const bool bollards = g.bollards[static_cast<size_t>(bi)];
      const double ox = bi * kPanelW, oy = kTop + gi * kPanelH;
      const PlotArea a{ox + 80, ox + kPanelW - 20, oy + 30, oy + kPanelH - 50, g.t_max, g.y_max};
      draw_panel_axes(
          cr, a, ox, oy,
          std::to_string(groups) + " groups, " + (bollards ? "with bollards" : "no bollards"), pc);
      draw_panel_curves(cr, a, rows, g, groups, bollards, pc);
    }
  }
  draw_legend(cr, g, kTop + nrows * kPanelH + 18.0);
  canvas.finish();
}

}  // namespace swarmgrid
