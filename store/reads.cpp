// Reading a store: job states and counts for the coordinator and `status`, and the typed rows
// that analysis/ and report/ compute with (no SQL outside this folder).

#include <algorithm>
#include <stdexcept>

#include "store/schema.h"
#include "store/statement.h"
#include "store/store.h"

namespace swarmgrid {
namespace {

using nlohmann::json;
using namespace store_sql;

JobState parse_state(const std::string& s) {
  if (s == "pending") return JobState::pending;
  if (s == "leased") return JobState::leased;
  if (s == "done") return JobState::done;
  if (s == "failed") return JobState::failed;
  throw std::runtime_error("unknown job state \"" + s + "\" in the jobs table.");
}

}  // namespace

int64_t Store::job_id(const std::string& key) const {
  auto it = std::lower_bound(keys_.begin(), keys_.end(), std::make_pair(key, int64_t{-1}));
  return it != keys_.end() && it->first == key ? it->second : -1;
}

std::vector<int64_t> Store::pending_jobs() {
  std::vector<int64_t> out;
  Statement q(db_, "SELECT id FROM jobs WHERE state = 'pending' ORDER BY id");
  while (q.step()) out.push_back(q.col_int(0));
  return out;
}

JobRow Store::job_row(int64_t id) {
  Statement q(db_, "SELECT id, state, attempts, lease_holder, error FROM jobs WHERE id = ?1");
  q.bind(1, id);
  if (!q.step()) throw std::out_of_range("no job " + std::to_string(id) + " in " + path_);
  JobRow row;
  row.id = q.col_int(0);
  row.state = parse_state(q.col_text(1));
  row.attempts = static_cast<int>(q.col_int(2));
  row.lease_holder = q.col_text(3);
  row.error = q.col_text(4);
  return row;
}

Counts Store::counts() {
  Counts c;
  Statement q(db_, "SELECT state, COUNT(*) FROM jobs GROUP BY state");
  while (q.step()) {
    const int64_t n = q.col_int(1);
    switch (parse_state(q.col_text(0))) {
      case JobState::pending:
        c.pending = n;
        break;
      case JobState::leased:
        c.leased = n;
        break;
      case JobState::done:
        c.done = n;
        break;
      case JobState::failed:
        c.failed = n;
        break;
    }
    c.total += n;
  }
  return c;
}

SearchInfo Store::search_info() {
  SearchInfo info;
  Statement q(db_,
              "SELECT name, spec_json, sim_version, created_at, updated_at, finished_at, "
              "swarmgrid_release, protocol_version FROM searches WHERE id = 1");
  if (q.step()) {
    info.name = q.col_text(0);
    info.spec_json = json::parse(q.col_text(1));
    info.sim_version = static_cast<int>(q.col_int(2));
    info.created_at = q.col_double(3);
    info.updated_at = q.col_double(4);
    info.finished_at = q.col_null(5) ? 0 : q.col_double(5);
    info.release = q.col_text(6);
    info.protocol_version = static_cast<int>(q.col_int(7));
  }
  return info;
}

std::vector<WorkerRow> Store::workers(bool count_results) {
  std::vector<WorkerRow> out;
  // The per-worker COUNT scans the results: a caller that tallies them itself skips it.
  const std::string results_column =
      count_results ? "(SELECT COUNT(*) FROM results r WHERE r.worker = w.id)" : "0";
  Statement q(db_,
              "SELECT w.id, w.host, w.threads, w.sim_version, w.protocol_version, w.first_seen, "
              "w.last_seen, " +
                  results_column + " FROM workers w ORDER BY w.last_seen DESC, w.id");
  while (q.step()) {
    WorkerRow w;
    w.id = q.col_text(0);
    w.host = q.col_text(1);
    w.threads = static_cast<int>(q.col_int(2));
    w.sim_version = static_cast<int>(q.col_int(3));
    w.protocol_version = static_cast<int>(q.col_int(4));
    w.first_seen = q.col_double(5);
    w.last_seen = q.col_double(6);
    w.results = q.col_int(7);
    out.push_back(std::move(w));
  }
  return out;
}

double Store::recent_rate(double window_seconds) {
  Statement last(db_, "SELECT MAX(committed_at) FROM results");
  if (!last.step() || last.col_null(0)) return 0;
  const double t1 = last.col_double(0);
  // Results committed after the earliest commit of the window, over the time since it: the
  // first batch's own results happened before its timestamp, so they are not counted.
  Statement q(db_, "SELECT MIN(committed_at), COUNT(*) FROM results WHERE committed_at >= ?1");
  q.bind(1, t1 - window_seconds);
  if (!q.step() || q.col_null(0)) return 0;
  const double t0 = q.col_double(0);
  if (t1 <= t0) return 0;
  Statement first(db_, "SELECT COUNT(*) FROM results WHERE committed_at = ?1");
  first.bind(1, t0);
  const int64_t at_t0 = first.step() ? first.col_int(0) : 0;
  return static_cast<double>(q.col_int(1) - at_t0) / (t1 - t0);
}

std::vector<std::string> Store::axis_columns() const {
  std::vector<std::string> out;
  for (const AxisField* f : spec_.fields()) out.push_back(f->column);
  return out;
}

// ---- Typed reads for analysis and reports ------------------------------------------------

std::vector<CellSample> Store::cell_samples() {
  const auto fields = spec_.fields();
  std::string cols, order;
  for (const AxisField* f : fields) {
    cols += "j." + quote_ident(f->column) + ", ";
    order += (order.empty() ? "" : ", ") + ("j." + quote_ident(f->column));
  }
  Statement q(db_, "SELECT " + cols + "r.cost, r.pc FROM jobs j JOIN results r ON r.job_id = j.id" +
                       (order.empty() ? "" : " ORDER BY " + order));
  const int nf = static_cast<int>(fields.size());
  std::vector<CellSample> out;
  while (q.step()) {
    CellSample c;
    for (int i = 0; i < nf; ++i)
      c.values.push_back(axis_value(q, i, fields[static_cast<size_t>(i)]->kind));
    c.cost = q.col_double(nf);
    c.pc = q.col_double(nf + 1);
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<JobResultRow> Store::job_results(bool include_unfinished) {
  const auto fields = spec_.fields();
  std::string cols = "j.id, ";
  for (const AxisField* f : fields) cols += "j." + quote_ident(f->column) + ", ";
  cols +=
      "j.seed, j.state, j.attempts, j.error, r.cost, r.d, r.u, r.pc, r.groups_json, r.steps, "
      "r.wall_seconds, r.worker, r.worker_host, r.sim_version";
  Statement q(db_, "SELECT " + cols + " FROM jobs j " +
                       (include_unfinished ? "LEFT JOIN" : "JOIN") +
                       " results r ON r.job_id = j.id ORDER BY j.id");
  const int nf = static_cast<int>(fields.size());
  std::vector<JobResultRow> out;
  while (q.step()) {
    JobResultRow row;
    row.id = q.col_int(0);
    for (int i = 0; i < nf; ++i) {
      row.values.push_back(axis_value(q, i + 1, fields[static_cast<size_t>(i)]->kind));
    }
    int c = nf + 1;
    row.seed = q.col_int(c++);
    row.state = q.col_text(c++);
    row.attempts = q.col_int(c++);
    if (!q.col_null(c)) row.error = q.col_text(c);
    ++c;
    if (!q.col_null(c)) {  // r.cost is NOT NULL: null only when the job has no result
      JobResultRow::Result& r = row.result.emplace();
      r.cost = q.col_double(c);
      r.d = q.col_double(c + 1);
      r.u = q.col_double(c + 2);
      r.pc = q.col_double(c + 3);
      r.groups_json = q.col_text(c + 4);
      r.steps = q.col_int(c + 5);
      r.wall_seconds = q.col_double(c + 6);
      r.worker = q.col_text(c + 7);
      r.worker_host = q.col_text(c + 8);
      r.sim_version = q.col_int(c + 9);
    }
    out.push_back(std::move(row));
  }
  return out;
}

std::vector<CostSample> Store::cost_samples(const AxisField& x, const AxisField& y,
                                            const std::vector<AxisPin>& pins) {
  std::string where;
  for (size_t i = 0; i < pins.size(); ++i) {
    where += " AND j." + quote_ident(pins[i].field->column) + " = ?" + std::to_string(i + 1);
  }
  Statement q(db_, "SELECT j." + quote_ident(x.column) + ", j." + quote_ident(y.column) +
                       ", r.cost FROM jobs j JOIN results r ON r.job_id = j.id WHERE 1" + where);
  for (size_t i = 0; i < pins.size(); ++i) {
    bind_axis_value(q, static_cast<int>(i) + 1, pins[i].value, pins[i].field->kind);
  }
  std::vector<CostSample> out;
  while (q.step()) {
    out.push_back({axis_value(q, 0, x.kind), axis_value(q, 1, y.kind), q.col_double(2)});
  }
  return out;
}

std::vector<RunRow> Store::runs() {
  std::vector<RunRow> out;
  Statement q(db_,
              "SELECT p.started_at, p.ended_at, (SELECT MAX(committed_at) FROM results r WHERE "
              "r.run_id = p.id), p.compiler, p.cxx_flags, p.command_line, p.host, p.pid, " +
                  endpoint_column("p") + " FROM provenance p ORDER BY p.id");
  while (q.step()) {
    RunRow r;
    r.started_at = q.col_double(0);
    if (!q.col_null(1)) r.ended_at = q.col_double(1);
    if (!q.col_null(2)) r.last_commit_at = q.col_double(2);
    r.compiler = q.col_text(3);
    r.cxx_flags = q.col_text(4);
    r.command_line = q.col_text(5);
    r.host = q.col_text(6);
    r.pid = q.col_int(7);
    if (!q.col_null(8)) r.endpoint = q.col_text(8);
    out.push_back(std::move(r));
  }
  return out;
}

std::string Store::endpoint_column(const std::string& table_alias) const {
  return schema_version_ >= 2 ? table_alias + ".endpoint" : std::string("NULL");
}

double Store::simulated_seconds() {
  Statement q(db_, "SELECT COALESCE(SUM(wall_seconds), 0) FROM results");
  return q.step() ? q.col_double(0) : 0;
}

std::vector<ResultMetrics> Store::result_metrics() {
  std::vector<ResultMetrics> out;
  Statement q(db_, "SELECT job_id, cost, d, u, pc FROM results ORDER BY job_id");
  while (q.step()) {
    out.push_back(
        {q.col_int(0), q.col_double(1), q.col_double(2), q.col_double(3), q.col_double(4)});
  }
  return out;
}

std::vector<SeriesPoint> Store::series_points() {
  std::vector<SeriesPoint> out;
  Statement q(db_, "SELECT job_id, t, d, u, pc FROM series ORDER BY job_id, t");
  while (q.step()) {
    out.push_back(
        {q.col_int(0), q.col_double(1), q.col_double(2), q.col_double(3), q.col_double(4)});
  }
  return out;
}

std::optional<StepRow> Store::last_step() {
  if (!spec_.method_search()) return std::nullopt;
  Statement q(db_,
              "SELECT step, first_job, jobs, finished, state_json FROM strategy_states "
              "ORDER BY step DESC LIMIT 1");
  if (!q.step()) return std::nullopt;
  StepRow row;
  row.step = q.col_int(0);
  row.first_job = q.col_int(1);
  row.jobs = q.col_int(2);
  row.finished = q.col_int(3) != 0;
  try {
    row.state = json::parse(q.col_text(4));
  } catch (const json::exception&) {
    throw std::runtime_error(path_ + ": the stored strategy state of step " +
                             std::to_string(row.step) + " is not valid JSON.");
  }
  return row;
}

std::vector<std::pair<int64_t, double>> Store::costs(int64_t first_job, int64_t count) {
  std::vector<std::pair<int64_t, double>> out;
  Statement q(db_,
              "SELECT job_id, cost FROM results WHERE job_id >= ?1 AND job_id < ?2 ORDER BY "
              "job_id");
  q.bind(1, first_job).bind(2, first_job + count);
  while (q.step()) out.emplace_back(q.col_int(0), q.col_double(1));
  return out;
}

std::vector<CandidateSample> Store::candidate_samples() {
  std::vector<CandidateSample> out;
  if (!spec_.method_search()) return out;
  const auto fields = spec_.fields();
  std::string cols;
  for (const AxisField* f : fields) cols += "c." + quote_ident(f->column) + ", ";
  Statement q(db_, "SELECT c.id, " + cols +
                       "c.generation, c.phase, r.cost FROM candidates c JOIN jobs j ON "
                       "j.candidate = c.id JOIN results r ON r.job_id = j.id ORDER BY c.id, j.id");
  const auto nf = static_cast<int>(fields.size());
  while (q.step()) {
    CandidateSample s;
    s.candidate = q.col_int(0);
    for (int i = 0; i < nf; ++i) s.values.push_back(axis_value(q, i + 1, FieldKind::real));
    s.generation = q.col_int(nf + 1);
    s.phase = q.col_text(nf + 2);
    s.cost = q.col_double(nf + 3);
    out.push_back(std::move(s));
  }
  return out;
}

std::optional<int64_t> Store::strategy_best() {
  if (!spec_.method_search()) return std::nullopt;
  Statement q(db_,
              "SELECT best_candidate FROM strategy_states WHERE best_candidate IS NOT NULL "
              "ORDER BY step DESC LIMIT 1");
  if (!q.step()) return std::nullopt;
  return q.col_int(0);
}

}  // namespace swarmgrid
