#include "analysis/convergence.h"

#include <cmath>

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

}  // namespace swarmgrid
