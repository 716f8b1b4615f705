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

double CostMatrix::mean(int64_t candidate) const {
  double sum = 0;
  for (int64_t s = 0; s < seeds; ++s) sum += (*this)(candidate, s);
  return sum / static_cast<double>(seeds);
}

CostMatrix cost_matrix(const BatchResults& results) {
  if (!complete(results)) throw std::logic_error("cost_matrix of an incomplete batch.");
  return {results.candidates, results.seeds, results.costs};
}

}  // namespace swarmgrid::strategy
