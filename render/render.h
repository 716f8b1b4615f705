#pragma once

// Presentation, shared by the commands and `swarmgrid report`: arena snapshots (robots as
// coloured discs with a heading tick, bollards marked, the arena outline), the heatmap of
// ln(mean cost) with a colour bar and the diagonal vl2 = vr2, the validation line plots, and
// the text renderings (tables, the terminal heatmap). A figure's file extension picks its
// format: .png (raster) or .svg (vector). cairo stays inside render/ (canvas.h).

#include <string>
#include <utility>
#include <vector>

#include "analysis/heatmap.h"
#include "analysis/table.h"
#include "analysis/validation.h"
#include "sim/world.h"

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
// The figure's caption: the best cell, and "dashed: x = y" when the figure draws the diagonal
// (the two axes' ranges overlap).
std::string heatmap_caption(const Heatmap& heatmap);

// Mean ± std over trials of pc(t) (`pc`) or u(t) for every configuration of a validation
// search: one panel per (groups, bollards), one line per robots-per-group value.
void write_validation_figure(const std::vector<ValidationRow>& rows, bool pc,
                             const std::string& path);

// A text rendering of the heatmap with a legend: ANSI 256-colour cells with `colour`, else a
// digit per cell (0 for the lowest tenth of the range to 9 for the highest), for pipes, files
// and NO_COLOR.
std::string heatmap_ansi(const Heatmap& heatmap, bool colour);

enum class Format { table, csv, json };
// "table", "csv", "json"; throws std::invalid_argument otherwise.
Format parse_format(const std::string& text);
std::string format_table(const Table& table, Format format);

// Lowercase extension including the dot (".png"), empty when none.
std::string file_extension(const std::string& path);

}  // namespace swarmgrid
