#pragma once

// Cairo drawings shared by `swarmgrid render` and `swarmgrid report`: arena snapshots (robots as
// coloured discs with a heading tick, bollards marked, the arena outline) and the heatmap of
// ln(mean cost) with a colour bar and the diagonal vl2 = vr2. The file extension picks the
// format: .png (raster) or .svg (vector).

#include <string>
#include <utility>
#include <vector>

#include "analysis/query.h"
#include "sim/world.h"

// As cairo.h declares it; cairo stays a private dependency of swarmgrid_common.
typedef struct _cairo cairo_t;

namespace swarmgrid {

// What a snapshot draws, copied out of a World so that frames can be kept and drawn later.
struct ArenaFrame {
  double t = 0;      // simulated seconds
  double arena = 0;  // side, cm
  double robot_radius = 0;
  int groups = 0;
  std::vector<double> x, y, heading;  // per robot: cm, cm, radians
  std::vector<int> group;
  struct Bollard {
    double x = 0, y = 0, r = 0;
    int group = 0;
  };
  std::vector<Bollard> bollards;
};
ArenaFrame capture_frame(const sim::World& world);

// Colour of group g (0-based): ten well-separated colours, then lighter/darker variants.
struct Rgb {
  double r = 0, g = 0, b = 0;
};
Rgb group_colour(int g);
// Text anchored at (x, y): ax, ay in [0, 1] pick the point of the text's box that sits there.
void text_at(cairo_t* cr, const std::string& s, double x, double y, double ax, double ay,
             double size);
// Round tick values (steps of 1, 2, 2.5 or 5 × 10^k) covering [lo, hi], about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target);
// The viridis colour map at t in [0, 1] (the heatmaps' colours, on paper and on a terminal).
Rgb viridis(double t);

// Where the arena square sits inside one panel of `panel_px` × `panel_px` pixels (a title band
// on top, a margin around): arena point (x, y) in cm maps to pixel
// (left + x·scale, top + (arena − y)·scale), y pointing up as in the simulator.
struct PanelGeometry {
  double left = 0, top = 0, scale = 0;  // pixels, pixels per cm
  std::pair<double, double> to_pixel(double x_cm, double y_cm, double arena) const {
    return {left + x_cm * scale, top + (arena - y_cm) * scale};
  }
};
PanelGeometry panel_geometry(int panel_px, double arena);

// Panels in a grid of min(n, columns) columns (columns ≤ 0: min(n, 3)), each panel_px square
// and titled "t = 300 s"; the image is columns·panel_px × rows·panel_px. Panel i's origin is
// ((i % columns)·panel_px, (i / columns)·panel_px). Throws std::invalid_argument (one sentence)
// when the file cannot be written or its extension is neither .png nor .svg.
void write_arena_panels(const std::vector<ArenaFrame>& frames, const std::string& path,
                        int panel_px, int columns = 0, const std::string& title = {});

// The heatmap figure (ln(mean cost) over two axes, colour bar, ticks, best cell ringed, and the
// diagonal x = y when both axes share a range), as PNG or SVG by extension.
void write_heatmap_figure(const Heatmap& heatmap, const std::string& path, int width = 900,
                          int height = 760);

// A coloured (ANSI 256-colour) terminal rendering of the heatmap with a legend.
std::string heatmap_ansi(const Heatmap& heatmap);

// Lowercase extension including the dot (".png"), empty when none.
std::string file_extension(const std::string& path);

}  // namespace swarmgrid
