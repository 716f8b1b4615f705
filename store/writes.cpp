// Writing a store: one transaction per batch of lease changes, results and worker sightings,
// and the check of a result before it is accepted.

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/text.h"
#include "sim/run.h"
#include "sim/version.h"
#include "store/prepared.h"
#include "store/schema.h"
#include "store/statement.h"
#include "store/store.h"

namespace swarmgrid {
namespace {

using nlohmann::json;
using namespace store_sql;

json groups_json(const sim::Snapshot& s) {
  return json{{"d", s.d_groups}, {"u", s.u_groups}, {"pc", s.pc_groups}};
}

// Everything in a batch is checked before anything is written: a bad item must not leave half
// a batch behind (the transaction would roll it back anyway; this keeps the message clear).
// `known_jobs` is how many jobs the store holds before the batch's steps add theirs.
void check_batch(const Batch& batch, const Spec& spec, int64_t known_jobs) {
  if (!batch.steps.empty() && !spec.method_search()) {
    throw std::logic_error("strategy steps committed to a grid search");
  }
  int64_t njobs = known_jobs;
  for (const StrategyStep& step : batch.steps) {
    for (const Job& job : step.jobs) {
      if (job.index != njobs++)
        throw std::logic_error("a strategy step's job ids do not follow on");
    }
    if (step.job_candidates.size() != step.jobs.size()) {
      throw std::logic_error("a strategy step needs one candidate per job");
    }
  }
  auto check_id = [&](int64_t id) {
    if (id < 0 || id >= njobs) {
      throw std::invalid_argument("job " + std::to_string(id) + " is not a job of search \"" +
                                  spec.name + "\".");
    }
  };
  for (const JobUpdate& u : batch.updates) check_id(u.job_id);
  for (const ResultRecord& r : batch.results) {
    check_id(r.job_id);
    // The coordinator's door refused these already; this guard keeps a store written by any
    // other caller just as clean, with the same rule.
    if (!sim::non_finite_metric(r.run).empty() || !std::isfinite(r.wall_seconds)) {
      throw std::invalid_argument("the result of job " + std::to_string(r.job_id) +
                                  " has a non-finite metric.");
    }
  }
}

// Leases taken and released, and errors counted (a job failing for good is reported).
void write_updates(HotStatements& st, const std::vector<JobUpdate>& updates, int max_attempts,
                   double now, BatchReport& report) {
  for (const JobUpdate& u : updates) {
    switch (u.kind) {
      case JobUpdate::lease:
        st.lease.bind(1, u.text).bind(2, now).bind(3, u.job_id).run();
        break;
      case JobUpdate::release:
        st.release.bind(1, u.job_id).run();
        break;
      case JobUpdate::error: {
        st.error.bind(1, u.text).bind(2, max_attempts).bind(3, u.job_id);
        if (st.error.step() && st.error.col_text(0) == "failed") {
          report.newly_failed.push_back(u.job_id);
        }
        st.error.reset();
        break;
      }
    }
  }
}

// At most one result per job: a second one is reported as a duplicate and changes nothing.
void write_results(HotStatements& st, sqlite3* db, const std::vector<ResultRecord>& results,
                   bool with_series, int64_t run_id, double now, BatchReport& report) {
  for (const ResultRecord& r : results) {
    st.insert_result.bind(1, r.job_id).bind(2, r.run.cost).bind(3, r.run.final.d);
    st.insert_result.bind(4, r.run.final.u).bind(5, r.run.final.pc);
    st.insert_result.bind(6, groups_json(r.run.final).dump());
    st.insert_result.bind(7, r.run.steps).bind(8, static_cast<int64_t>(r.run.seed));
    st.insert_result.bind(9, r.wall_seconds).bind(10, r.worker).bind(11, r.worker_host);
    st.insert_result.bind(12, r.run.sim_version).bind(13, run_id).bind(14, now);
    st.insert_result.run();
    if (sqlite3_changes(db) == 0) {
      report.duplicate_results.push_back(r.job_id);
      continue;
    }
    ++report.results_committed;
    st.mark_done.bind(1, r.job_id).run();
    if (!with_series) continue;
    for (const sim::SeriesRow& row : r.run.series) {
      st.insert_series.bind(1, r.job_id).bind(2, row.t).bind(3, row.d).bind(4, row.u);
      st.insert_series.bind(5, row.pc).bind(6, json(row.pc_groups).dump());
      st.insert_series.run();
    }
  }
}

void write_workers(HotStatements& st, const std::vector<WorkerSeen>& workers, double now) {
  for (const WorkerSeen& w : workers) {
    st.upsert_worker.bind(1, w.id).bind(2, w.host).bind(3, w.threads).bind(4, w.sim_version);
    st.upsert_worker.bind(5, w.protocol_version).bind(6, w.last_seen > 0 ? w.last_seen : now);
    st.upsert_worker.run();
  }
}

}  // namespace

int64_t Store::requeue_leased() {
  if (!writable_) throw std::logic_error("requeue_leased on a read-only store");
  exec(db_, kRequeueLeasedSql);
  return sqlite3_changes(db_);
}

int64_t Store::retry_failed() {
  if (!writable_) throw std::logic_error("retry_failed on a read-only store");
  Transaction tx(db_);
  exec(db_, "UPDATE jobs SET state = 'pending', attempts = 0 WHERE state = 'failed'");
  const int64_t n = sqlite3_changes(db_);
  if (n > 0) exec(db_, "UPDATE searches SET finished_at = NULL WHERE id = 1");
  tx.commit();
  return n;
}

BatchReport Store::commit(const Batch& batch) {
  if (!writable_ || !stmts_) throw std::logic_error("commit on a read-only store");
  BatchReport report;
  if (batch.empty()) return report;
  check_batch(batch, spec_, static_cast<int64_t>(jobs_.size()));
  const double now = unix_now();
  Transaction tx(db_);
  std::vector<std::pair<std::string, int64_t>> new_keys;
  if (!batch.steps.empty()) write_steps(batch.steps, now, new_keys);
  write_updates(*stmts_, batch.updates, options_.max_attempts, now, report);
  write_results(*stmts_, db_, batch.results, spec_.series_every > 0, run_id_, now, report);
  write_workers(*stmts_, batch.workers, now);
  stmts_->touch.bind(1, now).run();
  tx.commit();
  // Only now, with the rows safely written, does the store know the new jobs.
  for (const StrategyStep& step : batch.steps) {
    for (const Job& job : step.jobs) jobs_.push_back(job);
  }
  if (!new_keys.empty()) {
    keys_.insert(keys_.end(), new_keys.begin(), new_keys.end());
    std::sort(keys_.begin(), keys_.end());
  }
  return report;
}

void Store::write_steps(const std::vector<StrategyStep>& steps, double now,
                        std::vector<std::pair<std::string, int64_t>>& new_keys) {
  const auto fields = spec_.fields();
  std::string cols, params, job_params;
  for (size_t i = 0; i < fields.size(); ++i) {
    cols += ", " + quote_ident(fields[i]->column);
    params += ", ?" + std::to_string(i + 6);
    job_params += ", ?" + std::to_string(i + 7);
  }
  Statement candidate(db_, "INSERT INTO candidates (id, batch, generation, phase, added_by_run" +
                               cols + ") VALUES (?1, ?2, ?3, ?4, ?5" + params + ")");
  Statement job(db_, "INSERT INTO jobs (id, key, seed, batch, candidate, added_by_run" + cols +
                         ") VALUES (?1, ?2, ?3, ?4, ?5, ?6" + job_params + ")");
  Statement state(db_,
                  "INSERT INTO strategy_states (step, first_job, jobs, finished, "
                  "simulations_used, best_candidate, state_json, created_at, run_id) VALUES (?1, "
                  "?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
  int64_t next_id = static_cast<int64_t>(jobs_.size());
  for (const StrategyStep& step : steps) {
    for (const CandidateRecord& c : step.candidates) {
      candidate.bind(1, c.id).bind(2, c.batch).bind(3, c.generation).bind(4, c.phase);
      candidate.bind(5, run_id_);
      for (size_t i = 0; i < fields.size(); ++i) {
        bind_axis_value(candidate, static_cast<int>(i) + 6, c.values.at(i), FieldKind::real);
      }
      candidate.run();
    }
    for (size_t k = 0; k < step.jobs.size(); ++k) {
      const Job& j = step.jobs[k];
      const std::string key = method_job_key(spec_, step.job_candidates[k], j);
      job.bind(1, j.index).bind(2, key).bind(3, static_cast<int64_t>(j.seed));
      job.bind(4, step.step).bind(5, step.job_candidates[k]).bind(6, run_id_);
      for (size_t i = 0; i < fields.size(); ++i) {
        bind_axis_value(job, static_cast<int>(i) + 7, j.values.at(i), FieldKind::real);
      }
      job.run();
      new_keys.emplace_back(key, j.index);
    }
    state.bind(1, step.step).bind(2, step.jobs.empty() ? next_id : step.jobs.front().index);
    state.bind(3, static_cast<int64_t>(step.jobs.size())).bind(4, step.finished ? 1 : 0);
    state.bind(5, step.simulations_used);
    if (step.best_candidate >= 0) {
      state.bind(6, step.best_candidate);
    } else {
      state.bind_null(6);
    }
    state.bind(7, step.state.dump()).bind(8, now).bind(9, run_id_);
    state.run();
    next_id += static_cast<int64_t>(step.jobs.size());
  }
  Statement count(db_, "UPDATE searches SET jobs = ?1 WHERE id = 1");
  count.bind(1, next_id).run();
}

void Store::lease(int64_t job_id, const std::string& holder) {
  Batch b;
  b.updates.push_back({JobUpdate::lease, job_id, holder});
  commit(b);
}

void Store::release(int64_t job_id) {
  Batch b;
  b.updates.push_back({JobUpdate::release, job_id, {}});
  commit(b);
}

bool Store::report_error(int64_t job_id, const std::string& error) {
  Batch b;
  b.updates.push_back({JobUpdate::error, job_id, error});
  return !commit(b).newly_failed.empty();
}

BatchReport Store::commit_results(const std::vector<ResultRecord>& results) {
  Batch b;
  b.results = results;
  return commit(b);
}

void Store::record_workers(const std::vector<WorkerSeen>& workers) {
  Batch b;
  b.workers = workers;
  commit(b);
}

}  // namespace swarmgrid
