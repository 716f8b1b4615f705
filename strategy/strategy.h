#pragma once

// Search strategies: the part of an adaptive search that decides which controllers to simulate
// next. A strategy proposes a batch (a CMA-ES generation, a block of a race, a batch of random
// candidates): a list of candidates, points of a box in R^n, and one list of seeds on which
// every candidate of the batch runs (common random numbers). Job j of a batch is candidate
// j / seeds.size() on seed seeds[j % seeds.size()] ("job order"). The strategy is told the costs
// of a COMPLETED batch as one matrix in job order (candidates x seeds) and then proposes the
// next batch, or none when its budget in simulations is spent. Nothing else reaches it: no
// arrival order, no partial batch, no clock, so its decisions cannot depend on timing.
//
// Its whole state is one JSON value (state()); restore_strategy(state()) gives a strategy that
// proposes the same batches bit for bit (doubles are written so that they read back exactly),
// so a coordinator can store the state after every completed batch and resume from it.
//
// The objective of a candidate is ln(mean cost over its seeds); costs must be finite and > 0.
// Seeds are taken in order from the spec's seed range (first, first + 1, ...): the range must
// hold at least `budget` seeds, which is enough since every seed of a batch costs at least one
// simulation. The strategy's own random numbers come from numeric/rng.h seeded by the method's
// "seed", and its arithmetic uses numeric/portable_math.h, never libm: the same proposals on
// every machine (docs/design.md, "Determinism").
//
// Methods (JSON "method" objects; every key but "name" and "budget" is optional; budget from 1
// to 10,000,000 simulations):
//
//   {"name": "random", "budget": B, "seed": 1, "seeds_per_candidate": 10, "batch": 20}
//     Uniform random candidates in the box, `batch` per batch; every candidate of the whole
//     search runs on the same seeds_per_candidate seeds (the first of the range), so candidates
//     are compared on common seeds. The last batch is cut to fit the budget. Best: the lowest
//     mean cost.
//
//   {"name": "cmaes", "budget": B, "seed": 1, "x0": centre of the box, "sigma0": 0.25,
//    "lambda": 4 + floor(3 ln n), "seeds_min": 5, "seeds_max": 30,
//    "final_race_fraction": 0.15, "final_race_candidates": 10, "final_race_block": 5,
//    "confidence": 0.95}
//     CMA-ES (Hansen 2016, "The CMA Evolution Strategy: A Tutorial", arXiv:1604.00772, with the
//     default parameters of its Table 1, negative weights included) in the box scaled to
//     [0, 1]^n; sigma0 is in that unit scale. Box bounds by the adaptive bound penalty of
//     Hansen, Niederberger, Guzzella & Koumoutsakos 2009 ("A method for handling uncertainty in
//     evolutionary optimization with an application to feedback control of combustion", IEEE
//     TEC 13(1)): a sample outside the box is simulated at its projection onto the box (so a
//     face is reachable exactly) and ranked by ln(mean cost) plus a weighted squared distance
//     to the projection. Every candidate of a generation runs on the same fresh seeds. Noise:
//     (1) the seeds per candidate grow as the search narrows, s = clamp(ceil(seeds_min *
//     sigma0 / (sigma * sqrt(max_i C_ii))), seeds_min, seeds_max); (2) a final race: when the
//     next generation would eat into the last final_race_fraction of the budget, the mean of
//     the distribution and the best candidate of each of the last final_race_candidates - 1
//     generations race on fresh seed blocks of final_race_block seeds (Friedman + Conover
//     elimination as in `race`, first test after one block) until one is left or the budget is
//     spent. Best: the race's candidate with the lowest mean cost on the race's seeds.
//
//   {"name": "race", "budget": B, "seed": 1, "block": 5, "first_test_blocks": 1,
//    "confidence": 0.95, "iterations": floor(2 + log2 n), "min_survivors": floor(2 + log2 n)}
//     Iterated racing as irace (López-Ibáñez, Dubois-Lacoste, Pérez Cáceres, Birattari &
//     Stützle 2016, "The irace package: Iterated racing for automatic algorithm configuration",
//     Operations Research Perspectives 3). Iteration j of N gets B_j = (B - used) / (N - j + 1)
//     simulations and N_j = floor(B_j / (first_test + block * min(5, j))) candidates (first_test
//     = block * first_test_blocks seeds; at most 100,000), the survivors of the previous race
//     (elites) among them. A race runs its alive candidates block by block (block seeds each, fresh
//     seeds per block, every alive candidate on the same seeds); from first_test_blocks blocks on,
//     after every block, the Friedman test with Conover's post-test (Wilcoxon with two left) at
//     `confidence` eliminates candidates. A race stops when min_survivors or fewer remain or
//     its B_j is spent. Iterations after the N-th get all the budget left; the search ends when
//     a race would have no new candidate. New candidates of iteration j > 1: a parent elite chosen
//     with probability proportional to N_elite - rank + 1, each coordinate from a normal around the
//     parent's truncated to the box (by resampling), its sd the parent's times
//     (1 / N_new)^(1 / n); first-iteration candidates are uniform with sd (hi - lo) / 2.
//     Differs from irace's default: races are not elitist (elites are re-run on the new seeds,
//     as irace with elitist = false), and tests come every block of `block` seeds rather than
//     every instance, so that each batch is wide enough for many workers. Best: the survivor
//     of the last race with the lowest mean cost on that race's seeds.

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "strategy/space.h"

namespace swarmgrid::strategy {

struct Batch {
  int64_t index = 0;                            // 0, 1, 2, ... in proposal order
  int64_t generation = 0;                       // CMA-ES generation, race iteration, ...
  std::string phase;                            // "random", "generation", "race", "final race"
  std::vector<int64_t> candidate_ids;           // one per candidate, stable across race blocks
  std::vector<std::vector<double>> candidates;  // points in the box, each of size dim
  std::vector<uint64_t> seeds;                  // every candidate runs on each of them
  int64_t jobs() const { return static_cast<int64_t>(candidates.size() * seeds.size()); }
};

// The strategy's current answer: the candidate it would return if stopped now.
struct Incumbent {
  int64_t id = -1;  // -1 before any batch completed
  std::vector<double> x;
  int64_t seeds = 0;  // how many seeds its mean cost is over
  double mean_cost = 0;
};

// Collects one batch's costs as jobs finish, in any order; the strategy sees only the matrix.
struct BatchResults {
  int64_t candidates = 0;
  int64_t seeds = 0;
  std::vector<double> costs;  // job order
  std::vector<char> have;
  int64_t count = 0;
};
BatchResults start_results(const Batch& batch);
// Records job `job` (job order). A repeated job must bring the same cost (a re-run of a
// deterministic simulation); a different one throws std::invalid_argument.
void record(BatchResults& results, int64_t job, double cost);
bool complete(const BatchResults& results);

// The costs of a completed batch, candidates x seeds in job order.
struct CostMatrix {
  int64_t candidates = 0;
  int64_t seeds = 0;
  std::vector<double> costs;  // costs[candidate * seeds + seed]
  double operator()(int64_t candidate, int64_t seed) const {
    return costs[candidate * seeds + seed];
  }
  // The candidate's mean cost, summed in seed order.
  double mean(int64_t candidate) const;
};
// The cost matrix of a complete batch; throws std::logic_error otherwise.
CostMatrix cost_matrix(const BatchResults& results);

class Strategy {
 public:
  virtual ~Strategy() = default;
  // The batch to run now, nullptr when the search is finished.
  virtual const Batch* pending() const = 0;
  // The costs of the pending batch. Throws std::invalid_argument (nothing changed) on a wrong
  // shape or a cost that is not finite > 0.
  virtual void tell(const CostMatrix& costs) = 0;
  // Everything the strategy knows, as JSON; restore_strategy reads it back.
  virtual nlohmann::json state() const = 0;
  virtual Incumbent best() const = 0;
  virtual int64_t simulations_used() const = 0;
  virtual int64_t budget() const = 0;
  virtual std::string name() const = 0;
  // What a person watching the search reads of the state, bounded whatever the budget (a
  // race lists only its kSurvivorsShown best survivors): its method, phase and generation (a
  // race's iteration), simulations used of the budget, the incumbent, and per method the
  // search distribution (cmaes: mean, step size, the covariance's diagonal and eigenvalues) or
  // the race (its candidates and survivors). docs/dashboard.md (GET /api/db/N/strategy) names
  // every field.
  virtual nlohmann::json summary() const = 0;
};

// The most survivors a race's summary lists (best mean cost first); the count is always given.
inline constexpr int64_t kSurvivorsShown = 20;

// summary() of the strategy whose state() was `state`.
nlohmann::json state_summary(const nlohmann::json& state);

// A new strategy for a spec's "method" over `box`, seeds from `seeds`. Throws
// std::invalid_argument with one sentence naming the offending key ("method key lambda must be
// at least 2.").
std::unique_ptr<Strategy> make_strategy(const nlohmann::json& method, const Box& box,
                                        const SeedRange& seeds);
// The strategy whose state() was `state`.
std::unique_ptr<Strategy> restore_strategy(const nlohmann::json& state);

}  // namespace swarmgrid::strategy
