#pragma once

#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "common/spec.h"
#include "common/store.h"
#include "sim/run.h"

namespace swarmgrid::test {

// A fresh directory under /tmp, removed with everything in it at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "swarmgrid-test-XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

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
