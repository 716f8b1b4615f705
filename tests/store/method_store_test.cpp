// A method search in the store: candidates, jobs and the strategy's state written by one
// commit with the updates that lease the new jobs, read back after reopening.

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <string>

#include "sql.h"
#include "store/store.h"
#include "test_util.h"

namespace swarmgrid {
namespace {

using nlohmann::json;
using test::TempDir;

Spec method_spec() {
  return parse_spec(json::parse(R"({"name": "six",
    "scenario": {"groups": 3, "robots_per_group": 4, "arena": 100.0, "duration": 20.0},
    "space": [{"field": "controller.vl2", "min": -1, "max": 1},
              {"field": "controller.vr2", "min": -1, "max": 1}],
    "method": {"name": "random", "budget": 20, "seeds_per_candidate": 2, "batch": 2},
    "seeds": {"first": 1000001, "count": 100}})"));
}

// Two candidates on seeds 7 and 8: jobs first_id .. first_id + 3 in job order.
StrategyStep step_of(int64_t step, int64_t first_id, int64_t first_candidate) {
  StrategyStep s;
  s.step = step;
  s.state = {{"method", "random"}, {"step", step}};
  s.simulations_used = 4 * step;
  s.best_candidate = first_candidate;
  int64_t id = first_id;
  for (int64_t c = first_candidate; c < first_candidate + 2; ++c) {
    const std::vector<Value> values{Value::of(Decimal::parse("-0.7")),
                                    Value::of(Decimal::parse(c % 2 ? "0.123456" : "-1"))};
    s.candidates.push_back({c, step, step, "random", values});
    for (uint64_t seed : {7u, 8u}) {
      s.jobs.push_back(Job{id++, values, seed});
      s.job_candidates.push_back(c);
    }
  }
  return s;
}

TEST(MethodStore, StepsAddCandidatesJobsAndStatesInOneTransaction) {
  TempDir dir;
  const std::string path = dir.file("m.db");
  {
    OpenReport report;
    Store store = Store::open_for_spec(path, method_spec(), test::test_provenance(), {}, &report);
    EXPECT_EQ(report.jobs_added, 0);
    EXPECT_TRUE(store.jobs().empty());
    EXPECT_FALSE(store.last_step().has_value());
    Batch batch;
    batch.steps.push_back(step_of(0, 0, 0));
    batch.updates.push_back({JobUpdate::lease, 2, "w1"});  // a job of the step itself
    store.commit(batch);
    ASSERT_EQ(store.jobs().size(), 4u);
    EXPECT_EQ(store.job_row(2).state, JobState::leased);
    EXPECT_EQ(store.job_id("candidate=1;controller.vl2=-0.7;controller.vr2=0.123456;seed=7"), 2);
    // A result, then the next step.
    store.commit_results({test::run_job(store, 0)});
    Batch next;
    next.steps.push_back(step_of(1, 4, 2));
    store.commit(next);
    EXPECT_EQ(store.jobs().size(), 8u);
  }
  Store store = Store::open_existing(path, false);
  ASSERT_EQ(store.jobs().size(), 8u);
  EXPECT_EQ(store.jobs()[2].values[1].str(), "0.123456");
  EXPECT_EQ(store.jobs()[3].seed, 8u);
  const auto last = store.last_step();
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->step, 1);
  EXPECT_EQ(last->first_job, 4);
  EXPECT_EQ(last->jobs, 4);
  EXPECT_FALSE(last->finished);
  EXPECT_EQ(last->state, (json{{"method", "random"}, {"step", 1}}));
  const auto costs = store.costs(0, 4);
  ASSERT_EQ(costs.size(), 1u);
  EXPECT_EQ(costs[0].first, 0);
  EXPECT_GT(costs[0].second, 0);
  test::SqlFile sql(path);
  EXPECT_EQ(sql.scalar("SELECT count(*) FROM candidates"), 4);
  EXPECT_EQ(sql.scalar("SELECT count(*) FROM jobs WHERE batch = 1 AND candidate IN (2, 3)"), 4);
  EXPECT_EQ(sql.scalar("SELECT jobs FROM searches"), 8);
}

TEST(MethodStore, AFailedCommitAddsNoJob) {
  TempDir dir;
  Store store = Store::open_for_spec(dir.file("m.db"), method_spec(), test::test_provenance(), {});
  Batch batch;
  batch.steps.push_back(step_of(0, 0, 0));
  batch.updates.push_back({JobUpdate::lease, 9, "w1"});  // no such job
  EXPECT_THROW(store.commit(batch), std::invalid_argument);
  EXPECT_TRUE(store.jobs().empty());
  EXPECT_FALSE(store.last_step().has_value());
  // Ids must follow on from the jobs the store has.
  Batch gap;
  gap.steps.push_back(step_of(0, 5, 0));
  EXPECT_THROW(store.commit(gap), std::logic_error);
  EXPECT_TRUE(store.jobs().empty());
}

}  // namespace
}  // namespace swarmgrid
