#pragma once

// The heatmap grid: ln(mean cost) over two axes of a search, the other axes pinned.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "search/spec.h"
#include "store/store.h"

namespace swarmgrid {

struct Heatmap {
  std::string x_label, y_label;                             // column names
  std::vector<Value> x_values, y_values;                    // ascending
  std::vector<std::vector<std::optional<double>>> ln_cost;  // [y][x]; nullopt: no result
  std::vector<std::vector<int64_t>> n;                      // results per cell [y][x]
  int best_x = -1, best_y = -1;                             // cell with the lowest mean cost
  std::string title;
};

// The heatmap of `x_axis` × `y_axis` (column or field names; empty: the first two axes), other
// axes pinned with `fixed` (column or field → value). Throws std::invalid_argument for an
// unknown axis, a bad --fix value, a third axis with more than one value left unpinned, or a
// store without results.
Heatmap build_heatmap(Store& store, const std::string& x_axis, const std::string& y_axis,
                      const std::vector<std::pair<std::string, std::string>>& fixed);

// The grid itself from the costs of the results (any order): mean cost per cell, its log (when
// positive), the result counts and the best cell. No title.
Heatmap heatmap_grid(const AxisField& x, const AxisField& y, const std::vector<CostSample>& costs);

// The lowest and highest ln(mean cost) over the cells with results: the colour scale's ends
// (never equal: a flat map gets a unit range; no cells gives [0, 1]).
std::pair<double, double> ln_cost_range(const Heatmap& heatmap);

}  // namespace swarmgrid
