#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "strategy/strategy.h"

namespace swarmgrid::strategy {

using nlohmann::json;

BatchResults start_results(const Batch& batch) {
  BatchResults results;
  results.candidates = static_cast<int64_t>(batch.candidates.size());
  results.seeds = static_cast<int64_t>(batch.seeds.size());
  results.costs.assign(results.candidates * results.seeds, 0.0);
  results.have.assign(results.costs.size(), 0);
  return results;
}

void record(BatchResults& results, int64_t job, double cost) {
  if (job < 0 || job >= static_cast<int64_t>(results.costs.size())) {
    throw std::invalid_argument("job " + std::to_string(job) + " is not in the batch.");
  }
  if (results.have[job]) {
    if (results.costs[job] != cost) {
      throw std::invalid_argument("job " + std::to_string(job) +
                                  " came back twice with different costs.");
    }
    return;
  }
  results.costs[job] = cost;
  results.have[job] = 1;
  ++results.count;
}

bool complete(const BatchResults& results) {
  return results.count == static_cast<int64_t>(results.costs.size());
}

Eigen::MatrixXd cost_matrix(const BatchResults& results) {
  if (!complete(results)) throw std::logic_error("cost_matrix of an incomplete batch.");
  Eigen::MatrixXd m(results.candidates, results.seeds);
  for (int64_t c = 0; c < results.candidates; ++c) {
    for (int64_t s = 0; s < results.seeds; ++s) m(c, s) = results.costs[c * results.seeds + s];
  }
  return m;
}

std::vector<double> snap(const Box& box, std::vector<double> x) {
  for (int d = 0; d < box.dim(); ++d) {
    if (box.decimals >= 0) {
      const double scale = std::pow(10.0, box.decimals);  // exact for decimals <= 22
      x[d] = std::round(x[d] * scale) / scale;
    }
    x[d] = std::clamp(x[d], box.lo[d], box.hi[d]);
  }
  return x;
}

}  // namespace swarmgrid::strategy
