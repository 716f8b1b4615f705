#include "store/search_kinds.h"

#include <algorithm>
#include <stdexcept>
#include <unordered_map>

#include "common/overloaded.h"

namespace swarmgrid::store_sql {
namespace {

// A method search's tables: its candidates (one column per space field) and the strategy's
// state after every completed batch, kept so that a restarted coordinator resumes from it.
std::string method_tables_sql(const Spec& spec) {
  std::string space_columns;
  for (const AxisField* f : spec.fields()) {
    space_columns += "  " + quote_ident(f->column) + " REAL NOT NULL,\n";
  }
  return R"(CREATE TABLE candidates (
  id INTEGER PRIMARY KEY,
  batch INTEGER NOT NULL,
  generation INTEGER NOT NULL,
  phase TEXT NOT NULL,
)" + space_columns +
         R"(  added_by_run INTEGER NOT NULL REFERENCES provenance(id)
);
CREATE TABLE strategy_states (
  step INTEGER PRIMARY KEY,
  first_job INTEGER NOT NULL,
  jobs INTEGER NOT NULL,
  finished INTEGER NOT NULL,
  simulations_used INTEGER NOT NULL,
  best_candidate INTEGER,
  state_json TEXT NOT NULL,
  created_at REAL NOT NULL,
  run_id INTEGER NOT NULL REFERENCES provenance(id)
);
)";
}

// A grid's jobs: every stored key must be one of the enumeration's, and ids run 0, 1, 2, ...
LoadedJobs load_grid_jobs(sqlite3* db, const std::string& path, const Spec& spec) {
  std::unordered_map<std::string, Job> by_key;
  for (Job& job : enumerate_jobs(spec)) {
    std::string key = job_key(spec, job);
    by_key.emplace(std::move(key), std::move(job));
  }
  LoadedJobs out;
  Statement q(db, "SELECT id, key FROM jobs ORDER BY id");
  while (q.step()) {
    const int64_t id = q.col_int(0);
    const std::string key = q.col_text(1);
    auto it = by_key.find(key);
    if (id != static_cast<int64_t>(out.jobs.size()) || it == by_key.end()) {
      throw std::runtime_error(path + ": job " + std::to_string(id) + " (" + key +
                               ") does not match the stored spec.");
    }
    Job job = it->second;
    job.index = id;
    out.jobs.push_back(std::move(job));
    out.keys.emplace_back(key, id);
  }
  return out;
}

// A method search's jobs: their values are in the space columns (decimals of kSpaceDecimals
// places, so the doubles give the decimals back), and each key must be the one they make.
LoadedJobs load_method_jobs(sqlite3* db, const std::string& path, const Spec& spec) {
  const auto fields = spec.fields();
  std::string cols;
  for (const AxisField* f : fields) cols += ", " + quote_ident(f->column);
  LoadedJobs out;
  Statement q(db, "SELECT id, key, seed, candidate" + cols + " FROM jobs ORDER BY id");
  while (q.step()) {
    Job job;
    job.index = q.col_int(0);
    job.seed = static_cast<uint64_t>(q.col_int(2));
    const int64_t candidate = q.col_int(3);
    for (size_t i = 0; i < fields.size(); ++i) {
      job.values.push_back(Value::of(Decimal::from_double(q.col_double(static_cast<int>(i) + 4))));
    }
    const std::string key = q.col_text(1);
    if (job.index != static_cast<int64_t>(out.jobs.size()) ||
        key != method_job_key(spec, candidate, job)) {
      throw std::runtime_error(path + ": job " + std::to_string(job.index) + " (" + key +
                               ") does not match its stored values.");
    }
    out.keys.emplace_back(key, job.index);
    out.jobs.push_back(std::move(job));
  }
  return out;
}

}  // namespace

KindSchema kind_schema(const Spec& spec) {
  return std::visit(
      overloaded{[](const GridSearch&) { return KindSchema{}; },
                 [&](const MethodSearch&) {
                   // A method search's jobs belong to a batch and a candidate.
                   return KindSchema{
                       method_tables_sql(spec),
                       "  batch INTEGER NOT NULL,\n  candidate INTEGER NOT NULL REFERENCES "
                       "candidates(id),\n",
                       "j.batch, j.candidate, "};
                 }},
      spec.kind);
}

LoadedJobs load_jobs(sqlite3* db, const std::string& path, const Spec& spec) {
  LoadedJobs out =
      std::visit(overloaded{[&](const GridSearch&) { return load_grid_jobs(db, path, spec); },
                            [&](const MethodSearch&) { return load_method_jobs(db, path, spec); }},
                 spec.kind);
  std::sort(out.keys.begin(), out.keys.end());
  return out;
}

std::string kind_unfinished_sql(const Spec& spec) {
  // A method search has finished when its strategy has, not merely between two batches.
  return std::visit(overloaded{[](const GridSearch&) { return std::string(); },
                               [](const MethodSearch&) {
                                 return std::string(
                                     "NOT EXISTS (SELECT 1 FROM strategy_states WHERE "
                                     "finished = 1)");
                               }},
                    spec.kind);
}

}  // namespace swarmgrid::store_sql
