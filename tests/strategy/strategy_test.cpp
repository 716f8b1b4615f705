// The strategies on synthetic noisy objectives, their independence of result order, and the
// exactness of their stored state. Every tolerance and budget here was written down before the
// tests were first run.

#include "strategy/strategy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <functional>
#include <numeric>
#include <random>
#include <set>

#include "numeric/rng.h"
#include "numeric/stats.h"

namespace swarmgrid::strategy {
namespace {

using nlohmann::json;
using Objective = std::function<double(const std::vector<double>&, uint64_t)>;

const Box kBox{std::vector<double>(6, -1.0), std::vector<double>(6, 1.0)};
const SeedRange kSeeds{1000, 1000000};

// A noisy quadratic: (0.05 + |x - c|^2) * exp(0.3 a(seed) + 0.2 b(seed, x)), a and b standard
// normal. The seed's common factor a is what common random numbers cancel; b is noise of the
// candidate's own. The minimiser in the box is the projection of c onto it.
Objective noisy_quadratic(std::vector<double> centre) {
  return [centre](const std::vector<double>& x, uint64_t seed) {
    double q = 0.05;
    uint64_t h = seed * 0x9E3779B97F4A7C15ull;
    for (size_t d = 0; d < x.size(); ++d) {
      q += (x[d] - centre[d]) * (x[d] - centre[d]);
      h ^= std::bit_cast<uint64_t>(x[d]) + 0x632BE59BD9B4E019ull * (d + 1);
      numeric::splitmix64(h);
    }
    numeric::Rng common(seed);
    numeric::Rng own(h);
    return q * std::exp(0.3 * common.normal() + 0.2 * own.normal());
  };
}

double true_q(const std::vector<double>& x, const std::vector<double>& centre) {
  double q = 0.05;
  for (size_t d = 0; d < x.size(); ++d) q += (x[d] - centre[d]) * (x[d] - centre[d]);
  return q;
}

// The costs of the pending batch, recorded job by job in `order` (job order when empty).
CostMatrix evaluate(const Batch& batch, const Objective& f, std::vector<int64_t> order = {}) {
  if (order.empty()) {
    order.resize(batch.jobs());
    std::iota(order.begin(), order.end(), int64_t{0});
  }
  BatchResults results = start_results(batch);
  const auto per = static_cast<int64_t>(batch.seeds.size());
  for (int64_t job : order) {
    EXPECT_FALSE(complete(results));
    record(results, job, f(batch.candidates[job / per], batch.seeds[job % per]));
  }
  return cost_matrix(results);
}

// Runs to the end (or `max_batches`), returning the number of batches told.
int run(Strategy& s, const Objective& f, int max_batches = 1 << 30) {
  int batches = 0;
  while (s.pending() && batches < max_batches) {
    s.tell(evaluate(*s.pending(), f));
    ++batches;
  }
  return batches;
}

double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t d = 0; d < a.size(); ++d) s += (a[d] - b[d]) * (a[d] - b[d]);
  return std::sqrt(s);
}

TEST(Cmaes, ConvergesToAnOptimumInsideTheBox) {
  const std::vector<double> centre{0.3, -0.2, 0.5, -0.6, 0.1, 0.4};
  auto s = make_strategy({{"name", "cmaes"}, {"budget", 8000}, {"seed", 11}}, kBox, kSeeds);
  run(*s, noisy_quadratic(centre));
  EXPECT_LE(s->simulations_used(), 8000);
  const Incumbent best = s->best();
  ASSERT_EQ(best.x.size(), 6u);
  RecordProperty("distance", std::to_string(distance(best.x, centre)));
  EXPECT_LE(distance(best.x, centre), 0.05) << json(best.x).dump();
}

TEST(Cmaes, ConvergesToAnOptimumOnFacesOfTheBox) {
  // The unconstrained minimiser lies outside in four coordinates; the box's minimiser is the
  // paper's controller (-0.7, -1, 1, -1, -0.7, -1), four of its values on faces.
  const std::vector<double> centre{-0.7, -1.3, 1.3, -1.2, -0.7, -1.4};
  const std::vector<double> optimum{-0.7, -1.0, 1.0, -1.0, -0.7, -1.0};
  auto s = make_strategy({{"name", "cmaes"}, {"budget", 8000}, {"seed", 12}}, kBox, kSeeds);
  run(*s, noisy_quadratic(centre));
  const Incumbent best = s->best();
  for (size_t d = 0; d < 6; ++d) {
    EXPECT_GE(best.x[d], -1.0);
    EXPECT_LE(best.x[d], 1.0);
  }
  RecordProperty("distance", std::to_string(distance(best.x, optimum)));
  RecordProperty("best", json(best.x).dump());
  EXPECT_LE(distance(best.x, optimum), 0.05) << json(best.x).dump();
}

TEST(Cmaes, EveryCandidateOfAGenerationRunsOnTheSameFreshSeeds) {
  auto s = make_strategy({{"name", "cmaes"}, {"budget", 3000}}, kBox, kSeeds);
  const Objective f = noisy_quadratic(std::vector<double>(6, 0.0));
  std::set<uint64_t> seen;
  int64_t last_generation = -1;
  while (s->pending()) {
    const Batch& b = *s->pending();
    if (b.phase == "generation") {
      EXPECT_EQ(b.candidates.size(), 9u);  // lambda = 4 + floor(3 ln 6)
      EXPECT_GE(b.seeds.size(), 5u);       // seeds_min
    }
    for (uint64_t seed : b.seeds) {
      EXPECT_TRUE(seen.insert(seed).second) << "seed " << seed << " used twice";
      EXPECT_GE(seed, kSeeds.first);
    }
    if (b.phase == "generation") {
      EXPECT_EQ(b.generation, last_generation + 1);
      last_generation = b.generation;
    }
    s->tell(evaluate(b, f));
  }
  EXPECT_GT(last_generation, 5);
}

TEST(Race, EliminatesAClearlyWorseCandidateInItsFirstBlocks) {
  // Five candidates on five seeds; the last costs 1.5 times the first on every seed, the others
  // are within noise of the first. The first test (after one block) drops the last one.
  numeric::BlockTable table{5, 5, std::vector<double>(25)};
  numeric::Rng rng(5);
  for (size_t s = 0; s < 5; ++s) {
    for (size_t c = 0; c < 4; ++c) table.values[s * 5 + c] = 100 * std::exp(0.05 * rng.normal());
    table.values[s * 5 + 4] = 1.5 * table(s, 0);
  }
  const std::vector<bool> keep = numeric::race_survivors(table, 0.95);
  EXPECT_FALSE(keep[4]);

  // In the race strategy: the first race's worst candidate (by its true cost) is gone by the
  // third block, i.e. eliminated after at most 10 seeds.
  const std::vector<double> centre{0.3, -0.2, 0.5, -0.6, 0.1, 0.4};
  const Objective f = noisy_quadratic(centre);
  auto race = make_strategy({{"name", "race"}, {"budget", 2000}, {"seed", 3}}, kBox, kSeeds);
  const Batch first = *race->pending();
  ASSERT_GE(first.candidates.size(), 10u);
  size_t worst = 0;
  for (size_t i = 0; i < first.candidates.size(); ++i) {
    if (true_q(first.candidates[i], centre) > true_q(first.candidates[worst], centre)) worst = i;
  }
  run(*race, f, 2);
  ASSERT_NE(race->pending(), nullptr);
  const auto& ids = race->pending()->candidate_ids;
  EXPECT_EQ(std::find(ids.begin(), ids.end(), first.candidate_ids[worst]), ids.end());
  EXPECT_LT(ids.size(), first.candidates.size());
}

TEST(Race, FindsTheRegionOfTheOptimumWithinItsBudget) {
  const std::vector<double> centre{0.3, -0.2, 0.5, -0.6, 0.1, 0.4};
  auto race = make_strategy({{"name", "race"}, {"budget", 4000}, {"seed", 4}}, kBox, kSeeds);
  run(*race, noisy_quadratic(centre));
  EXPECT_LE(race->simulations_used(), 4000);
  // A uniform point is at distance ~1.4 on average; after four races the best is near c.
  RecordProperty("distance", std::to_string(distance(race->best().x, centre)));
  EXPECT_LE(distance(race->best().x, centre), 0.5) << json(race->best().x).dump();
}

TEST(Random, CandidatesAreUniformInTheBox) {
  // 2000 candidates, 10 equal bins per coordinate: each coordinate's chi-square statistic (9
  // degrees of freedom) must stay below 27.877, the 0.1 % upper point of the table.
  auto s = make_strategy({{"name", "random"},
                          {"budget", 2000},
                          {"seeds_per_candidate", 1},
                          {"batch", 100},
                          {"seed", 9}},
                         kBox, kSeeds);
  std::vector<std::vector<int>> bins(6, std::vector<int>(10, 0));
  int count = 0;
  std::set<uint64_t> seeds;
  while (s->pending()) {
    const Batch& b = *s->pending();
    for (const auto& x : b.candidates) {
      for (int d = 0; d < 6; ++d) {
        ASSERT_GE(x[d], -1.0);
        ASSERT_LT(x[d], 1.0);
        ++bins[d][std::min(9, static_cast<int>((x[d] + 1.0) / 0.2))];
      }
      ++count;
    }
    seeds.insert(b.seeds.begin(), b.seeds.end());
    s->tell(evaluate(b, [](const std::vector<double>&, uint64_t) { return 1.0; }));
  }
  EXPECT_EQ(count, 2000);
  EXPECT_EQ(seeds.size(), 1u);  // every candidate on the same seed
  for (int d = 0; d < 6; ++d) {
    double chi2 = 0;
    for (int k : bins[d]) chi2 += (k - 200.0) * (k - 200.0) / 200.0;
    EXPECT_LT(chi2, 27.877) << "coordinate " << d;
    EXPECT_GT(numeric::chi_square_sf(chi2, 9), 0.001);
  }
}

TEST(Random, BestIsTheLowestMeanCostAndTheBudgetIsKept) {
  const std::vector<double> centre(6, 0.0);
  auto s = make_strategy({{"name", "random"}, {"budget", 1005}, {"seed", 2}}, kBox, kSeeds);
  const Objective f = noisy_quadratic(centre);
  double lowest = INFINITY;
  while (s->pending()) {
    const CostMatrix costs = evaluate(*s->pending(), f);
    for (int64_t i = 0; i < costs.candidates; ++i) lowest = std::min(lowest, costs.mean(i));
    s->tell(costs);
  }
  EXPECT_EQ(s->simulations_used(), 1000);  // 100 candidates of 10 seeds; 5 left over
  EXPECT_EQ(s->best().mean_cost, lowest);
  EXPECT_EQ(s->best().seeds, 10);
}

const json kMethods[] = {
    {{"name", "random"}, {"budget", 1000}, {"seed", 5}},
    {{"name", "cmaes"}, {"budget", 1500}, {"seed", 6}},
    {{"name", "race"}, {"budget", 1500}, {"seed", 7}},
};

TEST(Order, DecisionsDoNotDependOnTheOrderResultsArrive) {
  const Objective f = noisy_quadratic({0.2, 0.9, -0.4, 1.3, -1.1, 0.0});
  for (const json& method : kMethods) {
    auto in_order = make_strategy(method, kBox, kSeeds);
    auto shuffled = make_strategy(method, kBox, kSeeds);
    std::mt19937_64 shuffle(99);  // the test's own permutations, not the strategy's
    int batches = 0;
    while (in_order->pending()) {
      ASSERT_NE(shuffled->pending(), nullptr);
      const Batch& b = *shuffled->pending();
      std::vector<int64_t> order(b.jobs());
      std::iota(order.begin(), order.end(), int64_t{0});
      std::shuffle(order.begin(), order.end(), shuffle);
      shuffled->tell(evaluate(b, f, order));
      in_order->tell(evaluate(*in_order->pending(), f));
      ASSERT_EQ(in_order->state().dump(), shuffled->state().dump())
          << method["name"] << " batch " << batches;
      ++batches;
    }
    EXPECT_EQ(shuffled->pending(), nullptr);
    EXPECT_GT(batches, 3) << method["name"];
  }
}

TEST(State, ARestoredStrategyProposesExactlyTheSameBatches) {
  const Objective f = noisy_quadratic({0.2, 0.9, -0.4, 1.3, -1.1, 0.0});
  for (const json& method : kMethods) {
    auto original = make_strategy(method, kBox, kSeeds);
    int batch = 0;
    bool saw_final_race = false;
    while (original->pending()) {
      // Through text, as a coordinator stores it in the database.
      const std::string text = original->state().dump();
      auto restored = restore_strategy(json::parse(text));
      ASSERT_EQ(restored->state().dump(), text) << method["name"] << " batch " << batch;
      const Batch& a = *original->pending();
      const Batch& b = *restored->pending();
      EXPECT_EQ(a.index, b.index);
      EXPECT_EQ(a.candidate_ids, b.candidate_ids);
      EXPECT_EQ(a.seeds, b.seeds);
      ASSERT_EQ(a.candidates.size(), b.candidates.size());
      for (size_t i = 0; i < a.candidates.size(); ++i) {
        for (size_t d = 0; d < 6; ++d) {
          EXPECT_EQ(std::bit_cast<uint64_t>(a.candidates[i][d]),
                    std::bit_cast<uint64_t>(b.candidates[i][d]));
        }
      }
      saw_final_race = saw_final_race || a.phase == "final race";
      // Both told the same results: their next states (and so proposals) stay identical.
      const CostMatrix costs = evaluate(a, f);
      original->tell(costs);
      restored->tell(costs);
      ASSERT_EQ(restored->state().dump(), original->state().dump())
          << method["name"] << " after batch " << batch;
      ++batch;
    }
    if (method["name"] == "cmaes") {
      EXPECT_TRUE(saw_final_race);
    }
    EXPECT_EQ(restore_strategy(original->state())->pending(), nullptr);
  }
}

// The summary a person reads: the same from the live strategy and from its stored state, and
// sized by the space and the race cap, whatever the budget spent.
TEST(State, TheSummaryIsTheStoredStatesAndBounded) {
  const Objective f = noisy_quadratic({0.2, 0.9, -0.4, 1.3, -1.1, 0.0});
  for (const json& method : kMethods) {
    auto s = make_strategy(method, kBox, kSeeds);
    int batch = 0;
    while (s->pending()) {
      const json summary = s->summary();
      ASSERT_EQ(state_summary(json::parse(s->state().dump())), summary)
          << method["name"] << " batch " << batch;
      EXPECT_EQ(summary["method"], method["name"]);
      EXPECT_EQ(summary["used"], s->simulations_used());
      EXPECT_EQ(summary["budget"], s->budget());
      EXPECT_LE(summary.dump().size(), 8000u) << summary;
      if (summary.contains("race") && summary["race"].is_object()) {
        EXPECT_LE(summary["race"]["survivors"].size(), static_cast<size_t>(kSurvivorsShown));
        EXPECT_LE(summary["race"]["survivors"].size(), summary["race"]["alive"].get<size_t>());
      }
      if (method["name"] == "cmaes") {
        ASSERT_EQ(summary["mean"].size(), 6u);
        ASSERT_EQ(summary["eigenvalues"].size(), 6u);
        double trace = 0, eigen_sum = 0;
        for (size_t d = 0; d < 6; ++d) {
          trace += summary["covariance_diagonal"][d].get<double>();
          eigen_sum += summary["eigenvalues"][d].get<double>();
          if (d > 0) {
            EXPECT_LE(summary["eigenvalues"][d - 1], summary["eigenvalues"][d]);
          }
          EXPECT_GT(summary["sd"][d].get<double>(), 0);
        }
        EXPECT_NEAR(eigen_sum, trace, 1e-12 * trace);
        if (batch == 0) {
          // Before any batch: C = I, so every eigenvalue is 1 and sd = σ·(hi − lo).
          for (size_t d = 0; d < 6; ++d) {
            EXPECT_EQ(summary["eigenvalues"][d].get<double>(), 1.0);
            EXPECT_EQ(summary["sd"][d].get<double>(), summary["sigma"].get<double>() * 2.0);
          }
        }
      }
      s->tell(evaluate(*s->pending(), f));
      ++batch;
    }
    EXPECT_EQ(s->summary()["finished"], true) << method["name"];
  }
}

TEST(Box, CandidatesAreRoundedToTheSpacesDecimals) {
  Box box = kBox;
  box.decimals = 6;
  const Objective f = noisy_quadratic({0.2, 0.9, -0.4, 1.3, -1.1, 0.0});
  for (const json& method : kMethods) {
    auto s = make_strategy(method, box, kSeeds);
    int batches = 0;
    while (s->pending() && batches < 40) {
      for (const auto& x : s->pending()->candidates) {
        for (double v : x) {
          EXPECT_EQ(std::round(v * 1e6) / 1e6, v) << method["name"];
          EXPECT_LE(std::fabs(v), 1.0);
        }
      }
      s->tell(evaluate(*s->pending(), f));
      ++batches;
    }
    EXPECT_EQ(restore_strategy(json::parse(s->state().dump()))->state(), s->state());
  }
}

TEST(State, DoublesRoundTripBitForBit) {
  const std::vector<double> hard{
      0.1,  1.0 / 3.0,          -2.2250738585072014e-308, 4.9e-324, 1.7976931348623157e308,
      -0.0, 0.30000000000000004};
  const json j = json::parse(json(hard).dump());
  const auto back = j.get<std::vector<double>>();
  for (size_t i = 0; i < hard.size(); ++i) {
    EXPECT_EQ(std::bit_cast<uint64_t>(back[i]), std::bit_cast<uint64_t>(hard[i]));
  }
}

TEST(Errors, BadResultsAreRefusedAndChangeNothing) {
  auto s = make_strategy(kMethods[1], kBox, kSeeds);
  const std::string before = s->state().dump();
  const Batch b = *s->pending();
  const auto rows = static_cast<int64_t>(b.candidates.size());
  const auto cols = static_cast<int64_t>(b.seeds.size());
  const auto ones = [](int64_t r, int64_t c, size_t n) {
    return CostMatrix{r, c, std::vector<double>(n, 1.0)};
  };
  EXPECT_THROW(s->tell(ones(rows + 1, cols, (rows + 1) * cols)), std::invalid_argument);
  EXPECT_THROW(s->tell(ones(rows, cols, rows * cols - 1)), std::invalid_argument);
  CostMatrix costs = ones(rows, cols, rows * cols);
  costs.costs[0] = std::nan("");
  EXPECT_THROW(s->tell(costs), std::invalid_argument);
  costs.costs[0] = 0.0;
  EXPECT_THROW(s->tell(costs), std::invalid_argument);
  EXPECT_EQ(s->state().dump(), before);

  BatchResults results = start_results(b);
  record(results, 0, 2.0);
  record(results, 0, 2.0);  // a re-run of the same job
  EXPECT_THROW(record(results, 0, 3.0), std::invalid_argument);
  EXPECT_THROW(record(results, b.jobs(), 1.0), std::invalid_argument);
  EXPECT_THROW(cost_matrix(results), std::logic_error);
}

TEST(Errors, ADamagedStateIsRefused) {
  json state = make_strategy(kMethods[1], kBox, kSeeds)->state();
  state["cmaes"].erase("covariance");
  EXPECT_THROW(restore_strategy(state), std::invalid_argument);
  EXPECT_THROW(restore_strategy(json{{"method", "annealing"}}), std::invalid_argument);
  EXPECT_THROW(restore_strategy(json::array()), std::invalid_argument);
}

TEST(Errors, BadMethodsGetOneSentence) {
  auto message = [](const json& method, const SeedRange& seeds = kSeeds) {
    try {
      make_strategy(method, kBox, seeds);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({{"name", "annealing"}, {"budget", 10}}),
            "method key name must be one of cmaes, race, random (got \"annealing\").");
  EXPECT_EQ(message({{"name", "cmaes"}, {"budget", 1000}, {"lamda", 8}}),
            "method key lamda is not known to method cmaes.");
  EXPECT_EQ(message({{"name", "cmaes"}, {"budget", 1000}, {"lambda", 1}}),
            "method key lambda must be between 2 and 10000.");
  EXPECT_EQ(message({{"name", "random"}}),
            "method key budget must be a whole number of simulations from 1 to 10000000.");
  EXPECT_EQ(message({{"name", "race"}, {"budget", 20000000}}),
            "method key budget must be a whole number of simulations from 1 to 10000000.");
  EXPECT_EQ(message({{"name", "random"}, {"budget", 100}}, SeedRange{1, 50}),
            "the seed range holds 50 seeds, fewer than the budget of 100 simulations.");
  EXPECT_EQ(message({{"name", "cmaes"}, {"budget", 1000}, {"x0", {0, 0, 0, 0, 0, 2}}}),
            "method key x0[5] is outside the space.");
}

}  // namespace
}  // namespace swarmgrid::strategy
