#pragma once

// The one drawing target of every figure, and the drawing helpers they share. Internal to
// render/ (the only folder that includes <cairo.h>).

#include <cairo.h>

#include <cstdio>
#include <string>
#include <vector>

namespace swarmgrid {

// One drawing target: an image surface written as PNG by finish(), or an SVG file surface,
// picked by the file's extension. Starts white, with the figures' font selected. A missing
// folder on the path is created, as `render --frames` and `report --out` do. Throws
// std::invalid_argument (one sentence, with the OS's reason) for another extension or a file
// that cannot be written.
class Canvas {
 public:
  Canvas(const std::string& path, int width, int height);
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;
  ~Canvas();
  cairo_t* cr() const { return cr_; }
  // Writes the file; throws with one sentence on failure.
  void finish();

 private:
  std::string path_;
  bool svg_ = false;
  std::FILE* file_ = nullptr;  // opened here so that a failure has the OS's reason
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
};

// Text anchored at (x, y): ax, ay in [0, 1] pick the point of the text's box that sits there.
void text_at(cairo_t* cr, const std::string& s, double x, double y, double ax, double ay,
             double size);
// Text turned by `angle` (radians, as cairo turns: positive is clockwise on screen) about its
// centre at (x, y).
void rotated_text(cairo_t* cr, const std::string& s, double x, double y, double angle, double size);
// Round tick values (steps of 1, 2, 2.5 or 5 × 10^k) covering [lo, hi], about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target);
// A tick label: printf("%g").
std::string tick_label(double v);

}  // namespace swarmgrid
