#include "analysis/convergence.h"

#include <cmath>

#include "analysis/paper.h"

namespace swarmgrid {

std::vector<ConvergencePoint> convergence_curve(const std::vector<ConvergenceStep>& steps) {
  std::vector<ConvergencePoint> out;
  for (const ConvergenceStep& s : steps) {
    if (s.costs.empty()) continue;
    double sum = 0;
    for (double c : s.costs) sum += c;
    ConvergencePoint p;
    p.step = s.step;
    p.simulations = s.simulations_used;
    p.candidate = s.best_candidate;
    p.n = static_cast<int64_t>(s.costs.size());
    p.mean_cost = sum / static_cast<double>(s.costs.size());
    p.ln_mean_cost = std::log(p.mean_cost);
    out.push_back(p);
  }
  return out;
}

std::vector<ConvergenceReference> grid_references(const Heatmap& h) {
  std::vector<ConvergenceReference> out;
  for (size_t y = 0; y < h.y_values.size(); ++y) {
    for (size_t x = 0; x < h.x_values.size(); ++x) {
      if (std::abs(h.x_values[x].to_double() - kPaperBestVl2) < 1e-9 &&
          std::abs(h.y_values[y].to_double() - kPaperBestVr2) < 1e-9 && h.ln_cost[y][x]) {
        out.push_back({"paper's controller, grid cell (-0.7, -1)", *h.ln_cost[y][x]});
      }
    }
  }
  if (h.best_x >= 0) {
    const auto bx = static_cast<size_t>(h.best_x), by = static_cast<size_t>(h.best_y);
    if (h.ln_cost[by][bx]) {
      out.push_back(
          {"grid's best cell (" + h.x_values[bx].str() + ", " + h.y_values[by].str() + ")",
           *h.ln_cost[by][bx]});
    }
  }
  return out;
}

}  // namespace swarmgrid
