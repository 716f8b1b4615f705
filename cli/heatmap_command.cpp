// `swarmgrid heatmap --db FILE [--out FILE.png|FILE.svg]`: the paper's Fig. 1, ln(mean cost) over
// two axes, as a PNG (cairo) or on the terminal.

#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "analysis/heatmap.h"
#include "cli/commands.h"
#include "render/render.h"

namespace swarmgrid::cli {
namespace {

struct HeatmapOptions {
  std::string db, out, x, y;
  std::vector<std::string> fix;
  int width = 900, height = 760;
};

int run_heatmap(const HeatmapOptions& o) {
  std::vector<std::pair<std::string, std::string>> fixed;
  for (const std::string& f : o.fix) {
    const auto eq = f.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == f.size()) {
      throw InputError("--fix must be AXIS=VALUE (e.g. --fix groups=3), not \"" + f + "\".");
    }
    fixed.emplace_back(f.substr(0, eq), f.substr(eq + 1));
  }
  if (o.width < 200 || o.height < 200 || o.width > 10000 || o.height > 10000) {
    throw InputError("--width and --height must be between 200 and 10000 pixels.");
  }
  Store store = Store::open_existing(o.db, false);
  const Heatmap h = build_heatmap(store, o.x, o.y, fixed);
  if (o.out.empty()) {
    // Colour only for a person at a terminal who has not asked for none (https://no-color.org).
    const char* no_color = std::getenv("NO_COLOR");
    const bool colour =
        ::isatty(STDOUT_FILENO) == 1 && (no_color == nullptr || no_color[0] == '\0');
    std::cout << heatmap_ansi(h, colour);
  } else {
    write_heatmap_figure(h, o.out, o.width, o.height);
    std::cout << "wrote " << o.out << " (" << o.width << "x" << o.height << ")\n";
  }
  return 0;
}

}  // namespace

Command add_heatmap_command(CLI::App& app) {
  auto o = std::make_shared<HeatmapOptions>();
  CLI::App* sub = app.add_subcommand(
      "heatmap", "Draw ln(mean cost) over two axes (the paper's Fig. 1), best cell marked.");
  sub->footer(
      "On a terminal the cells are coloured (unless NO_COLOR is set); into a pipe or file each "
      "cell is a digit 0-9 for its tenth of the range. Examples:\n"
      "  swarmgrid heatmap --db demo.db\n"
      "  swarmgrid heatmap --db demo.db --out fig1.png\n"
      "  swarmgrid heatmap --db grid.db --x vl2 --y vr2 --fix groups=3 --out g3.svg");
  sub->add_option("--db", o->db, "The search's SQLite file")->required()->type_name("FILE");
  sub->add_option("--out", o->out,
                  "Write a PNG or SVG (by extension); without it, draw on the terminal")
      ->type_name("FILE.png|FILE.svg");
  sub->add_option("--x", o->x, "Axis across (column or field; default: the spec's first)")
      ->type_name("AXIS");
  sub->add_option("--y", o->y, "Axis up (default: the spec's second)")->type_name("AXIS");
  sub->add_option("--fix", o->fix, "Pin another axis to one value (repeatable)")
      ->type_name("AXIS=VALUE");
  sub->add_option("--width", o->width, "PNG width in pixels (default 900)")->type_name("PX");
  sub->add_option("--height", o->height, "PNG height in pixels (default 760)")->type_name("PX");
  return Command{sub, [o] { return run_heatmap(*o); }};
}

}  // namespace swarmgrid::cli
