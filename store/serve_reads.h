#pragma once

// The dashboard's reads (`swarmgrid serve`): bounded, read-only queries, each one statement, or
// several in one short read transaction (ReadSnapshot), on the store's connection.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "store/store.h"

namespace swarmgrid {

// What changed since the last look: the newest result row id, the job count (an extension adds
// jobs) and the last write time. Every query the dashboard caches is keyed by it.
struct StoreVersion {
  int64_t last_result_id = 0;
  int64_t jobs = 0;
  double updated_at = 0;
  std::string results_key() const;  // changes when a result lands or jobs are added
  std::string any_key() const;      // changes on any write (leases, heartbeats too)
};
StoreVersion store_version(Store& store);

// One read transaction around several statements, so that they see the same commits. Keep it
// short: a reader holds back the WAL checkpoint (never the writer) while it is open.
class ReadSnapshot {
 public:
  explicit ReadSnapshot(Store& store);
  ~ReadSnapshot();
  ReadSnapshot(const ReadSnapshot&) = delete;
  ReadSnapshot& operator=(const ReadSnapshot&) = delete;

 private:
  Store& store_;
  bool began_ = false;  // false inside an outer snapshot: that one ends the transaction
};

// Results per worker, counted incrementally: each call adds the results committed since the
// last one (row id > up_to), so a poll costs a range scan of the new rows, not of the table.
struct WorkerTally {
  std::map<std::string, int64_t> results;  // by worker id
  int64_t up_to = 0;                       // the largest result row id counted
};
void tally_results_per_worker(Store& store, WorkerTally& tally);
// The workers table, most recently seen first; `results` left 0 (WorkerTally has them).
std::vector<WorkerRow> worker_rows(Store& store);

struct ProvenanceRow {
  int64_t id = 0;
  std::string event;
  double started_at = 0, ended_at = 0;  // ended_at 0: the run did not end cleanly (or runs)
  std::string release, compiler, cxx_flags, command_line, host;
  int sim_version = 0, protocol_version = 0;
  int64_t pid = 0, jobs_added = 0, requeued = 0;
  std::optional<std::string> endpoint;  // what the coordinator bound; unset when unknown
};
std::vector<ProvenanceRow> provenance_rows(Store& store);

struct FailedJob {
  int64_t id = 0;
  std::string key, error;
  int attempts = 0;
};
// The first `limit` failed jobs by id (the jobs_state index makes it cheap on any size).
std::vector<FailedJob> failed_jobs(Store& store, int limit);

// A job's row with its result, when it has one.
struct JobAndResult {
  int64_t id = 0;
  uint64_t seed = 0;
  JobState state = JobState::pending;
  int attempts = 0;
  std::string error, lease_holder;
  bool has_result = false;
  double cost = 0, d = 0, u = 0, pc = 0, wall_seconds = 0, committed_at = 0;
  std::string groups_json, worker, worker_host;
  int64_t steps = 0;
};
// The given jobs (by store id, primary-key lookups), in the order given; unknown ids are left
// out.
std::vector<JobAndResult> job_result_rows(Store& store, const std::vector<int64_t>& ids);

struct JobSeriesPoint {
  double t = 0, d = 0, u = 0, pc = 0;
  std::string pc_groups_json;
};
// A job's time series in time order (empty when the search stores none or it has no result).
std::vector<JobSeriesPoint> job_series(Store& store, int64_t id);

// One strategy_states row of a method search (docs/schema.md): the strategy after `step`
// completed batches.
struct StrategyStateRow {
  int64_t step = 0, first_job = 0, jobs = 0, simulations_used = 0;
  bool finished = false;
  std::optional<int64_t> best_candidate;
  double created_at = 0;
  nlohmann::json state;  // state_json, parsed
};
// How many steps are stored (0 for a grid search, which has no strategy_states table).
int64_t strategy_state_count(Store& store);
// At most `limit` rows from step `from` on, by step (the primary key: cheap at any offset).
std::vector<StrategyStateRow> strategy_state_rows(Store& store, int64_t from, int64_t limit);

}  // namespace swarmgrid
