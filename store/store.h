#pragma once

// The results store: one SQLite file per search, WAL mode, schema version in PRAGMA
// user_version. The format is defined in store/schema.cpp and documented table by table in
// docs/schema.md. This header is the store's whole interface: no SQL is written outside
// store/, and the typed reads at the end give analysis/ and report/ their rows.
//
// Threading: a Store owns one SQLite connection and is NOT thread-safe. Use each Store object
// from one thread at a time (the coordinator's writer thread); other processes (status, query)
// may open the same file read-only at the same time (WAL lets readers run beside the writer).
// A writable Store also holds an exclusive advisory lock (flock) on the file for its lifetime,
// so a second writer is refused with a sentence instead of corrupting the lease state.
//
// Errors a user can cause (bad path, foreign file, future schema, changed spec) throw
// std::invalid_argument with one sentence; SQLite failures afterwards (disk full, I/O) throw
// std::runtime_error. A failed write leaves the file as it was before the call.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "search/spec.h"
#include "sim/run.h"
#include "store/format.h"

struct sqlite3;

namespace swarmgrid::store_sql {
struct HotStatements;
}

namespace swarmgrid {

// What the coordinator records about itself for each run (one provenance row per open).
struct Provenance {
  std::string release;  // swarmgrid release (BuildInfo::release)
  int sim_version = 0;  // sim::kSimVersion
  int protocol_version = 0;
  std::string compiler;   // BuildInfo::compiler
  std::string cxx_flags;  // BuildInfo::cxx_flags
  std::string command_line;
  std::string host;
  int64_t pid = 0;
  std::string endpoint;  // what the coordinator bound (ZMQ_LAST_ENDPOINT); empty: none
};
// build_info(), sim::kSimVersion, gethostname() and getpid() filled in.
Provenance current_provenance(int protocol_version, std::string command_line);

enum class JobState { pending, leased, done, failed };
const char* to_string(JobState state);

struct Counts {
  int64_t total = 0, pending = 0, leased = 0, done = 0, failed = 0;
};

// One row of the jobs table.
struct JobRow {
  int64_t id = 0;  // job index in the store (stable for the life of the file)
  JobState state = JobState::pending;
  int attempts = 0;
  std::string lease_holder;  // empty unless leased
  std::string error;         // last error reported for the job, empty when none
};

// A result ready to be committed.
struct ResultRecord {
  int64_t job_id = 0;
  sim::RunResult run;       // cost, final snapshot, steps, seed, sim_version, series
  double wall_seconds = 0;  // time the worker spent running the job
  std::string worker;       // worker identity (as in the workers table)
  std::string worker_host;
};

// A worker as the coordinator last saw it (workers table; upserted by id).
struct WorkerSeen {
  std::string id;
  std::string host;
  int threads = 0;
  int sim_version = 0;
  int protocol_version = 0;
  double last_seen = 0;  // unix seconds; 0 means now
};

// A change of one job's state, applied in order within a batch.
struct JobUpdate {
  enum Kind {
    lease,    // pending → leased to `text` (the holder)
    release,  // leased → pending, no attempt counted (holder handed it back / run stopped)
    error,    // attempts += 1, error = `text`; → failed when attempts reach max_attempts,
              // otherwise → pending
  };
  Kind kind = lease;
  int64_t job_id = 0;
  std::string text;
};

// A candidate of a method search (candidates table): a point of the spec's space.
struct CandidateRecord {
  int64_t id = 0;             // the strategy's candidate id
  int64_t batch = 0;          // the batch that first ran it
  int64_t generation = 0;     // CMA-ES generation or race iteration of that batch
  std::string phase;          // "generation", "race", "final race", "random"
  std::vector<Value> values;  // one per space field (spec.fields() order)
};

// One step of a method search (strategy_states table): the strategy's state after `step`
// completed batches, with the candidates that first appear in its next batch and that batch's
// jobs (none once the strategy has finished). Store::commit writes the steps of a Batch before
// anything else of it, so its lease updates and results may name the new jobs.
struct StrategyStep {
  int64_t step = 0;  // completed batches so far; also the index of the batch it proposes
  nlohmann::json state;
  bool finished = false;
  int64_t simulations_used = 0;
  int64_t best_candidate = -1;  // the strategy's incumbent, -1 before any
  std::vector<CandidateRecord> candidates;
  std::vector<Job> jobs;                // Job::index = store id, consecutive from jobs().size()
  std::vector<int64_t> job_candidates;  // the candidate of each job
};

// The latest stored step of a method search.
struct StepRow {
  int64_t step = 0;
  int64_t first_job = 0;  // store id of its batch's first job (jobs are in batch job order)
  int64_t jobs = 0;       // how many jobs its batch has
  bool finished = false;
  nlohmann::json state;
};

// Everything the writer thread has gathered since its last commit; Store::commit writes it in
// ONE transaction: all of it or (on an exception) none of it.
struct Batch {
  std::vector<StrategyStep> steps;    // applied first (method searches): new jobs
  std::vector<JobUpdate> updates;     // then updates, in order
  std::vector<ResultRecord> results;  // then results (job → done)
  std::vector<WorkerSeen> workers;    // then worker upserts
  bool empty() const {
    return steps.empty() && updates.empty() && results.empty() && workers.empty();
  }
};

struct BatchReport {
  int64_t results_committed = 0;
  std::vector<int64_t> duplicate_results;  // jobs that already had a result: ignored
  std::vector<int64_t> newly_failed;       // jobs that reached max_attempts in this batch
};

struct StoreOptions {
  int max_attempts = 3;  // an error update fails the job when attempts reach this
  int busy_timeout_ms = 10000;
};

// How Store::open_for_spec found the file.
struct OpenReport {
  enum Kind { created, resumed, extended } kind = created;
  int64_t jobs_added = 0;  // new job rows (all of them when created)
  int64_t requeued = 0;    // leased jobs of a dead run put back to pending
  int64_t run_id = 0;      // this run's provenance row
};

struct WorkerRow {
  std::string id, host;
  int threads = 0, sim_version = 0, protocol_version = 0;
  double first_seen = 0, last_seen = 0;  // unix seconds
  int64_t results = 0;                   // results committed from this worker
};

// Whole-search facts for `swarmgrid status`.
struct SearchInfo {
  std::string name;
  nlohmann::json spec_json;
  int sim_version = 0;
  int protocol_version = 0;  // when the file was created
  std::string release;       // swarmgrid release that created the file
  double created_at = 0, updated_at = 0, finished_at = 0;  // unix seconds; 0 = not finished
};

// One result with its job's axis values (spec.fields() order).
struct CellSample {
  std::vector<Value> values;
  double cost = 0, pc = 0;
};

// A job with its result, if it has one.
struct JobResultRow {
  int64_t id = 0;
  std::vector<Value> values;  // spec.fields() order
  int64_t seed = 0;
  std::string state;
  int64_t attempts = 0;
  std::optional<std::string> error;
  struct Result {
    double cost = 0, d = 0, u = 0, pc = 0;
    std::string groups_json;  // {"d": [...], "u": [...], "pc": [...]}
    int64_t steps = 0;
    double wall_seconds = 0;
    std::string worker, worker_host;
    int64_t sim_version = 0;
  };
  std::optional<Result> result;
};

// An axis held at one value (a heatmap's --fix).
struct AxisPin {
  const AxisField* field = nullptr;
  Value value;
};
// The cost of one result at its (x, y) axis values.
struct CostSample {
  Value x, y;
  double cost = 0;
};

// One result of a method search with its candidate (candidates table).
struct CandidateSample {
  int64_t candidate = 0;
  std::vector<Value> values;  // the candidate's, one per space field
  int64_t generation = 0;
  std::string phase;
  double cost = 0;
};

// One completed step of a method search (a strategy_states row with step > 0 and an
// incumbent): the simulations the completed batches used, the strategy's incumbent then, and
// that candidate's costs from the jobs of batches before `step` (the results it was judged
// on), in job order.
struct ConvergenceStep {
  int64_t step = 0;
  int64_t simulations_used = 0;
  int64_t best_candidate = 0;
  std::vector<double> costs;
};

// One coordinator run (provenance row).
struct RunRow {
  double started_at = 0;
  std::optional<double> ended_at;        // unset for a run that was killed (or still running)
  std::optional<double> last_commit_at;  // its last committed result, if any
  std::string compiler, cxx_flags, command_line;
  std::string host;
  int64_t pid = 0;
  std::optional<std::string> endpoint;  // unset before schema version 2 or when none was bound
};

// The final metrics of one result.
struct ResultMetrics {
  int64_t job_id = 0;
  double cost = 0, d = 0, u = 0, pc = 0;
};

// One row of a job's time series.
struct SeriesPoint {
  int64_t job_id = 0;
  double t = 0, d = 0, u = 0, pc = 0;
};

class Store {
 public:
  // For a coordinator: creates the file for `spec`, or opens the search it holds. Same spec →
  // resume; a spec that only adds axis values or seeds → extend (new jobs only); any other
  // change → std::invalid_argument saying what differs, and the file is left untouched.
  // Jobs leased at open belong to a dead run (the lock proves it) and go back to pending.
  // Inserts a provenance row for this run.
  static Store open_for_spec(const std::string& path, const Spec& spec,
                             const Provenance& provenance, const StoreOptions& options = {},
                             OpenReport* report = nullptr);
  // For status / query / heatmap (writable = false) and retry (writable = true): opens an
  // existing swarmgrid file and loads its spec from it. Never creates a file.
  // Whether a writer (a coordinator, run or retry) has the file open now: it holds the
  // exclusive lock for its lifetime, so a lease with no writer is left from a dead one.
  static bool writer_running(const std::string& path);
  static Store open_existing(const std::string& path, bool writable,
                             const StoreOptions& options = {});

  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;
  ~Store();

  const Spec& spec() const { return spec_; }
  const std::string& path() const { return path_; }
  // Every job by store id: jobs()[i].index == i == jobs.id. After an extension the new jobs
  // follow the old ones in the new spec's enumeration order, so ids need not follow the
  // spec's enumeration: always go through this vector (or job_key) to map ids.
  const std::vector<Job>& jobs() const { return jobs_; }
  // The store id of a job key; -1 when unknown.
  int64_t job_id(const std::string& key) const;

  // Pending job ids in id order (what a coordinator queues at start).
  std::vector<int64_t> pending_jobs();
  JobRow job_row(int64_t id);
  Counts counts();

  // Leased → pending for every job (what open_for_spec does at start). Returns how many.
  int64_t requeue_leased();
  // Failed → pending with attempts reset to 0 (`swarmgrid retry`). Returns how many.
  int64_t retry_failed();

  // One transaction; see Batch. Duplicate results are ignored and reported, unknown job ids
  // and non-finite metrics throw std::invalid_argument (nothing of the batch is written).
  BatchReport commit(const Batch& batch);
  // Single-item conveniences (each its own transaction).
  void lease(int64_t job_id, const std::string& holder);
  void release(int64_t job_id);
  bool report_error(int64_t job_id, const std::string& error);  // true when now failed
  BatchReport commit_results(const std::vector<ResultRecord>& results);
  void record_workers(const std::vector<WorkerSeen>& workers);

  // Marks this run's provenance row ended (and the search finished when no job is pending or
  // leased). Called by the destructor too; explicit calls let errors surface.
  void close_run();

  SearchInfo search_info();
  std::vector<WorkerRow> workers(bool count_results = true);
  // Results per second over the most recent results (up to `window_seconds` before the last
  // commit); 0 when fewer than two results.
  double recent_rate(double window_seconds = 300);
  // Axis columns of the jobs table in spec.fields() order.
  std::vector<std::string> axis_columns() const;

  // Typed reads. Every result with its axis values, ordered by the axis columns (the cells).
  std::vector<CellSample> cell_samples();
  // Every job by id, with its result; jobs without one only when `include_unfinished`.
  std::vector<JobResultRow> job_results(bool include_unfinished);
  // (x, y, cost) of every result whose pinned axes hold their pinned values, in the order
  // SQLite scans them (the heatmap sums them in that order).
  std::vector<CostSample> cost_samples(const AxisField& x, const AxisField& y,
                                       const std::vector<AxisPin>& pins);
  // Coordinator runs in order.
  std::vector<RunRow> runs();
  // The sum of the workers' wall_seconds over all results.
  double simulated_seconds();
  // Final metrics of every result, by job id.
  std::vector<ResultMetrics> result_metrics();
  // Every series row, by job id then time.
  std::vector<SeriesPoint> series_points();

  // Method searches. The latest step, none before the first was committed.
  std::optional<StepRow> last_step();
  // The cost of each job first_job .. first_job + count - 1 that has a result, by store id.
  std::vector<std::pair<int64_t, double>> costs(int64_t first_job, int64_t count);
  // Every result with its candidate, by candidate id then job id (job order).
  std::vector<CandidateSample> candidate_samples();
  // The candidate the latest step names as the strategy's answer, if any.
  std::optional<int64_t> strategy_best();
  // Every completed step with an incumbent, by step (store/convergence.cpp).
  std::vector<ConvergenceStep> convergence_steps();

 private:
  Store() = default;
  void close_noexcept();
  std::unique_ptr<store_sql::HotStatements> stmts_;  // the hot paths' (store/prepared.h)
  void write_steps(const std::vector<StrategyStep>& steps, double now,
                   std::vector<std::pair<std::string, int64_t>>& new_keys);
  sqlite3* db_ = nullptr;
  int lock_fd_ = -1;
  std::string path_;
  Spec spec_;
  std::vector<Job> jobs_;
  std::vector<std::pair<std::string, int64_t>> keys_;  // sorted (key, id)
  friend struct StoreAccess;
  friend struct DashboardReads;  // store/serve_reads.cpp
  StoreOptions options_;
  bool writable_ = false;
  bool reader_made_side_files_ = false;  // read-only, and no -wal/-shm existed at open
  int64_t run_id_ = 0;
  int64_t schema_version_ = 0;  // PRAGMA user_version as opened (a writer migrates to current)
  // The provenance endpoint column in a SELECT, or NULL in a file older than version 2.
  std::string endpoint_column(const std::string& table_alias) const;
};

}  // namespace swarmgrid
