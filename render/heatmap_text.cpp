// The heatmap of ln(mean cost) as text: on a terminal ANSI 256-colour cells in viridis, else
// (a pipe, a file, NO_COLOR) a digit 0-9 per cell for its tenth of the range; the best cell
// starred, axis labels and a legend.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "analysis/heatmap.h"
#include "render/render.h"

namespace swarmgrid {

std::string heatmap_ansi(const Heatmap& h, bool colour_cells) {
  const size_t nx = h.x_values.size(), ny = h.y_values.size();
  const auto [lo, hi] = ln_cost_range(h);
  // 256-colour cube index of a viridis colour.
  auto colour = [](double t) {
    const Rgb c = viridis(t);
    auto q = [](double v) { return static_cast<int>(std::lround(v * 5)); };
    return 16 + 36 * q(c.r) + 6 * q(c.g) + q(c.b);
  };
  // Without colour a cell shows which tenth of [lo, hi] its value falls in.
  auto digit = [](double t) {
    return static_cast<char>('0' + std::clamp(static_cast<int>(t * 10), 0, 9));
  };
  size_t label_w = 0;
  for (const Value& v : h.y_values) label_w = std::max(label_w, v.str().size());
  size_t cw = 2;
  for (const Value& v : h.x_values) cw = std::max(cw, v.str().size() + 1);
  cw = std::min<size_t>(cw, nx > 12 ? 3 : 5);  // wide grids stay within ~80 columns
  std::ostringstream out;
  out << h.title << "\n";
  out << std::string(label_w, ' ') << "  " << h.y_label << " ↑\n";
  for (size_t r = ny; r-- > 0;) {
    std::string label = h.y_values[r].str();
    out << std::string(label_w - label.size(), ' ') << label << " ";
    for (size_t ix = 0; ix < nx; ++ix) {
      const auto& v = h.ln_cost[r][ix];
      const bool best = static_cast<int>(ix) == h.best_x && static_cast<int>(r) == h.best_y;
      if (v && !colour_cells) {
        std::string cellstr(cw, ' ');
        cellstr[cw / 2] = best ? '*' : digit((*v - lo) / (hi - lo));
        out << cellstr;
      } else if (v) {
        out << "\x1b[48;5;" << colour((*v - lo) / (hi - lo)) << "m";
        out << (best ? "\x1b[38;5;196m" : "");
        std::string cellstr(cw, ' ');
        if (best) cellstr[cw / 2] = '*';
        out << cellstr << "\x1b[0m";
      } else {
        out << std::string(cw / 2, ' ') << '.' << std::string(cw - cw / 2 - 1, ' ');
      }
    }
    out << "\n";
  }
  // x labels: as many as fit under their columns.
  std::string xl(label_w + 1 + nx * cw + 8, ' ');
  size_t next_free = 0;
  for (size_t ix = 0; ix < nx; ++ix) {
    const std::string s = h.x_values[ix].str();
    const size_t pos = label_w + 1 + ix * cw;
    if (pos < next_free) continue;
    xl.replace(pos, s.size(), s);
    next_free = pos + s.size() + 1;
  }
  while (!xl.empty() && xl.back() == ' ') xl.pop_back();
  out << xl << "\n" << std::string(label_w + 1 + nx * cw / 2, ' ') << h.x_label << " →\n";
  // Legend.
  char buf[128];
  out << "ln(mean cost): ";
  std::snprintf(buf, sizeof buf, "%.3f ", lo);
  out << buf;
  if (colour_cells) {
    for (int i = 0; i < 10; ++i) out << "\x1b[48;5;" << colour(i / 9.0) << "m  ";
    out << "\x1b[0m";
  } else {
    out << "0123456789";
  }
  std::snprintf(buf, sizeof buf, " %.3f", hi);
  out << buf << "   (. = no result)\n";
  if (h.best_x >= 0) {
    const auto& v = h.ln_cost[static_cast<size_t>(h.best_y)][static_cast<size_t>(h.best_x)];
    std::snprintf(buf, sizeof buf, "%.3f", v ? *v : 0.0);
    out << "best (*): " << h.x_label << " = " << h.x_values[static_cast<size_t>(h.best_x)].str()
        << ", " << h.y_label << " = " << h.y_values[static_cast<size_t>(h.best_y)].str()
        << ", ln(mean cost) = " << buf << "\n";
  }
  return out.str();
}

}  // namespace swarmgrid
