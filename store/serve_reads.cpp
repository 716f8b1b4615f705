#include "store/serve_reads.h"

#include <sqlite3.h>

#include <algorithm>
#include <stdexcept>

namespace swarmgrid {
namespace {

// A prepared statement, finalized (and its implicit read transaction ended) at scope exit.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) fail();
  }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  ~Stmt() { sqlite3_finalize(stmt_); }
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc != SQLITE_DONE) fail();
    return false;
  }
  void reset() { sqlite3_reset(stmt_); }
  void bind(int i, int64_t v) { sqlite3_bind_int64(stmt_, i, v); }
  bool null(int i) const { return sqlite3_column_type(stmt_, i) == SQLITE_NULL; }
  int64_t i64(int i) const { return sqlite3_column_int64(stmt_, i); }
  double real(int i) const { return sqlite3_column_double(stmt_, i); }
  std::string text(int i) const {
    const auto* p = sqlite3_column_text(stmt_, i);
    return p ? reinterpret_cast<const char*>(p) : "";
  }

 private:
  [[noreturn]] void fail() const {
    throw std::runtime_error(std::string("SQLite error: ") + sqlite3_errmsg(db_) + ".");
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

void exec(sqlite3* db, const char* sql) {
  char* error = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string why = error ? error : sqlite3_errmsg(db);
    sqlite3_free(error);
    throw std::runtime_error(std::string("SQLite error: ") + why + ".");
  }
}

JobState state_of(const std::string& s) {
  if (s == "leased") return JobState::leased;
  if (s == "done") return JobState::done;
  if (s == "failed") return JobState::failed;
  return JobState::pending;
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
    Stmt q(store.db(), "SELECT MAX(id) FROM results");
    if (q.step() && !q.null(0)) v.last_result_id = q.i64(0);
  }
  Stmt q(store.db(), "SELECT jobs, updated_at FROM searches WHERE id = 1");
  if (q.step()) {
    v.jobs = q.i64(0);
    v.updated_at = q.real(1);
  }
  return v;
}

ReadSnapshot::ReadSnapshot(Store& store) : store_(store) {
  if (sqlite3_get_autocommit(store_.db())) {
    exec(store_.db(), "BEGIN");
    began_ = true;
  }
}

ReadSnapshot::~ReadSnapshot() {
  // A read transaction has nothing to keep: COMMIT only ends it.
  if (began_) sqlite3_exec(store_.db(), "COMMIT", nullptr, nullptr, nullptr);
}

void tally_results_per_worker(Store& store, WorkerTally& tally) {
  Stmt q(store.db(), "SELECT worker, COUNT(*), MAX(id) FROM results WHERE id > ?1 GROUP BY worker");
  q.bind(1, tally.up_to);
  int64_t up_to = tally.up_to;
  while (q.step()) {
    tally.results[q.text(0)] += q.i64(1);
    up_to = std::max(up_to, q.i64(2));
  }
  tally.up_to = up_to;
}

std::vector<WorkerRow> worker_rows(Store& store) {
  std::vector<WorkerRow> out;
  Stmt q(store.db(),
         "SELECT id, host, threads, sim_version, protocol_version, first_seen, last_seen FROM "
         "workers ORDER BY last_seen DESC, id");
  while (q.step()) {
    WorkerRow w;
    w.id = q.text(0);
    w.host = q.text(1);
    w.threads = static_cast<int>(q.i64(2));
    w.sim_version = static_cast<int>(q.i64(3));
    w.protocol_version = static_cast<int>(q.i64(4));
    w.first_seen = q.real(5);
    w.last_seen = q.real(6);
    out.push_back(std::move(w));
  }
  return out;
}

std::vector<ProvenanceRow> provenance_rows(Store& store) {
  std::vector<ProvenanceRow> out;
  Stmt q(store.db(),
         "SELECT id, event, started_at, ended_at, swarmgrid_release, sim_version, "
         "protocol_version, compiler, cxx_flags, command_line, host, pid, jobs_added, requeued "
         "FROM provenance ORDER BY id");
  while (q.step()) {
    ProvenanceRow p;
    p.id = q.i64(0);
    p.event = q.text(1);
    p.started_at = q.real(2);
    p.ended_at = q.null(3) ? 0 : q.real(3);
    p.release = q.text(4);
    p.sim_version = static_cast<int>(q.i64(5));
    p.protocol_version = static_cast<int>(q.i64(6));
    p.compiler = q.text(7);
    p.cxx_flags = q.text(8);
    p.command_line = q.text(9);
    p.host = q.text(10);
    p.pid = q.i64(11);
    p.jobs_added = q.i64(12);
    p.requeued = q.i64(13);
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<FailedJob> failed_jobs(Store& store, int limit) {
  std::vector<FailedJob> out;
  Stmt q(store.db(),
         "SELECT id, key, attempts, error FROM jobs WHERE state = 'failed' ORDER BY id LIMIT ?1");
  q.bind(1, limit);
  while (q.step()) {
    out.push_back({q.i64(0), q.text(1), q.text(3), static_cast<int>(q.i64(2))});
  }
  return out;
}

std::vector<JobAndResult> job_result_rows(Store& store, const std::vector<int64_t>& ids) {
  std::vector<JobAndResult> out;
  Stmt q(store.db(),
         "SELECT j.id, j.seed, j.state, j.attempts, j.error, j.lease_holder, r.job_id, r.cost, "
         "r.d, r.u, r.pc, r.wall_seconds, r.committed_at, r.groups_json, r.worker, "
         "r.worker_host, r.steps FROM jobs j LEFT JOIN results r ON r.job_id = j.id "
         "WHERE j.id = ?1");
  for (int64_t id : ids) {
    q.reset();
    q.bind(1, id);
    if (!q.step()) continue;
    JobAndResult row;
    row.id = q.i64(0);
    row.seed = static_cast<uint64_t>(q.i64(1));
    row.state = state_of(q.text(2));
    row.attempts = static_cast<int>(q.i64(3));
    row.error = q.text(4);
    row.lease_holder = q.text(5);
    row.has_result = !q.null(6);
    if (row.has_result) {
      row.cost = q.real(7);
      row.d = q.real(8);
      row.u = q.real(9);
      row.pc = q.real(10);
      row.wall_seconds = q.real(11);
      row.committed_at = q.real(12);
      row.groups_json = q.text(13);
      row.worker = q.text(14);
      row.worker_host = q.text(15);
      row.steps = q.i64(16);
    }
    out.push_back(std::move(row));
  }
  return out;
}

std::vector<JobSeriesPoint> job_series(Store& store, int64_t id) {
  std::vector<JobSeriesPoint> out;
  Stmt q(store.db(), "SELECT t, d, u, pc, pc_groups_json FROM series WHERE job_id = ?1 ORDER BY t");
  q.bind(1, id);
  while (q.step()) out.push_back({q.real(0), q.real(1), q.real(2), q.real(3), q.text(4)});
  return out;
}

}  // namespace swarmgrid
