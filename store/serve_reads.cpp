#include "store/serve_reads.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "store/statement.h"

namespace swarmgrid {

using namespace store_sql;

// The connection of a Store, for the reads below (Store names this struct a friend).
struct DashboardReads {
  static sqlite3* db(Store& store) { return store.db_; }
  static std::string endpoint_column(const Store& store) {
    return store.endpoint_column("provenance");
  }
};

namespace {

JobState state_of(const std::string& s) {
  if (s == "leased") return JobState::leased;
  if (s == "done") return JobState::done;
  if (s == "failed") return JobState::failed;
  return JobState::pending;
}

sqlite3* db_of(Store& store) {
  return DashboardReads::db(store);
}

}  // namespace

std::string StoreVersion::results_key() const {
  return std::to_string(last_result_id) + "/" + std::to_string(jobs);
}

std::string StoreVersion::any_key() const {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6f", updated_at);
  return results_key() + "/" + buf;
}

StoreVersion store_version(Store& store) {
  StoreVersion v;
  ReadSnapshot snapshot(store);
  {
    // MAX of the rowid is one b-tree descent, whatever the table's size.
    Statement q(db_of(store), "SELECT MAX(id) FROM results");
    if (q.step() && !q.col_null(0)) v.last_result_id = q.col_int(0);
  }
  Statement q(db_of(store), "SELECT jobs, updated_at FROM searches WHERE id = 1");
  if (q.step()) {
    v.jobs = q.col_int(0);
    v.updated_at = q.col_double(1);
  }
  return v;
}

ReadSnapshot::ReadSnapshot(Store& store) : store_(store) {
  if (sqlite3_get_autocommit(db_of(store_))) {
    exec(db_of(store_), "BEGIN");
    began_ = true;
  }
}

ReadSnapshot::~ReadSnapshot() {
  // A read transaction has nothing to keep: COMMIT only ends it.
  if (began_) sqlite3_exec(db_of(store_), "COMMIT", nullptr, nullptr, nullptr);
}

void tally_results_per_worker(Store& store, WorkerTally& tally) {
  Statement q(db_of(store),
              "SELECT worker, COUNT(*), MAX(id) FROM results WHERE id > ?1 GROUP BY worker");
  q.bind(1, tally.up_to);
  int64_t up_to = tally.up_to;
  while (q.step()) {
    tally.results[q.col_text(0)] += q.col_int(1);
    up_to = std::max(up_to, q.col_int(2));
  }
  tally.up_to = up_to;
}

std::vector<WorkerRow> worker_rows(Store& store) {
  return store.workers(false);
}

std::vector<ProvenanceRow> provenance_rows(Store& store) {
  std::vector<ProvenanceRow> out;
  Statement q(
      db_of(store),
      "SELECT id, event, started_at, ended_at, swarmgrid_release, sim_version, "
      "protocol_version, compiler, cxx_flags, command_line, host, pid, jobs_added, requeued, " +
          DashboardReads::endpoint_column(store) + " FROM provenance ORDER BY id");
  while (q.step()) {
    ProvenanceRow p;
    p.id = q.col_int(0);
    p.event = q.col_text(1);
    p.started_at = q.col_double(2);
    p.ended_at = q.col_null(3) ? 0 : q.col_double(3);
    p.release = q.col_text(4);
    p.sim_version = static_cast<int>(q.col_int(5));
    p.protocol_version = static_cast<int>(q.col_int(6));
    p.compiler = q.col_text(7);
    p.cxx_flags = q.col_text(8);
    p.command_line = q.col_text(9);
    p.host = q.col_text(10);
    p.pid = q.col_int(11);
    p.jobs_added = q.col_int(12);
    p.requeued = q.col_int(13);
    if (!q.col_null(14)) p.endpoint = q.col_text(14);
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<FailedJob> failed_jobs(Store& store, int limit) {
  std::vector<FailedJob> out;
  Statement q(
      db_of(store),
      "SELECT id, key, attempts, error FROM jobs WHERE state = 'failed' ORDER BY id LIMIT ?1");
  q.bind(1, limit);
  while (q.step()) {
    out.push_back({q.col_int(0), q.col_text(1), q.col_text(3), static_cast<int>(q.col_int(2))});
  }
  return out;
}

std::vector<JobAndResult> job_result_rows(Store& store, const std::vector<int64_t>& ids) {
  std::vector<JobAndResult> out;
  Statement q(
      db_of(store),
      "SELECT j.id, j.seed, j.state, j.attempts, j.error, j.lease_holder, r.job_id, r.cost, "
      "r.d, r.u, r.pc, r.wall_seconds, r.committed_at, r.groups_json, r.worker, "
      "r.worker_host, r.steps FROM jobs j LEFT JOIN results r ON r.job_id = j.id "
      "WHERE j.id = ?1");
  for (int64_t id : ids) {
    q.reset();
    q.bind(1, id);
    if (!q.step()) continue;
    JobAndResult row;
    row.id = q.col_int(0);
    row.seed = static_cast<uint64_t>(q.col_int(1));
    row.state = state_of(q.col_text(2));
    row.attempts = static_cast<int>(q.col_int(3));
    row.error = q.col_text(4);
    row.lease_holder = q.col_text(5);
    row.has_result = !q.col_null(6);
    if (row.has_result) {
      row.cost = q.col_double(7);
      row.d = q.col_double(8);
      row.u = q.col_double(9);
      row.pc = q.col_double(10);
      row.wall_seconds = q.col_double(11);
      row.committed_at = q.col_double(12);
      row.groups_json = q.col_text(13);
      row.worker = q.col_text(14);
      row.worker_host = q.col_text(15);
      row.steps = q.col_int(16);
    }
    out.push_back(std::move(row));
  }
  return out;
}

std::vector<JobSeriesPoint> job_series(Store& store, int64_t id) {
  std::vector<JobSeriesPoint> out;
  Statement q(db_of(store),
              "SELECT t, d, u, pc, pc_groups_json FROM series WHERE job_id = ?1 ORDER BY t");
  q.bind(1, id);
  while (q.step())
    out.push_back(
        {q.col_double(0), q.col_double(1), q.col_double(2), q.col_double(3), q.col_text(4)});
  return out;
}

int64_t strategy_state_count(Store& store) {
  if (!store.spec().method_search()) return 0;
  Statement q(db_of(store), "SELECT COUNT(*) FROM strategy_states");
  return q.step() ? q.col_int(0) : 0;
}

std::vector<StrategyStateRow> strategy_state_rows(Store& store, int64_t from, int64_t limit) {
  std::vector<StrategyStateRow> out;
  if (!store.spec().method_search()) return out;
  Statement q(db_of(store),
              "SELECT step, first_job, jobs, finished, simulations_used, best_candidate, "
              "created_at, state_json FROM strategy_states WHERE step >= ?1 ORDER BY step "
              "LIMIT ?2");
  q.bind(1, from).bind(2, limit);
  while (q.step()) {
    StrategyStateRow r;
    r.step = q.col_int(0);
    r.first_job = q.col_int(1);
    r.jobs = q.col_int(2);
    r.finished = q.col_int(3) != 0;
    r.simulations_used = q.col_int(4);
    if (!q.col_null(5)) r.best_candidate = q.col_int(5);
    r.created_at = q.col_double(6);
    try {
      r.state = nlohmann::json::parse(q.col_text(7));
    } catch (const nlohmann::json::exception&) {
      throw std::runtime_error(store.path() + ": the strategy state of step " +
                               std::to_string(r.step) + " is not valid JSON.");
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace swarmgrid
