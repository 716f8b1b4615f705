#pragma once

// Read-side of the store: per-cell aggregates (`swarmgrid query cells`), raw rows
// (`swarmgrid query jobs`) and the heatmap of ln(mean cost) (`swarmgrid heatmap`).

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "store/store.h"

namespace swarmgrid {

enum class Format { table, csv, json };
// "table", "csv", "json"; throws std::invalid_argument otherwise.
Format parse_format(const std::string& text);

// A generic result table: column names and rows of JSON scalars (numbers, strings, null).
struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<nlohmann::json>> rows;
};
std::string format_table(const Table& table, Format format);

// One row per parameter cell that has at least one result: the axis columns (named after the
// axes), n, mean_cost, std_cost (sample, n − 1; null when n = 1), sem_cost (std/√n), min_cost,
// mean_pc. Rows in axis-value order.
Table query_cells(Store& store);
// Every job with its result metrics (jobs without a result are left out unless
// `include_unfinished`): id, axis columns, seed, state, attempts, cost, d, u, pc, groups,
// wall_seconds, worker, worker_host, sim_version.
Table query_jobs(Store& store, bool include_unfinished = false);

// ln(mean cost) over two axes; other axes pinned with `fixed` (column or field → value).
struct Heatmap {
  std::string x_label, y_label;                             // column names
  std::vector<Value> x_values, y_values;                    // ascending
  std::vector<std::vector<std::optional<double>>> ln_cost;  // [y][x]; nullopt: no result
  std::vector<std::vector<int64_t>> n;                      // results per cell [y][x]
  int best_x = -1, best_y = -1;                             // cell with the lowest mean cost
  std::string title;
};
// Throws std::invalid_argument for an unknown axis, a bad --fix value, a third axis with more
// than one value left unpinned, or a store without results.
Heatmap build_heatmap(Store& store, const std::string& x_axis, const std::string& y_axis,
                      const std::vector<std::pair<std::string, std::string>>& fixed);
// The lowest and highest ln(mean cost) over the cells with results: the colour scale's ends
// (never equal: a flat map gets a unit range; no cells gives [0, 1]).
std::pair<double, double> ln_cost_range(const Heatmap& heatmap);
// The figure is drawn by write_heatmap_figure and the terminal text by heatmap_ansi
// (render/render.h).

}  // namespace swarmgrid
