// The coordinator's door (coordinator/result_check.h) as a function: a real result for a job
// passes, and each thing the simulator could not have produced for that job is refused with a
// sentence naming the field. tests/system/service/door_test.cpp checks the same door through a
// live coordinator.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "coordinator/result_check.h"
#include "search/scenario_json.h"
#include "search/spec.h"
#include "worker/worker.h"

namespace swarmgrid::coordinator {
namespace {

Spec spec_with_series(double series_every) {
  nlohmann::json j = nlohmann::json::parse(R"({"name": "check",
    "scenario": {"groups": 2, "robots_per_group": 3, "arena": 100.0, "duration": 3.0},
    "axes": [{"field": "controller.vl2", "values": [-0.5, 0.5]}], "seeds": 2})");
  if (series_every > 0) j["series_every"] = series_every;
  return parse_spec(j);
}

// What the built-in worker returns for job `index`.
proto::Result real_result(const Spec& spec, int64_t index) {
  const Job job = enumerate_jobs(spec).at(static_cast<size_t>(index));
  proto::Job message;
  message.lease = proto::Lease{index, 1};
  message.seed = job.seed;
  message.scenario = job_scenario_json(spec, job.values);
  message.series_every = spec.series_every;
  return worker::simulate_job(message);
}

TEST(ResultCheck, RealResultsPassWithAndWithoutASeries) {
  for (double every : {0.0, 1.0, 0.5}) {
    const Spec spec = spec_with_series(every);
    const auto jobs = enumerate_jobs(spec);
    for (const Job& job : jobs) {
      const proto::Result r = real_result(spec, job.index);
      EXPECT_EQ(r.series.size(), every > 0 ? static_cast<size_t>(3.0 / every + 1) : 0u);
      EXPECT_EQ(check_result(spec, job, r), "") << "every " << every << " job " << job.index;
    }
  }
}

TEST(ResultCheck, EachImpossibleValueIsRefusedByName) {
  const Spec spec = spec_with_series(1.0);
  const Job job = enumerate_jobs(spec).at(1);
  const proto::Result real = real_result(spec, 1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::pair<std::function<void(proto::Result&)>, std::string>> cases = {
      {[](proto::Result& r) { r.pc = 7; }, "RESULT field 'pc' is 7, not in [0, 1]."},
      {[](proto::Result& r) { r.pc = -0.5; }, "RESULT field 'pc' is -0.5, not in [0, 1]."},
      {[](proto::Result& r) { r.d = -5; }, "RESULT field 'd' is -5, not a number >= 0."},
      {[](proto::Result& r) { r.u = -1e-300; }, "RESULT field 'u' is -1e-300, not a number >= 0."},
      {[](proto::Result& r) { r.cost = -1; }, "RESULT field 'cost' is -1, not a number >= 0."},
      {[&](proto::Result& r) { r.cost = nan; }, "RESULT field 'cost' is not finite."},
      {[&](proto::Result& r) { r.d = inf; }, "RESULT field 'd' is not finite."},
      {[&](proto::Result& r) { r.u_groups[1] = nan; },
       "RESULT field 'u_groups' value 1 is not finite."},
      {[&](proto::Result& r) { r.series[2].pc = -inf; },
       "RESULT series row 2 field 'pc' is not finite."},
      {[&](proto::Result& r) { r.series[3].pc_groups[0] = nan; },
       "RESULT series row 3 field 'pc_groups' value 0 is not finite."},
      {[](proto::Result& r) { r.wall_seconds = -1; },
       "RESULT field 'wall_seconds' is -1, not a number >= 0."},
      {[&](proto::Result& r) { r.wall_seconds = nan; },
       "RESULT field 'wall_seconds' is not finite."},
      {[](proto::Result& r) { r.seed += 1; }, "RESULT field 'seed' is 3, not the job's seed 2."},
      {[](proto::Result& r) { r.sim_version += 1; }, "RESULT field 'sim_version' is 2, not 1."},
      {[](proto::Result& r) { r.steps = 31; },
       "RESULT field 'steps' is 31, not the 30 steps of the job's duration."},
      {[](proto::Result& r) { r.pc_groups.push_back(0.5); },
       "RESULT field 'pc_groups' has 3 values, not one per group (2 groups)."},
      {[](proto::Result& r) { r.d_groups.pop_back(); },
       "RESULT field 'd_groups' has 1 value, not one per group (2 groups)."},
      {[](proto::Result& r) { r.u_groups.clear(); },
       "RESULT field 'u_groups' has 0 values, not one per group (2 groups)."},
      {[](proto::Result& r) { r.u_groups[0] = -2; },
       "RESULT field 'u_groups' value 0 is -2, not a number >= 0."},
      {[](proto::Result& r) { r.pc_groups[1] = 1.25; },
       "RESULT field 'pc_groups' value 1 is 1.25, not in [0, 1]."},
      {[](proto::Result& r) { r.series.resize(1); },
       "RESULT field 'series' has 1 row, not the 4 due (t = 0 to 3 s every 1 s)."},
      {[](proto::Result& r) { r.series.clear(); },
       "RESULT field 'series' has 0 rows, not the 4 due (t = 0 to 3 s every 1 s)."},
      {[](proto::Result& r) { r.series.push_back(r.series.back()); },
       "RESULT field 'series' has 5 rows, not the 4 due (t = 0 to 3 s every 1 s)."},
      {[](proto::Result& r) { r.series[3].t = 3.3; },
       "RESULT series row 3 field 't' is 3.3, not 3."},
      {[](proto::Result& r) { r.series[1].t = std::nextafter(1.0, 2.0); },
       "RESULT series row 1 field 't' is 1.0000000000000002, not 1."},
      {[](proto::Result& r) { r.series[2].pc = 2; },
       "RESULT series row 2 field 'pc' is 2, not in [0, 1]."},
      {[](proto::Result& r) { r.series[0].d = -1; },
       "RESULT series row 0 field 'd' is -1, not a number >= 0."},
      {[](proto::Result& r) { r.series[2].pc_groups.push_back(0.5); },
       "RESULT series row 2 field 'pc_groups' has 3 values, not one per group (2 groups)."},
  };
  ASSERT_EQ(check_result(spec, job, real), "");
  for (const auto& [spoil, sentence] : cases) {
    proto::Result r = real;
    spoil(r);
    EXPECT_EQ(check_result(spec, job, r), sentence);
  }
  // A series where the search records none.
  const Spec plain = spec_with_series(0);
  EXPECT_EQ(check_result(plain, enumerate_jobs(plain).at(1), real),
            "RESULT field 'series' has 4 rows, but the search records no time series.");
}

// A method search's jobs are not in enumerate_jobs: the coordinator makes them from the
// strategy's candidates while the search runs, and the door checks them like any other job.
TEST(ResultCheck, JobsOfAMethodSearchPass) {
  const Spec spec = parse_spec(nlohmann::json::parse(R"({"name": "method-check",
    "scenario": {"groups": 2, "robots_per_group": 3, "arena": 100.0, "duration": 3.0},
    "space": [{"field": "controller.vl2", "min": -1, "max": 1},
              {"field": "controller.vr2", "min": -1, "max": 1}],
    "method": {"name": "random", "budget": 4, "seeds_per_candidate": 2, "batch": 2},
    "seeds": {"first": 1000001, "count": 100}})"));
  ASSERT_TRUE(enumerate_jobs(spec).empty());
  const Job job{
      7, {Value::of(Decimal::parse("-0.123456")), Value::of(Decimal::parse("0.654321"))}, 1000042};
  proto::Job message;
  message.lease = proto::Lease{job.index, 1};
  message.seed = job.seed;
  message.scenario = job_scenario_json(spec, job.values);
  const proto::Result r = worker::simulate_job(message);
  EXPECT_EQ(check_result(spec, job, r), "");
  Job other_seed = job;
  other_seed.seed = 1000043;
  EXPECT_EQ(check_result(spec, other_seed, r),
            "RESULT field 'seed' is 1000042, not the job's seed 1000043.");
}

}  // namespace
}  // namespace swarmgrid::coordinator
