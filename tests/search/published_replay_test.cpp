// Every published method search (docs/results/) is its strategy's own output: a fresh strategy
// (make_strategy from the stored spec's method and box), told the stored costs of each batch in
// job order, proposes exactly the stored batches, batch by batch (the same candidates with the
// same ids and coordinates, on the same seeds, in the same job order; a new candidate with the
// phase and generation the candidates table records), reports the stored simulations used and
// incumbent after every batch, finishes where the store says, and names the stored answer
// (strategy_states.best_candidate). So the controllers the study reports were found by the
// search, and any change to strategy/ that would propose other candidates (another libm, say)
// fails here, naming the first batch that differs.
//
// The databases are read with plain SQL (tests/support/sql.h), never through store/.

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "process.h"
#include "search/spec.h"
#include "sql.h"
#include "strategy/strategy.h"

namespace swarmgrid {
namespace {

using nlohmann::json;
using test::SqlFile;

const std::filesystem::path kResults = std::filesystem::path(SWARMGRID_SOURCE_DIR) / "docs/results";

// One stored job of a batch, in store id (= job) order.
struct StoredJob {
  int64_t id = 0, batch = 0, candidate = 0;
  uint64_t seed = 0;
  std::vector<double> x;  // the candidate's coordinates, space order
  bool has_cost = false;
  double cost = 0;
};

std::string hex(double v) {
  std::ostringstream s;
  s << v << " (" << std::hexfloat << v << ")";
  return s.str();
}

std::string where_batch(const strategy::Batch& b) {
  return "batch " + std::to_string(b.index) + " (" + b.phase + ", generation " +
         std::to_string(b.generation) + ")";
}

// How the stored batch differs from the proposed one; empty when they are the same.
std::string batch_difference(const SqlFile& db, const strategy::Batch& batch,
                             const std::vector<StoredJob>& jobs, int64_t step) {
  const std::string at = where_batch(batch) + ", stored step " + std::to_string(step);
  if (batch.index != step) return at + ": the strategy numbers it " + std::to_string(batch.index);
  if (static_cast<int64_t>(jobs.size()) != batch.jobs()) {
    return at + ": " + std::to_string(jobs.size()) + " jobs stored, " +
           std::to_string(batch.jobs()) + " proposed (" + std::to_string(batch.candidates.size()) +
           " candidates x " + std::to_string(batch.seeds.size()) + " seeds)";
  }
  const size_t seeds = batch.seeds.size();
  for (size_t j = 0; j < jobs.size(); ++j) {
    const StoredJob& s = jobs[j];
    const size_t c = j / seeds;
    const std::string job =
        at + ", job " + std::to_string(j) + " (store id " + std::to_string(s.id) + ")";
    if (s.batch != step) return job + ": stored in batch " + std::to_string(s.batch);
    if (s.candidate != batch.candidate_ids[c]) {
      return job + ": candidate " + std::to_string(s.candidate) + " stored, " +
             std::to_string(batch.candidate_ids[c]) + " proposed";
    }
    if (s.seed != batch.seeds[j % seeds]) {
      return job + ": seed " + std::to_string(s.seed) + " stored, " +
             std::to_string(batch.seeds[j % seeds]) + " proposed";
    }
    for (size_t k = 0; k < s.x.size(); ++k) {
      if (s.x[k] != batch.candidates[c].at(k)) {
        return job + ", candidate " + std::to_string(s.candidate) + ": coordinate " +
               std::to_string(k) + " stored " + hex(s.x[k]) + ", proposed " +
               hex(batch.candidates[c][k]);
      }
    }
    if (!s.has_cost) return job + ": no stored result, so nothing to tell the strategy";
  }
  // A candidate first run in this batch: the candidates table records this batch's phase and
  // generation for it.
  for (const int64_t id : batch.candidate_ids) {
    const auto rows =
        db.rows("SELECT batch, generation, phase FROM candidates WHERE id = " + std::to_string(id));
    if (rows.empty()) return at + ": candidate " + std::to_string(id) + " is not stored";
    if (std::stoll(rows[0][0]) != step) continue;
    if (std::stoll(rows[0][1]) != batch.generation || rows[0][2] != batch.phase) {
      return at + ": candidate " + std::to_string(id) + " stored as " + rows[0][2] +
             ", generation " + rows[0][1];
    }
  }
  return "";
}

// Replays the method search in `path`; the first difference, or empty.
std::string replay(const std::filesystem::path& path, int64_t* batches_replayed) {
  const SqlFile db(path);
  const Spec spec = parse_spec(json::parse(db.rows("SELECT spec_json FROM searches")[0][0]));
  const MethodSearch* search = spec.method_search();
  if (search == nullptr) return path.string() + " is not a method search";
  std::unique_ptr<strategy::Strategy> strategy =
      strategy::make_strategy(search->method, search_box(*search),
                              strategy::SeedRange{search->seed_first, search->seed_count});
  std::string columns;
  for (const SpaceField& f : search->space) columns += ", j.\"" + f.axis.column + "\"";
  const auto steps = db.rows(
      "SELECT step, first_job, jobs, finished, simulations_used, COALESCE(best_candidate, -1) "
      "FROM strategy_states ORDER BY step");
  if (steps.empty()) return path.string() + " has no strategy state";
  for (size_t k = 0; k < steps.size(); ++k) {
    const int64_t step = std::stoll(steps[k][0]), first = std::stoll(steps[k][1]),
                  count = std::stoll(steps[k][2]);
    const bool finished = steps[k][3] == "1";
    const std::string at =
        (k == 0 ? std::string("before batch 0") : "after batch " + std::to_string(k - 1)) +
        " (stored step " + steps[k][0] + ")";
    if (step != static_cast<int64_t>(k)) return at + ": the steps are not 0, 1, 2, ...";
    const strategy::Batch* batch = strategy->pending();
    if (finished != (batch == nullptr)) {
      return at + ": the store says the search " + (finished ? "finished" : "goes on") +
             ", the strategy " + (batch ? "proposes " + where_batch(*batch) : "has finished");
    }
    if (std::stoll(steps[k][4]) != strategy->simulations_used()) {
      return at + ": " + steps[k][4] + " simulations used stored, " +
             std::to_string(strategy->simulations_used()) + " by the strategy";
    }
    if (std::stoll(steps[k][5]) != strategy->best().id) {
      return at + ": incumbent " + steps[k][5] + " stored, " + std::to_string(strategy->best().id) +
             " by the strategy";
    }
    if (batch == nullptr) {
      if (k + 1 != steps.size()) return at + ": stored steps after the search finished";
      *batches_replayed = static_cast<int64_t>(k);
      return "";
    }
    std::vector<StoredJob> jobs;
    for (const auto& r : db.reals("SELECT j.id, j.batch, j.candidate, j.seed, r.job_id IS NOT "
                                  "NULL, COALESCE(r.cost, 0)" +
                                  columns +
                                  " FROM jobs j LEFT JOIN results r ON r.job_id = j.id WHERE "
                                  "j.id >= " +
                                  std::to_string(first) + " AND j.id < " +
                                  std::to_string(first + count) + " ORDER BY j.id")) {
      StoredJob s;
      s.id = static_cast<int64_t>(r[0]);
      s.batch = static_cast<int64_t>(r[1]);
      s.candidate = static_cast<int64_t>(r[2]);
      s.has_cost = r[4] != 0;
      s.cost = r[5];
      s.x.assign(r.begin() + 6, r.end());
      jobs.push_back(std::move(s));
    }
    // Seeds are integers up to 2^63: read them as integers, not through a double.
    const auto seeds = db.rows("SELECT seed FROM jobs WHERE id >= " + std::to_string(first) +
                               " AND id < " + std::to_string(first + count) + " ORDER BY id");
    for (size_t j = 0; j < jobs.size() && j < seeds.size(); ++j) {
      jobs[j].seed = std::stoull(seeds[j][0]);
    }
    if (std::string d = batch_difference(db, *batch, jobs, step); !d.empty()) return d;
    // Told as the coordinator tells it: the costs in job order, as one matrix.
    strategy::BatchResults results = strategy::start_results(*batch);
    for (size_t j = 0; j < jobs.size(); ++j) {
      strategy::record(results, static_cast<int64_t>(j), jobs[j].cost);
    }
    strategy->tell(strategy::cost_matrix(results));
  }
  return "the last stored step (" + steps.back()[0] + ") is not finished: the search is incomplete";
}

void expect_replays(const char* file, int64_t expected_batches) {
  int64_t batches = -1;
  const std::string difference = replay(kResults / file, &batches);
  EXPECT_EQ(difference, "") << file << ": the replayed strategy departs from the store first at "
                            << difference;
  EXPECT_EQ(batches, expected_batches) << file;
}

// The answer the replay names is the one the study reports as B (the headline) and R (the race).
std::vector<double> stored_answer(const char* file) {
  const SqlFile db(kResults / file);
  const Spec spec = parse_spec(json::parse(db.rows("SELECT spec_json FROM searches")[0][0]));
  std::string columns;
  for (const SpaceField& f : spec.method_search()->space) {
    columns += std::string(columns.empty() ? "" : ", ") + "c.\"" + f.axis.column + "\"";
  }
  return db
      .reals("SELECT " + columns +
             " FROM candidates c WHERE c.id = (SELECT best_candidate FROM strategy_states "
             "ORDER BY step DESC LIMIT 1)")
      .at(0);
}

TEST(PublishedReplay, HeadlineSearchIsItsStrategysOwnOutput) {
  expect_replays("controller-6d/headline-cmaes.db", 126);
  // B, as docs/results/controller-6d reports it.
  EXPECT_EQ(stored_answer("controller-6d/headline-cmaes.db"),
            (std::vector<double>{-0.48511, -0.967787, 1.0, 0.400741, 0.944804, -1.0}));
}

TEST(PublishedReplay, ComparisonSearchesAreTheirStrategiesOwnOutput) {
  const SqlFile cmaes(kResults / "controller-6d/compare-cmaes.db");
  const SqlFile race(kResults / "controller-6d/compare-race.db");
  const SqlFile random(kResults / "controller-6d/compare-random.db");
  // The number of batches each search ran, from its own last step.
  const auto batches = [](const SqlFile& db) {
    return db.scalar("SELECT max(step) FROM strategy_states");
  };
  expect_replays("controller-6d/compare-cmaes.db", batches(cmaes));
  expect_replays("controller-6d/compare-race.db", batches(race));
  expect_replays("controller-6d/compare-random.db", batches(random));
  // R, the race's answer.
  EXPECT_EQ(stored_answer("controller-6d/compare-race.db"),
            (std::vector<double>{-0.546776, -0.327023, -0.759652, 0.991664, -0.922092, -0.343068}));
}

// The replay can fail, and says where: in a copy, one stored coordinate changed is named in its
// own batch; stored costs that change the ranking of a batch make the next batch differ.
TEST(PublishedReplay, AChangedCopyFailsAtTheFirstBatchThatDiffers) {
  const test::TempDir dir;
  const std::filesystem::path copy = dir / "compare-cmaes.db";
  std::filesystem::copy_file(kResults / "controller-6d/compare-cmaes.db", copy);
  {
    SqlFile db(copy, true);
    db.exec(
        "UPDATE jobs SET \"vl1\" = \"vl1\" / 2 WHERE id = (SELECT first_job + 3 FROM "
        "strategy_states WHERE step = 5)");
  }
  int64_t batches = -1;
  std::string d = replay(copy, &batches);
  EXPECT_EQ(d.rfind("batch 5 (generation, generation 5), stored step 5, job 3 ", 0), 0u) << d;
  EXPECT_NE(d.find("coordinate 2 stored"), std::string::npos) << d;
  {
    SqlFile db(copy, true);
    db.exec(
        "UPDATE jobs SET \"vl1\" = \"vl1\" * 2 WHERE id = (SELECT first_job + 3 FROM "
        "strategy_states WHERE step = 5)");
    // CMA-ES sees only ranks: make the worst candidate of batch 2 the best.
    db.exec(
        "UPDATE results SET cost = 1 WHERE job_id IN (SELECT id FROM jobs WHERE batch = 2 AND "
        "candidate = (SELECT j.candidate FROM jobs j JOIN results r ON r.job_id = j.id WHERE "
        "j.batch = 2 GROUP BY j.candidate ORDER BY avg(r.cost) DESC LIMIT 1))");
  }
  d = replay(copy, &batches);
  EXPECT_TRUE(d.rfind("batch 3 ", 0) == 0 || d.rfind("after batch 2 ", 0) == 0) << d;
  std::cout << "  the replay of the changed copy: " << d << std::endl;
}

}  // namespace
}  // namespace swarmgrid
