#include "store/schema.h"

#include "store/format.h"
#include "store/search_kinds.h"

namespace swarmgrid::store_sql {
namespace {

const char* column_type(FieldKind kind) {
  return kind == FieldKind::real ? "REAL" : "INTEGER";
}

// The search, the runs that wrote it, and the start of the jobs table (its axis columns follow).
constexpr const char* kSearchTablesSql = R"(
CREATE TABLE searches (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  name TEXT NOT NULL,
  spec_json TEXT NOT NULL,
  jobs INTEGER NOT NULL,
  sim_version INTEGER NOT NULL,
  protocol_version INTEGER NOT NULL,
  swarmgrid_release TEXT NOT NULL,
  created_at REAL NOT NULL,
  updated_at REAL NOT NULL,
  finished_at REAL
);
CREATE TABLE provenance (
  id INTEGER PRIMARY KEY,
  event TEXT NOT NULL CHECK (event IN ('create', 'resume', 'extend')),
  started_at REAL NOT NULL,
  ended_at REAL,
  swarmgrid_release TEXT NOT NULL,
  sim_version INTEGER NOT NULL,
  protocol_version INTEGER NOT NULL,
  compiler TEXT NOT NULL,
  cxx_flags TEXT NOT NULL,
  command_line TEXT NOT NULL,
  host TEXT NOT NULL,
  pid INTEGER NOT NULL,
  jobs_added INTEGER NOT NULL,
  requeued INTEGER NOT NULL,
  endpoint TEXT
);
CREATE TABLE jobs (
  id INTEGER PRIMARY KEY,
  key TEXT NOT NULL UNIQUE,
)";

// The rest of the jobs table after its axis columns, then results, series and workers, and the
// start of the job_results view (its axis columns follow).
constexpr const char* kResultTablesSql = R"(  seed INTEGER NOT NULL,
  state TEXT NOT NULL DEFAULT 'pending'
    CHECK (state IN ('pending', 'leased', 'done', 'failed')),
  attempts INTEGER NOT NULL DEFAULT 0,
  lease_holder TEXT,
  leased_at REAL,
  error TEXT,
  added_by_run INTEGER NOT NULL REFERENCES provenance(id)
);
CREATE INDEX jobs_state ON jobs(state);
CREATE TABLE results (
  id INTEGER PRIMARY KEY,
  job_id INTEGER NOT NULL UNIQUE REFERENCES jobs(id),
  cost REAL NOT NULL,
  d REAL NOT NULL,
  u REAL NOT NULL,
  pc REAL NOT NULL,
  groups_json TEXT NOT NULL,
  steps INTEGER NOT NULL,
  seed INTEGER NOT NULL,
  wall_seconds REAL NOT NULL,
  worker TEXT NOT NULL,
  worker_host TEXT NOT NULL,
  sim_version INTEGER NOT NULL,
  run_id INTEGER NOT NULL REFERENCES provenance(id),
  committed_at REAL NOT NULL
);
CREATE INDEX results_committed_at ON results(committed_at);
CREATE TABLE series (
  job_id INTEGER NOT NULL REFERENCES jobs(id),
  t REAL NOT NULL,
  d REAL NOT NULL,
  u REAL NOT NULL,
  pc REAL NOT NULL,
  pc_groups_json TEXT NOT NULL,
  PRIMARY KEY (job_id, t)
) WITHOUT ROWID;
CREATE TABLE workers (
  id TEXT PRIMARY KEY,
  host TEXT NOT NULL,
  threads INTEGER NOT NULL,
  sim_version INTEGER NOT NULL,
  protocol_version INTEGER NOT NULL,
  first_seen REAL NOT NULL,
  last_seen REAL NOT NULL
);
CREATE VIEW job_results AS
  SELECT j.id AS job_id, )";

constexpr const char* kViewTailSql = R"(j.seed, r.cost, r.d, r.u, r.pc, r.groups_json, r.steps,
         r.wall_seconds, r.worker, r.worker_host, r.sim_version, r.committed_at
  FROM jobs j JOIN results r ON r.job_id = j.id;
)";

}  // namespace

// The text of every table, index and view of a new store; docs/schema.md describes each column.
std::string schema_sql(const Spec& spec) {
  std::string axis_columns, axis_select;
  for (const AxisField* f : spec.fields()) {
    axis_columns += "  " + quote_ident(f->column) + " " + column_type(f->kind) + " NOT NULL,\n";
    axis_select += "j." + quote_ident(f->column) + ", ";
  }
  const KindSchema kind = kind_schema(spec);
  return kind.tables + kSearchTablesSql + axis_columns + kind.job_columns + kResultTablesSql +
         axis_select + kind.view_columns + kViewTailSql;
}

void bind_axis_value(Statement& s, int i, const Value& v, FieldKind kind) {
  if (v.is_bool) {
    s.bind(i, static_cast<int64_t>(v.flag ? 1 : 0));
  } else if (kind == FieldKind::real) {
    s.bind(i, v.number.to_double());
  } else {
    s.bind(i, v.number.to_int());
  }
}

Value axis_value(const Statement& s, int i, FieldKind kind) {
  switch (kind) {
    case FieldKind::boolean:
      return Value::of_bool(s.col_int(i) != 0);
    case FieldKind::integer:
      return Value::of(Decimal::from_int(s.col_int(i)));
    case FieldKind::real:
      break;
  }
  return Value::of(Decimal::from_double(s.col_double(i)));
}

void use_wal(sqlite3* db) {
  exec(db, "PRAGMA journal_mode = WAL");
  exec(db, "PRAGMA synchronous = NORMAL");
}

void migrate_schema(sqlite3* db, int64_t version) {
  if (version >= kStoreSchemaVersion) return;
  Transaction tx(db);
  // 1 → 2: the endpoint each coordinator run bound (NULL for the runs before).
  if (version < 2) exec(db, "ALTER TABLE provenance ADD COLUMN endpoint TEXT");
  exec(db, "PRAGMA user_version = " + std::to_string(kStoreSchemaVersion));
  tx.commit();
}

}  // namespace swarmgrid::store_sql
