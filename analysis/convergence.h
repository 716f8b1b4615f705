#pragma once

// A method search's convergence curve: best-so-far ln(mean cost) against simulations used.

#include <cstdint>
#include <string>
#include <vector>

#include "analysis/heatmap.h"
#include "store/store.h"

namespace swarmgrid {

// "Best so far" after a completed batch: the strategy's own incumbent at that step (the
// candidate its stored state names), scored by ln of the mean of its costs over the seeds it
// had been evaluated on by then (results of the batches completed so far, summed in job order).
// It is the strategy's answer at that budget, not the minimum over every candidate seen, so it
// can rise when more seeds show an incumbent was lucky.
struct ConvergencePoint {
  int64_t step = 0;
  int64_t simulations = 0;  // simulations of the completed batches
  int64_t candidate = 0;
  int64_t n = 0;  // the incumbent's results at that step
  double mean_cost = 0, ln_mean_cost = 0;
};

// One point per step whose incumbent has at least one result, in step order.
std::vector<ConvergencePoint> convergence_curve(const std::vector<ConvergenceStep>& steps);

// A curve with the name it is drawn under (the method).
struct ConvergenceLine {
  std::string label;
  std::vector<ConvergencePoint> points;
};

// A horizontal reference: a controller's ln(mean cost) on a grid database.
struct ConvergenceReference {
  std::string label;
  double ln_mean_cost = 0;
};

// The references a paper grid gives (its vl2 × vr2 heatmap): the paper's controller, the cell
// (−0.7, −1.0), and the grid's best cell, each with its ln(mean cost) there; a cell without
// results gives no line.
std::vector<ConvergenceReference> grid_references(const Heatmap& heatmap);

}  // namespace swarmgrid
