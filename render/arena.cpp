// Arena snapshots: robots as discs of their group's colour with a heading tick, bollards
// marked, the arena outline; panels in a grid.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "render/canvas.h"
#include "render/render.h"
#include "sim/epuck.h"

namespace swarmgrid {
namespace {

void draw_panel(cairo_t* cr, const ArenaFrame& f, double ox, double oy, int panel_px) {
  const PanelGeometry g = panel_geometry(panel_px, f.arena);
  const double side = f.arena * g.scale;
  cairo_save(cr);
  cairo_translate(cr, ox, oy);
  cairo_set_source_rgb(cr, 0, 0, 0);
  text_at(cr, "t = " + tick_label(f.t) + " s", panel_px / 2.0, g.top / 2.0, 0.5, 0.5,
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
    cairo_arc(cr, px, py, r, 0, 2 * std::numbers::pi);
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
    cairo_arc(cr, px, py, rb + std::max(3.0, 0.5 * rb), 0, 2 * std::numbers::pi);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, std::max(1.2, 0.25 * rb));
    cairo_stroke(cr);
  }
  cairo_restore(cr);
}

}  // namespace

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

std::string file_extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string ext = path.substr(dot);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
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

}  // namespace swarmgrid
