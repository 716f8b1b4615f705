#include "store/store.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <unordered_map>

#include "common/version.h"
#include "sim/version.h"

namespace swarmgrid {
namespace {

using nlohmann::json;

[[noreturn]] void refuse(const std::string& sentence) {
  throw std::invalid_argument(sentence);
}

[[noreturn]] void sql_fail(sqlite3* db, const std::string& what) {
  throw std::runtime_error("SQLite error while " + what + ": " +
                           (db ? sqlite3_errmsg(db) : "out of memory") + ".");
}

// Inside a catch block of the open functions: an SQLite failure caused by a damaged file
// (corrupt pages, a truncated or foreign format) becomes a sentence for the user instead of an
// internal error; anything else is rethrown as it is.
[[noreturn]] void rethrow_if_damaged(sqlite3* db, const std::string& path) {
  try {
    throw;
  } catch (const std::runtime_error& e) {
    // By the message too: a rolled-back transaction has reset the connection's error code.
    const std::string what = e.what();
    for (int code : {SQLITE_CORRUPT, SQLITE_NOTADB}) {
      const bool now = db != nullptr && (sqlite3_errcode(db) & 0xff) == code;
      if (now || what.find(sqlite3_errstr(code)) != std::string::npos) {
        refuse(path + " is damaged (SQLite: " + sqlite3_errstr(code) +
               "); restore it from a copy or use another --db file.");
      }
    }
    throw;
  }
}

void exec(sqlite3* db, const std::string& sql) {
  char* message = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
    std::string text = message ? message : sqlite3_errmsg(db);
    sqlite3_free(message);
    throw std::runtime_error("SQLite error: " + text + " (in: " + sql.substr(0, 80) + ").");
  }
}

// A prepared statement; reset after each use so it can be cached.
class Stmt {
 public:
  Stmt() = default;
  Stmt(sqlite3* db, const std::string& sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
      sql_fail(db, "preparing \"" + sql.substr(0, 60) + "\"");
    }
  }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  Stmt(Stmt&& o) noexcept : db_(o.db_), stmt_(o.stmt_) { o.stmt_ = nullptr; }
  Stmt& operator=(Stmt&& o) noexcept {
    std::swap(db_, o.db_);
    std::swap(stmt_, o.stmt_);
    return *this;
  }
  ~Stmt() { sqlite3_finalize(stmt_); }

  Stmt& bind(int i, int64_t v) {
    check(sqlite3_bind_int64(stmt_, i, v));
    return *this;
  }
  Stmt& bind(int i, int v) { return bind(i, static_cast<int64_t>(v)); }
  Stmt& bind(int i, double v) {
    check(sqlite3_bind_double(stmt_, i, v));
    return *this;
  }
  Stmt& bind(int i, const std::string& v) {
    check(sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Stmt& bind_null(int i) {
    check(sqlite3_bind_null(stmt_, i));
    return *this;
  }
  // True while there is a row; false when done. Throws on error.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    const std::string message = sqlite3_errmsg(db_);
    sqlite3_reset(stmt_);
    throw std::runtime_error("SQLite error: " + message + ".");
  }
  void run() {
    while (step()) {
    }
    reset();
  }
  void reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  int64_t col_int(int i) const { return sqlite3_column_int64(stmt_, i); }
  double col_double(int i) const { return sqlite3_column_double(stmt_, i); }
  bool col_null(int i) const { return sqlite3_column_type(stmt_, i) == SQLITE_NULL; }
  std::string col_text(int i) const {
    const auto* p = sqlite3_column_text(stmt_, i);
    return p ? std::string(reinterpret_cast<const char*>(p),
                           static_cast<size_t>(sqlite3_column_bytes(stmt_, i)))
             : std::string();
  }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) sql_fail(db_, "binding a value");
  }
  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
};

int64_t pragma_int(sqlite3* db, const char* name) {
  Stmt s(db, std::string("PRAGMA ") + name);
  const int64_t v = s.step() ? s.col_int(0) : 0;
  s.reset();
  return v;
}

std::string quote_ident(const std::string& name) {
  return "\"" + name + "\"";
}

const char* column_type(FieldKind kind) {
  return kind == FieldKind::real ? "REAL" : "INTEGER";
}

void bind_value(Stmt& s, int i, const Value& v, FieldKind kind) {
  if (v.is_bool) {
    s.bind(i, static_cast<int64_t>(v.flag ? 1 : 0));
  } else if (kind == FieldKind::real) {
    s.bind(i, v.number.to_double());
  } else {
    s.bind(i, v.number.to_int());
  }
}

JobState parse_state(const std::string& s) {
  if (s == "pending") return JobState::pending;
  if (s == "leased") return JobState::leased;
  if (s == "done") return JobState::done;
  if (s == "failed") return JobState::failed;
  throw std::runtime_error("unknown job state \"" + s + "\" in the jobs table.");
}

bool finite_all(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

json groups_json(const sim::Snapshot& s) {
  return json{{"d", s.d_groups}, {"u", s.u_groups}, {"pc", s.pc_groups}};
}

// RAII transaction: rolls back unless committed.
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) { exec(db_, "BEGIN IMMEDIATE"); }
  void commit() {
    exec(db_, "COMMIT");
    done_ = true;
  }
  ~Transaction() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

 private:
  sqlite3* db_;
  bool done_ = false;
};

// The schema of version 1 (docs/schema.md). Axis columns are spliced into jobs and the view.
std::string schema_sql(const Spec& spec) {
  std::string axis_columns, axis_select;
  for (const AxisField* f : spec.fields()) {
    axis_columns += "  " + quote_ident(f->column) + " " + column_type(f->kind) + " NOT NULL,\n";
    axis_select += "j." + quote_ident(f->column) + ", ";
  }
  return R"(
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
  requeued INTEGER NOT NULL
);
CREATE TABLE jobs (
  id INTEGER PRIMARY KEY,
  key TEXT NOT NULL UNIQUE,
)" + axis_columns +
         R"(  seed INTEGER NOT NULL,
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
  SELECT j.id AS job_id, )" +
         axis_select + R"(j.seed, r.cost, r.d, r.u, r.pc, r.groups_json, r.steps,
         r.wall_seconds, r.worker, r.worker_host, r.sim_version, r.committed_at
  FROM jobs j JOIN results r ON r.job_id = j.id;
)";
}

bool file_exists(const std::string& path, struct stat* st) {
  return ::stat(path.c_str(), st) == 0;
}

// Checks a path before SQLite touches it, so that a refusal never modifies the file.
// Returns true when the file exists with content.
bool check_path(const std::string& path, bool writable, bool may_create) {
  if (path.empty()) refuse("the database path is empty.");
  struct stat st {};
  if (!file_exists(path, &st)) {
    if (!may_create) refuse(path + " does not exist.");
    const std::filesystem::path parent =
        std::filesystem::absolute(std::filesystem::path(path)).parent_path();
    std::error_code ec;
    if (!std::filesystem::is_directory(parent, ec)) {
      refuse("cannot create database " + path + ": directory " + parent.string() +
             " does not exist.");
    }
    if (::access(parent.c_str(), W_OK | X_OK) != 0) {
      refuse("cannot create database " + path + ": directory " + parent.string() +
             " is not writable.");
    }
    return false;
  }
  if (S_ISDIR(st.st_mode)) refuse(path + " is a directory, not a database file.");
  if (!S_ISREG(st.st_mode)) refuse(path + " is not a regular file.");
  if (::access(path.c_str(), writable ? (R_OK | W_OK) : R_OK) != 0) {
    refuse(path + " is not " + (writable ? "writable" : "readable") + ": " + std::strerror(errno) +
           ".");
  }
  if (st.st_size == 0) return false;
  char header[16] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(header, sizeof header);
  if (in.gcount() != 16 || std::memcmp(header, "SQLite format 3", 16) != 0) {
    refuse(path + " is not a swarmgrid database (it is not an SQLite file).");
  }
  return true;
}

}  // namespace

// ---- Prepared statements of the hot paths ------------------------------------------------

struct Store::Statements {
  Stmt lease, release, error, insert_result, mark_done, insert_series, upsert_worker, touch;
  explicit Statements(sqlite3* db)
      : lease(db,
              "UPDATE jobs SET state = 'leased', lease_holder = ?1, leased_at = ?2 "
              "WHERE id = ?3 AND state IN ('pending', 'leased')"),
        release(db,
                "UPDATE jobs SET state = 'pending', lease_holder = NULL, leased_at = NULL "
                "WHERE id = ?1 AND state = 'leased'"),
        error(db,
              "UPDATE jobs SET attempts = attempts + 1, error = ?1, lease_holder = NULL, "
              "leased_at = NULL, state = CASE WHEN attempts + 1 >= ?2 THEN 'failed' "
              "ELSE 'pending' END WHERE id = ?3 AND state IN ('pending', 'leased') "
              "RETURNING state"),
        insert_result(db,
                      "INSERT INTO results (job_id, cost, d, u, pc, groups_json, steps, seed, "
                      "wall_seconds, worker, worker_host, sim_version, run_id, committed_at) "
                      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14) "
                      "ON CONFLICT (job_id) DO NOTHING"),
        mark_done(db,
                  "UPDATE jobs SET state = 'done', lease_holder = NULL, leased_at = NULL "
                  "WHERE id = ?1"),
        insert_series(db,
                      "INSERT OR IGNORE INTO series (job_id, t, d, u, pc, pc_groups_json) "
                      "VALUES (?1, ?2, ?3, ?4, ?5, ?6)"),
        upsert_worker(db,
                      "INSERT INTO workers (id, host, threads, sim_version, protocol_version, "
                      "first_seen, last_seen) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?6) "
                      "ON CONFLICT (id) DO UPDATE SET host = excluded.host, "
                      "threads = excluded.threads, sim_version = excluded.sim_version, "
                      "protocol_version = excluded.protocol_version, "
                      "last_seen = MAX(last_seen, excluded.last_seen)"),
        touch(db, "UPDATE searches SET updated_at = ?1") {}
};

// ---- Free functions ------------------------------------------------------------------------

double unix_now() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

std::string utc_text(double unix_seconds) {
  const auto t = static_cast<std::time_t>(unix_seconds);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

const char* to_string(JobState state) {
  switch (state) {
    case JobState::pending:
      return "pending";
    case JobState::leased:
      return "leased";
    case JobState::done:
      return "done";
    case JobState::failed:
      return "failed";
  }
  return "?";
}

Provenance current_provenance(int protocol_version, std::string command_line) {
  const BuildInfo& info = build_info();
  Provenance p;
  p.release = info.release;
  p.sim_version = sim::kSimVersion;
  p.protocol_version = protocol_version;
  p.compiler = info.compiler;
  p.cxx_flags = info.cxx_flags;
  p.command_line = std::move(command_line);
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) == 0) p.host = host;
  p.pid = ::getpid();
  return p;
}

// ---- Store: opening --------------------------------------------------------------------------

struct StoreAccess {
  // Opens the connection and checks what the file is. Returns true when it holds a search.
  static bool connect(Store& s, const std::string& path, bool writable, bool may_create,
                      const StoreOptions& options, bool* created_file) {
    s.path_ = path;
    s.writable_ = writable;
    s.options_ = options;
    (void)check_path(path, writable, may_create);
    *created_file = false;
    if (writable) {
      // The advisory lock proves that no other writer (coordinator, retry) holds the file.
      struct stat st {};
      const bool existed = file_exists(path, &st);
      s.lock_fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
      if (s.lock_fd_ < 0) {
        refuse("cannot create database " + path + ": " + std::strerror(errno) + ".");
      }
      *created_file = !existed;
      if (::flock(s.lock_fd_, LOCK_EX | LOCK_NB) != 0) {
        refuse(path +
               " is in use by another swarmgrid process (a coordinator or retry); stop it "
               "first.");
      }
    }
    const int flags =
        (writable ? SQLITE_OPEN_READWRITE : SQLITE_OPEN_READONLY) | SQLITE_OPEN_NOMUTEX;
    if (sqlite3_open_v2(path.c_str(), &s.db_, flags, nullptr) != SQLITE_OK) {
      const std::string message = s.db_ ? sqlite3_errmsg(s.db_) : "out of memory";
      refuse("cannot open database " + path + ": " + message + ".");
    }
    sqlite3_extended_result_codes(s.db_, 1);
    sqlite3_busy_timeout(s.db_, options.busy_timeout_ms);
    int64_t app_id = 0, version = 0, objects = 0;
    try {
      app_id = pragma_int(s.db_, "application_id");
      version = pragma_int(s.db_, "user_version");
      Stmt count(s.db_, "SELECT COUNT(*) FROM sqlite_master");
      objects = count.step() ? count.col_int(0) : 0;
    } catch (const std::runtime_error&) {
      refuse(path + " is not a swarmgrid database (SQLite cannot read it).");
    }
    if (app_id != kStoreApplicationId) {
      if (objects > 0 || app_id != 0 || version != 0) {
        refuse(path + " is an SQLite database of another program, not a swarmgrid store.");
      }
      if (!may_create) refuse(path + " holds no swarmgrid search.");
      return false;
    }
    if (version > kStoreSchemaVersion) {
      refuse(path + " has store schema version " + std::to_string(version) +
             ", newer than this swarmgrid's (" + std::to_string(kStoreSchemaVersion) +
             "); use a newer swarmgrid.");
    }
    if (version < 1)
      refuse(path + " has an unknown store schema version " + std::to_string(version) + ".");
    if (writable) {
      exec(s.db_, "PRAGMA journal_mode = WAL");
      exec(s.db_, "PRAGMA synchronous = NORMAL");
    }
    exec(s.db_, "PRAGMA foreign_keys = ON");
    return true;
  }

  static Spec stored_spec(sqlite3* db, const std::string& path) {
    Stmt q(db, "SELECT spec_json FROM searches WHERE id = 1");
    if (!q.step()) refuse(path + " holds no swarmgrid search (its searches table is empty).");
    json j;
    try {
      j = json::parse(q.col_text(0));
    } catch (const json::exception&) {
      throw std::runtime_error(path + ": the stored spec is not valid JSON.");
    }
    return parse_spec(j, path + " (stored spec)");
  }

  // jobs_ from the jobs table, matched to `spec`'s enumeration through the job keys.
  static void load_jobs(Store& s) {
    std::unordered_map<std::string, Job> by_key;
    for (Job& job : enumerate_jobs(s.spec_)) {
      std::string key = job_key(s.spec_, job);
      by_key.emplace(std::move(key), std::move(job));
    }
    s.jobs_.clear();
    s.keys_.clear();
    Stmt q(s.db_, "SELECT id, key FROM jobs ORDER BY id");
    while (q.step()) {
      const int64_t id = q.col_int(0);
      const std::string key = q.col_text(1);
      auto it = by_key.find(key);
      if (id != static_cast<int64_t>(s.jobs_.size()) || it == by_key.end()) {
        throw std::runtime_error(s.path_ + ": job " + std::to_string(id) + " (" + key +
                                 ") does not match the stored spec.");
      }
      Job job = it->second;
      job.index = id;
      s.jobs_.push_back(std::move(job));
      s.keys_.emplace_back(key, id);
    }
    std::sort(s.keys_.begin(), s.keys_.end());
  }

  static int64_t insert_provenance(sqlite3* db, const Provenance& p, const char* event,
                                   double now) {
    Stmt ins(db,
             "INSERT INTO provenance (event, started_at, swarmgrid_release, sim_version, "
             "protocol_version, compiler, cxx_flags, command_line, host, pid, jobs_added, "
             "requeued) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, 0, 0)");
    ins.bind(1, std::string(event)).bind(2, now).bind(3, p.release).bind(4, p.sim_version);
    ins.bind(5, p.protocol_version).bind(6, p.compiler).bind(7, p.cxx_flags);
    ins.bind(8, p.command_line).bind(9, p.host).bind(10, p.pid);
    ins.run();
    return sqlite3_last_insert_rowid(db);
  }

  // Inserts the jobs of `spec` whose keys are not in `existing`, ids from `next_id` on.
  static int64_t insert_jobs(sqlite3* db, const Spec& spec,
                             const std::unordered_map<std::string, int64_t>& existing,
                             int64_t next_id, int64_t run_id) {
    const auto fields = spec.fields();
    std::string cols = "id, key, ", params = "?1, ?2, ";
    int n = 2;
    for (const AxisField* f : fields) {
      cols += quote_ident(f->column) + ", ";
      params += '?';
      params += std::to_string(++n);
      params += ", ";
    }
    cols += "seed, added_by_run";
    params += '?';
    params += std::to_string(n + 1);
    params += ", ?";
    params += std::to_string(n + 2);
    Stmt ins(db, "INSERT INTO jobs (" + cols + ") VALUES (" + params + ")");
    int64_t added = 0;
    for (const Job& job : enumerate_jobs(spec)) {
      const std::string key = job_key(spec, job);
      if (existing.count(key)) continue;
      ins.bind(1, next_id++).bind(2, key);
      for (size_t i = 0; i < fields.size(); ++i) {
        bind_value(ins, static_cast<int>(i) + 3, job.values[i], fields[i]->kind);
      }
      ins.bind(n + 1, static_cast<int64_t>(job.seed)).bind(n + 2, run_id);
      ins.run();
      ++added;
    }
    return added;
  }
};

Store Store::open_for_spec(const std::string& path, const Spec& spec, const Provenance& provenance,
                           const StoreOptions& options, OpenReport* report) {
  for (uint64_t seed : spec.seeds) {
    if (seed > static_cast<uint64_t>(INT64_MAX))
      refuse("seed " + std::to_string(seed) + " is too large for the store (at most 2^63 − 1).");
  }
  Store s;
  bool created_file = false;
  OpenReport info;
  try {
    const bool has_search = StoreAccess::connect(s, path, true, true, options, &created_file);
    const double now = unix_now();
    if (!has_search) {
      exec(s.db_, "PRAGMA journal_mode = WAL");
      exec(s.db_, "PRAGMA synchronous = NORMAL");
      exec(s.db_, "PRAGMA foreign_keys = ON");
      Transaction tx(s.db_);
      exec(s.db_, schema_sql(spec));
      exec(s.db_, "PRAGMA application_id = " + std::to_string(kStoreApplicationId));
      exec(s.db_, "PRAGMA user_version = " + std::to_string(kStoreSchemaVersion));
      s.run_id_ = StoreAccess::insert_provenance(s.db_, provenance, "create", now);
      Stmt ins(s.db_,
               "INSERT INTO searches (id, name, spec_json, jobs, sim_version, protocol_version, "
               "swarmgrid_release, created_at, updated_at) VALUES (1, ?1, ?2, ?3, ?4, ?5, ?6, "
               "?7, ?7)");
      ins.bind(1, spec.name).bind(2, spec_to_json(spec).dump()).bind(3, spec.jobs());
      ins.bind(4, provenance.sim_version).bind(5, provenance.protocol_version);
      ins.bind(6, provenance.release).bind(7, now);
      ins.run();
      info.kind = OpenReport::created;
      info.jobs_added = StoreAccess::insert_jobs(s.db_, spec, {}, 0, s.run_id_);
      Stmt upd(s.db_, "UPDATE provenance SET jobs_added = ?1 WHERE id = ?2");
      upd.bind(1, info.jobs_added).bind(2, s.run_id_).run();
      tx.commit();
    } else {
      Transaction tx(s.db_);
      const Spec stored = StoreAccess::stored_spec(s.db_, path);
      const std::string change = spec_change_error(stored, spec);
      if (!change.empty()) {
        refuse(path + " holds search \"" + stored.name + "\" and the given spec differs: " +
               change + " Use another --db file for a different search.");
      }
      {
        Stmt q(s.db_, "SELECT sim_version FROM searches WHERE id = 1");
        const int64_t stored_version = q.step() ? q.col_int(0) : 0;
        if (stored_version != provenance.sim_version) {
          refuse(path + " holds results of sim_version " + std::to_string(stored_version) +
                 " and this swarmgrid has sim_version " + std::to_string(provenance.sim_version) +
                 "; results would mix, so use another --db file.");
        }
      }
      const bool extend = spec_extends(stored, spec);
      info.kind = extend ? OpenReport::extended : OpenReport::resumed;
      s.run_id_ =
          StoreAccess::insert_provenance(s.db_, provenance, extend ? "extend" : "resume", now);
      if (extend) {
        std::unordered_map<std::string, int64_t> existing;
        int64_t next_id = 0;
        Stmt q(s.db_, "SELECT id, key FROM jobs");
        while (q.step()) {
          existing.emplace(q.col_text(1), q.col_int(0));
          next_id = std::max(next_id, q.col_int(0) + 1);
        }
        info.jobs_added = StoreAccess::insert_jobs(s.db_, spec, existing, next_id, s.run_id_);
        Stmt upd(s.db_,
                 "UPDATE searches SET spec_json = ?1, jobs = ?2, updated_at = ?3, "
                 "finished_at = NULL WHERE id = 1");
        upd.bind(1, spec_to_json(spec).dump()).bind(2, spec.jobs()).bind(3, now).run();
      }
      Stmt requeue(s.db_,
                   "UPDATE jobs SET state = 'pending', lease_holder = NULL, leased_at = NULL "
                   "WHERE state = 'leased'");
      requeue.run();
      info.requeued = sqlite3_changes(s.db_);
      Stmt upd(s.db_, "UPDATE provenance SET jobs_added = ?1, requeued = ?2 WHERE id = ?3");
      upd.bind(1, info.jobs_added).bind(2, info.requeued).bind(3, s.run_id_).run();
      tx.commit();
    }
    // The given spec (it may order values differently from the stored one); ids come from the
    // file.
    s.spec_ = spec;
    StoreAccess::load_jobs(s);
    s.stmts_ = std::make_unique<Statements>(s.db_);
  } catch (...) {
    sqlite3* const db = s.db_;
    s.run_id_ = 0;  // nothing to close
    if (created_file) {
      s.close_noexcept();
      std::error_code ec;
      std::filesystem::remove(path, ec);
      std::filesystem::remove(path + "-wal", ec);
      std::filesystem::remove(path + "-shm", ec);
      std::filesystem::remove(path + "-journal", ec);
      throw;
    }
    try {
      rethrow_if_damaged(db, path);
    } catch (...) {
      s.close_noexcept();
      throw;
    }
  }
  info.run_id = s.run_id_;
  if (report) *report = info;
  return s;
}

Store Store::open_existing(const std::string& path, bool writable, const StoreOptions& options) {
  Store s;
  bool created_file = false;
  try {
    StoreAccess::connect(s, path, writable, false, options, &created_file);
    s.spec_ = StoreAccess::stored_spec(s.db_, path);
    StoreAccess::load_jobs(s);
    if (writable) s.stmts_ = std::make_unique<Statements>(s.db_);
  } catch (...) {
    try {
      rethrow_if_damaged(s.db_, path);
    } catch (...) {
      s.close_noexcept();
      throw;
    }
  }
  return s;
}

Store::Store(Store&& o) noexcept {
  *this = std::move(o);
}

Store& Store::operator=(Store&& o) noexcept {
  if (this != &o) {
    close_noexcept();
    stmts_ = std::move(o.stmts_);
    db_ = std::exchange(o.db_, nullptr);
    lock_fd_ = std::exchange(o.lock_fd_, -1);
    path_ = std::move(o.path_);
    spec_ = std::move(o.spec_);
    jobs_ = std::move(o.jobs_);
    keys_ = std::move(o.keys_);
    options_ = o.options_;
    writable_ = o.writable_;
    run_id_ = std::exchange(o.run_id_, 0);
  }
  return *this;
}

Store::~Store() {
  close_noexcept();
}

void Store::close_noexcept() {
  if (db_ != nullptr && writable_ && run_id_ != 0) {
    try {
      close_run();
    } catch (...) {
      // The destructor must not throw; an unclosed run row only lacks its end time.
    }
  }
  stmts_.reset();
  if (db_ != nullptr) {
    sqlite3_close_v2(db_);
    db_ = nullptr;
  }
  // Closed after SQLite: closing another descriptor of the file earlier would drop SQLite's
  // POSIX locks.
  if (lock_fd_ >= 0) {
    ::close(lock_fd_);
    lock_fd_ = -1;
  }
}

void Store::close_run() {
  if (db_ == nullptr || !writable_ || run_id_ == 0) return;
  const double now = unix_now();
  Transaction tx(db_);
  Stmt end(db_, "UPDATE provenance SET ended_at = ?1 WHERE id = ?2");
  end.bind(1, now).bind(2, run_id_).run();
  Stmt fin(db_,
           "UPDATE searches SET updated_at = ?1, finished_at = CASE WHEN EXISTS (SELECT 1 FROM "
           "jobs WHERE state IN ('pending', 'leased')) THEN NULL ELSE COALESCE(finished_at, ?1) "
           "END WHERE id = 1");
  fin.bind(1, now).run();
  tx.commit();
  run_id_ = 0;
}

// ---- Store: reading ----------------------------------------------------------------------

int64_t Store::job_id(const std::string& key) const {
  auto it = std::lower_bound(keys_.begin(), keys_.end(), std::make_pair(key, int64_t{-1}));
  return it != keys_.end() && it->first == key ? it->second : -1;
}

std::vector<int64_t> Store::pending_jobs() {
  std::vector<int64_t> out;
  Stmt q(db_, "SELECT id FROM jobs WHERE state = 'pending' ORDER BY id");
  while (q.step()) out.push_back(q.col_int(0));
  return out;
}

JobRow Store::job_row(int64_t id) {
  Stmt q(db_, "SELECT id, state, attempts, lease_holder, error FROM jobs WHERE id = ?1");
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
  Stmt q(db_, "SELECT state, COUNT(*) FROM jobs GROUP BY state");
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
  Stmt q(db_,
         "SELECT name, spec_json, sim_version, created_at, updated_at, finished_at FROM searches "
         "WHERE id = 1");
  if (q.step()) {
    info.name = q.col_text(0);
    info.spec_json = json::parse(q.col_text(1));
    info.sim_version = static_cast<int>(q.col_int(2));
    info.created_at = q.col_double(3);
    info.updated_at = q.col_double(4);
    info.finished_at = q.col_null(5) ? 0 : q.col_double(5);
  }
  return info;
}

std::vector<WorkerRow> Store::workers() {
  std::vector<WorkerRow> out;
  Stmt q(db_,
         "SELECT w.id, w.host, w.threads, w.sim_version, w.protocol_version, w.first_seen, "
         "w.last_seen, (SELECT COUNT(*) FROM results r WHERE r.worker = w.id) "
         "FROM workers w ORDER BY w.last_seen DESC, w.id");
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
  Stmt last(db_, "SELECT MAX(committed_at) FROM results");
  if (!last.step() || last.col_null(0)) return 0;
  const double t1 = last.col_double(0);
  // Results committed after the earliest commit of the window, over the time since it: the
  // first batch's own results happened before its timestamp, so they are not counted.
  Stmt q(db_, "SELECT MIN(committed_at), COUNT(*) FROM results WHERE committed_at >= ?1");
  q.bind(1, t1 - window_seconds);
  if (!q.step() || q.col_null(0)) return 0;
  const double t0 = q.col_double(0);
  if (t1 <= t0) return 0;
  Stmt first(db_, "SELECT COUNT(*) FROM results WHERE committed_at = ?1");
  first.bind(1, t0);
  const int64_t at_t0 = first.step() ? first.col_int(0) : 0;
  return static_cast<double>(q.col_int(1) - at_t0) / (t1 - t0);
}

std::vector<std::string> Store::axis_columns() const {
  std::vector<std::string> out;
  for (const AxisField* f : spec_.fields()) out.push_back(f->column);
  return out;
}

// ---- Store: writing ----------------------------------------------------------------------

int64_t Store::requeue_leased() {
  if (!writable_) throw std::logic_error("requeue_leased on a read-only store");
  exec(db_,
       "UPDATE jobs SET state = 'pending', lease_holder = NULL, leased_at = NULL "
       "WHERE state = 'leased'");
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
  const auto njobs = static_cast<int64_t>(jobs_.size());
  auto check_id = [&](int64_t id) {
    if (id < 0 || id >= njobs) {
      throw std::invalid_argument("job " + std::to_string(id) + " is not a job of search \"" +
                                  spec_.name + "\".");
    }
  };
  // Validate everything first: a bad item must not leave half a batch behind (the transaction
  // would roll it back anyway; this keeps the message clear).
  for (const JobUpdate& u : batch.updates) check_id(u.job_id);
  for (const ResultRecord& r : batch.results) {
    check_id(r.job_id);
    const sim::Snapshot& f = r.run.final;
    if (!std::isfinite(r.run.cost) || !std::isfinite(f.d) || !std::isfinite(f.u) ||
        !std::isfinite(f.pc) || !finite_all(f.d_groups) || !finite_all(f.u_groups) ||
        !finite_all(f.pc_groups) || !std::isfinite(r.wall_seconds)) {
      throw std::invalid_argument("the result of job " + std::to_string(r.job_id) +
                                  " has a non-finite metric.");
    }
  }
  const double now = unix_now();
  Statements& st = *stmts_;
  Transaction tx(db_);
  for (const JobUpdate& u : batch.updates) {
    switch (u.kind) {
      case JobUpdate::lease:
        st.lease.bind(1, u.text).bind(2, now).bind(3, u.job_id).run();
        break;
      case JobUpdate::release:
        st.release.bind(1, u.job_id).run();
        break;
      case JobUpdate::error: {
        st.error.bind(1, u.text).bind(2, options_.max_attempts).bind(3, u.job_id);
        if (st.error.step() && st.error.col_text(0) == "failed") {
          report.newly_failed.push_back(u.job_id);
        }
        st.error.reset();
        break;
      }
    }
  }
  for (const ResultRecord& r : batch.results) {
    st.insert_result.bind(1, r.job_id).bind(2, r.run.cost).bind(3, r.run.final.d);
    st.insert_result.bind(4, r.run.final.u).bind(5, r.run.final.pc);
    st.insert_result.bind(6, groups_json(r.run.final).dump());
    st.insert_result.bind(7, r.run.steps).bind(8, static_cast<int64_t>(r.run.seed));
    st.insert_result.bind(9, r.wall_seconds).bind(10, r.worker).bind(11, r.worker_host);
    st.insert_result.bind(12, r.run.sim_version).bind(13, run_id_).bind(14, now);
    st.insert_result.run();
    if (sqlite3_changes(db_) == 0) {
      report.duplicate_results.push_back(r.job_id);
      continue;
    }
    ++report.results_committed;
    st.mark_done.bind(1, r.job_id).run();
    if (spec_.series_every > 0) {
      for (const sim::SeriesRow& row : r.run.series) {
        st.insert_series.bind(1, r.job_id).bind(2, row.t).bind(3, row.d).bind(4, row.u);
        st.insert_series.bind(5, row.pc).bind(6, json(row.pc_groups).dump());
        st.insert_series.run();
      }
    }
  }
  for (const WorkerSeen& w : batch.workers) {
    st.upsert_worker.bind(1, w.id).bind(2, w.host).bind(3, w.threads).bind(4, w.sim_version);
    st.upsert_worker.bind(5, w.protocol_version).bind(6, w.last_seen > 0 ? w.last_seen : now);
    st.upsert_worker.run();
  }
  st.touch.bind(1, now).run();
  tx.commit();
  return report;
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
