#pragma once

// The paper's numbers (Fig. 1's best cell and cut-off, the clustering it reports at 1800 s, the
// qualitative claims about bollards and group sizes) and the fixed rules that say whether this
// reproduction agrees with each of them. Written before the data they judge; the model is never
// tuned to move a verdict.

#include <optional>
#include <string>
#include <vector>

#include "analysis/heatmap.h"
#include "analysis/table.h"
#include "analysis/validation.h"
#include "sim/scenario.h"

namespace swarmgrid {

// The paper's best controller cell (vl2, vr2) and its clustered proportion at 1800 s with 30
// robots per group and bollards, in percent.
inline constexpr double kPaperBestVl2 = -0.7, kPaperBestVr2 = -1.0;
// The paper's whole controller (vl0, vr0, vl1, vr1, vl2, vr2), also the simulator's default.
inline constexpr sim::Controller kPaperController{-0.7, -1.0,          1.0,
                                                  -1.0, kPaperBestVl2, kPaperBestVr2};
struct PaperPc {
  int groups;
  double pc_percent;
};
inline constexpr PaperPc kPaperPc1800[] = {{3, 100.00}, {5, 99.33}};

// Where the grid's low cost lies, relative to the diagonal vl2 = vr2.
struct GridFacts {
  std::string best;  // "(−0.7, −1)"
  double best_ln = 0;
  bool best_is_paper = false;
  int paper_rank = 0;  // 1 = best; 0 when the paper's cell is not in the grid
  int cells = 0;
  int low_cells = 0, low_above = 0;  // lowest quartile of cells and how many have vl2 > vr2
  double mean_above = 0, mean_below = 0, mean_diag = 0;  // mean ln cost per region
  int n_above = 0, n_below = 0, n_diag = 0;
  double seeds_min = 0, seeds_max = 0;
  // The paper's cell against the best one, in mean cost: how much higher, and in standard
  // errors of the difference (sem_cost of both cells). Unset when either cell is missing.
  std::optional<double> paper_excess;  // paper_mean / best_mean − 1
  std::optional<double> paper_z;       // (paper_mean − best_mean) / √(sem_best² + sem_paper²)
};
// From the heatmap of controller.vl2 × controller.vr2 and its query_cells table.
GridFacts grid_facts(const Heatmap& heatmap, const Table& cells);

// One line of the comparison: what the paper says, what this reproduction measured, and the
// verdict ("agrees", "agrees within noise (≤ 2 standard errors)", "differs", or empty when
// there is nothing to judge).
struct Comparison {
  std::string claim, paper, ours, verdict;
};
// Every claim, in the report's order. `grid` is unset without a grid database, `validation`
// null without a validation database.
std::vector<Comparison> compare_with_paper(const std::optional<GridFacts>& grid,
                                           const std::vector<ValidationRow>* validation);

// "99.33 % ± 0.52" (mean ± std of a pc statistic in percent).
std::string percent_text(const ValidationRow::Stat& s);

}  // namespace swarmgrid
