#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "process.h"  // TempDir, from tests/support
#include "search/spec.h"
#include "sim/run.h"
#include "store/store.h"

namespace swarmgrid::test {

inline Provenance test_provenance() {
  return current_provenance(1, "store_test");
}

// What a worker does for one job: run it and package the result.
inline ResultRecord run_job(const Store& store, int64_t id) {
  const Job& job = store.jobs().at(static_cast<size_t>(id));
  sim::RunOptions options;
  options.series_every = store.spec().series_every;
  ResultRecord r;
  r.job_id = id;
  r.run = sim::run(job_scenario(store.spec(), job), job.seed, options);
  r.wall_seconds = 0.001;
  r.worker = "test-worker";
  r.worker_host = "localhost";
  return r;
}

// Runs every pending job and commits all the results in one batch.
inline void fill(Store& store) {
  std::vector<ResultRecord> results;
  for (int64_t id : store.pending_jobs()) results.push_back(run_job(store, id));
  store.commit_results(results);
}

}  // namespace swarmgrid::test
