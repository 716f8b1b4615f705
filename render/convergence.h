#pragma once

// The convergence figure of method searches (render/convergence_figure.cpp).

#include <string>
#include <vector>

#include "analysis/convergence.h"

namespace swarmgrid {

// One line per method search (x: simulations used, y: best-so-far ln mean cost, drawn as a
// step function since the incumbent holds until the next batch completes), a dashed
// horizontal line per reference, a legend and axis labels; PNG or SVG by extension. Throws
// std::invalid_argument (one sentence) when no line has a point or the file cannot be written.
void write_convergence_figure(const std::vector<ConvergenceLine>& lines,
                              const std::vector<ConvergenceReference>& references,
                              const std::string& path, int width = 900, int height = 600);

}  // namespace swarmgrid
