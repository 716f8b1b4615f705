// Opening and closing a store: the file checks, the lock, creating, resuming or extending a
// search, and the provenance row of each run. Reads are in reads.cpp, writes in writes.cpp.

#include "store/store.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <unordered_map>

#include "common/text.h"
#include "common/version.h"
#include "sim/version.h"
#include "store/prepared.h"
#include "store/schema.h"
#include "store/search_kinds.h"
#include "store/statement.h"
#include "store/store_file.h"

namespace swarmgrid {
namespace {

using nlohmann::json;
using namespace store_sql;

using namespace store_file;

// migrate_schema with a sentence: a file that cannot be brought up to date is left as it was.
void migrate_or_refuse(sqlite3* db, const std::string& path, int64_t version) {
  try {
    migrate_schema(db, version);
  } catch (const std::runtime_error& e) {
    std::string reason = e.what();
    if (!reason.empty() && reason.back() == '.') reason.pop_back();
    refuse(path + " could not be brought from store schema version " + std::to_string(version) +
           " to " + std::to_string(kStoreSchemaVersion) + " (" + reason +
           "); the file is left as it was.");
  }
}

void refuse_unstorable_seeds(const Spec& spec) {
  const GridSearch* grid = spec.grid();  // a method search's seed range was checked at parse
  if (grid == nullptr) return;
  for (uint64_t seed : grid->seeds) {
    if (seed > static_cast<uint64_t>(INT64_MAX))
      refuse("seed " + std::to_string(seed) + " is too large for the store (at most 2^63 − 1).");
  }
}

}  // namespace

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
    check_side_files(path, writable);
    const bool immutable = !writable && read_only_folder_needs_immutable(path);
    struct stat side {};
    s.reader_made_side_files_ = !writable && !immutable && !file_exists(path + "-wal", &side) &&
                                !file_exists(path + "-shm", &side);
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
    const int flags = (writable ? SQLITE_OPEN_READWRITE : SQLITE_OPEN_READONLY) |
                      SQLITE_OPEN_NOMUTEX | (immutable ? SQLITE_OPEN_URI : 0);
    // No writer can run beside it: a writer would have to create PATH-wal in that folder.
    const std::string name = immutable ? "file:" + uri_path(path) + "?immutable=1" : path;
    if (sqlite3_open_v2(name.c_str(), &s.db_, flags, nullptr) != SQLITE_OK) {
      const std::string message = s.db_ ? sqlite3_errmsg(s.db_) : "out of memory";
      refuse("cannot open database " + path + ": " + message + ".");
    }
    sqlite3_extended_result_codes(s.db_, 1);
    sqlite3_busy_timeout(s.db_, options.busy_timeout_ms);
    int64_t app_id = 0, version = 0, objects = 0;
    try {
      app_id = pragma_int(s.db_, "application_id");
      version = pragma_int(s.db_, "user_version");
      Statement count(s.db_, "SELECT COUNT(*) FROM sqlite_master");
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
    // A writer brings an older file up to date, before anything else changes it (a failed
    // migration leaves the file as it was); a reader reads it as it is.
    if (writable) {
      migrate_or_refuse(s.db_, path, version);
      version = kStoreSchemaVersion;
      use_wal(s.db_);
    }
    s.schema_version_ = version;
    exec(s.db_, "PRAGMA foreign_keys = ON");
    return true;
  }

  static Spec stored_spec(sqlite3* db, const std::string& path) {
    Statement q(db, "SELECT spec_json FROM searches WHERE id = 1");
    if (!q.step()) refuse(path + " holds no swarmgrid search (its searches table is empty).");
    json j;
    try {
      j = json::parse(q.col_text(0));
    } catch (const json::exception&) {
      throw std::runtime_error(path + ": the stored spec is not valid JSON.");
    }
    return parse_spec(j, path + " (stored spec)");
  }

  // jobs_ from the jobs table, each checked against the spec (store/search_kinds.h).
  static void load_jobs(Store& s) {
    LoadedJobs loaded = store_sql::load_jobs(s.db_, s.path_, s.spec_);
    s.jobs_ = std::move(loaded.jobs);
    s.keys_ = std::move(loaded.keys);
  }

  static int64_t insert_provenance(sqlite3* db, const Provenance& p, const char* event,
                                   double now) {
    Statement ins(db,
                  "INSERT INTO provenance (event, started_at, swarmgrid_release, sim_version, "
                  "protocol_version, compiler, cxx_flags, command_line, host, pid, jobs_added, "
                  "requeued, endpoint) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, 0, 0, "
                  "?11)");
    ins.bind(1, std::string(event)).bind(2, now).bind(3, p.release).bind(4, p.sim_version);
    ins.bind(5, p.protocol_version).bind(6, p.compiler).bind(7, p.cxx_flags);
    ins.bind(8, p.command_line).bind(9, p.host).bind(10, p.pid);
    if (p.endpoint.empty()) {
      ins.bind_null(11);
    } else {
      ins.bind(11, p.endpoint);
    }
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
    Statement ins(db, "INSERT INTO jobs (" + cols + ") VALUES (" + params + ")");
    int64_t added = 0;
    for (const Job& job : enumerate_jobs(spec)) {
      const std::string key = job_key(spec, job);
      if (existing.count(key)) continue;
      ins.bind(1, next_id++).bind(2, key);
      for (size_t i = 0; i < fields.size(); ++i) {
        bind_axis_value(ins, static_cast<int>(i) + 3, job.values[i], fields[i]->kind);
      }
      ins.bind(n + 1, static_cast<int64_t>(job.seed)).bind(n + 2, run_id);
      ins.run();
      ++added;
    }
    return added;
  }

  // A new file: the schema, the file's marks, the search row and every job, in one
  // transaction.
  static OpenReport create_search(Store& s, const Spec& spec, const Provenance& provenance,
                                  double now) {
    use_wal(s.db_);
    exec(s.db_, "PRAGMA foreign_keys = ON");
    Transaction tx(s.db_);
    exec(s.db_, schema_sql(spec));
    exec(s.db_, "PRAGMA application_id = " + std::to_string(kStoreApplicationId));
    exec(s.db_, "PRAGMA user_version = " + std::to_string(kStoreSchemaVersion));
    s.schema_version_ = kStoreSchemaVersion;
    s.run_id_ = insert_provenance(s.db_, provenance, "create", now);
    Statement ins(s.db_,
                  "INSERT INTO searches (id, name, spec_json, jobs, sim_version, protocol_version, "
                  "swarmgrid_release, created_at, updated_at) VALUES (1, ?1, ?2, ?3, ?4, ?5, ?6, "
                  "?7, ?7)");
    ins.bind(1, spec.name).bind(2, spec_to_json(spec).dump()).bind(3, spec.jobs());
    ins.bind(4, provenance.sim_version).bind(5, provenance.protocol_version);
    ins.bind(6, provenance.release).bind(7, now);
    ins.run();
    OpenReport info;
    info.kind = OpenReport::created;
    info.jobs_added = insert_jobs(s.db_, spec, {}, 0, s.run_id_);
    Statement upd(s.db_, "UPDATE provenance SET jobs_added = ?1 WHERE id = ?2");
    upd.bind(1, info.jobs_added).bind(2, s.run_id_).run();
    tx.commit();
    return info;
  }

  // An existing search: the same spec resumes it, a spec that only adds values or seeds
  // extends it; either way the leases of the dead run go back to pending.
  static OpenReport continue_search(Store& s, const std::string& path, const Spec& spec,
                                    const Provenance& provenance, double now) {
    Transaction tx(s.db_);
    const Spec stored = stored_spec(s.db_, path);
    refuse_changed_spec(path, stored, spec);
    refuse_other_sim_version(s.db_, path, provenance.sim_version);
    const bool extend = spec_extends(stored, spec);
    OpenReport info;
    info.kind = extend ? OpenReport::extended : OpenReport::resumed;
    s.run_id_ = insert_provenance(s.db_, provenance, extend ? "extend" : "resume", now);
    if (extend) info.jobs_added = add_new_jobs(s.db_, spec, s.run_id_, now);
    Statement requeue(s.db_, kRequeueLeasedSql);
    requeue.run();
    info.requeued = sqlite3_changes(s.db_);
    Statement upd(s.db_, "UPDATE provenance SET jobs_added = ?1, requeued = ?2 WHERE id = ?3");
    upd.bind(1, info.jobs_added).bind(2, info.requeued).bind(3, s.run_id_).run();
    tx.commit();
    return info;
  }

  static void refuse_changed_spec(const std::string& path, const Spec& stored, const Spec& given) {
    const std::string change = spec_change_error(stored, given);
    if (!change.empty()) {
      refuse(path + " holds search \"" + stored.name + "\" and the given spec differs: " + change +
             " Use another --db file for a different search.");
    }
  }

  static void refuse_other_sim_version(sqlite3* db, const std::string& path, int sim_version) {
    Statement q(db, "SELECT sim_version FROM searches WHERE id = 1");
    const int64_t stored_version = q.step() ? q.col_int(0) : 0;
    if (stored_version != sim_version) {
      refuse(path + " holds results of sim_version " + std::to_string(stored_version) +
             " and this swarmgrid has sim_version " + std::to_string(sim_version) +
             "; results would mix, so use another --db file.");
    }
  }

  // The jobs of the extended spec that the file lacks, numbered after the existing ones, and
  // the spec stored in its new form.
  static int64_t add_new_jobs(sqlite3* db, const Spec& spec, int64_t run_id, double now) {
    std::unordered_map<std::string, int64_t> existing;
    int64_t next_id = 0;
    Statement q(db, "SELECT id, key FROM jobs");
    while (q.step()) {
      existing.emplace(q.col_text(1), q.col_int(0));
      next_id = std::max(next_id, q.col_int(0) + 1);
    }
    const int64_t added = insert_jobs(db, spec, existing, next_id, run_id);
    Statement upd(db,
                  "UPDATE searches SET spec_json = ?1, jobs = ?2, updated_at = ?3, "
                  "finished_at = NULL WHERE id = 1");
    upd.bind(1, spec_to_json(spec).dump()).bind(2, spec.jobs()).bind(3, now).run();
    return added;
  }

  // Inside the catch block of open_for_spec: a file this call created is removed again; an
  // existing one is left as it was, and a damaged one is said to be damaged.
  [[noreturn]] static void abandon_open(Store& s, const std::string& path, bool created_file) {
    sqlite3* const db = s.db_;
    s.run_id_ = 0;  // nothing to close
    if (created_file) {
      s.close_noexcept();
      std::error_code ec;
      for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
        std::filesystem::remove(path + suffix, ec);
      }
      throw;
    }
    try {
      rethrow_if_damaged(db, path);
    } catch (...) {
      s.close_noexcept();
      throw;
    }
  }
};

Store Store::open_for_spec(const std::string& path, const Spec& spec, const Provenance& provenance,
                           const StoreOptions& options, OpenReport* report) {
  refuse_unstorable_seeds(spec);
  Store s;
  bool created_file = false;
  OpenReport info;
  try {
    const bool has_search = StoreAccess::connect(s, path, true, true, options, &created_file);
    const double now = unix_now();
    info = has_search ? StoreAccess::continue_search(s, path, spec, provenance, now)
                      : StoreAccess::create_search(s, spec, provenance, now);
    // The given spec (it may order values differently from the stored one); ids come from the
    // file.
    s.spec_ = spec;
    StoreAccess::load_jobs(s);
    s.stmts_ = std::make_unique<HotStatements>(s.db_);
  } catch (...) {
    StoreAccess::abandon_open(s, path, created_file);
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
    if (writable) s.stmts_ = std::make_unique<HotStatements>(s.db_);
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

bool Store::writer_running(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return held;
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
    reader_made_side_files_ = std::exchange(o.reader_made_side_files_, false);
    run_id_ = std::exchange(o.run_id_, 0);
    schema_version_ = o.schema_version_;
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
    if (reader_made_side_files_) remove_readers_side_files(path_);
    reader_made_side_files_ = false;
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
  Statement end(db_, "UPDATE provenance SET ended_at = ?1 WHERE id = ?2");
  end.bind(1, now).bind(2, run_id_).run();
  // A method search has finished when its strategy has, not merely between two batches.
  const std::string kind_unfinished = kind_unfinished_sql(spec_);
  const std::string unfinished = kind_unfinished.empty() ? "" : " OR " + kind_unfinished;
  Statement fin(db_,
                "UPDATE searches SET updated_at = ?1, finished_at = CASE WHEN EXISTS (SELECT 1 "
                "FROM jobs WHERE state IN ('pending', 'leased'))" +
                    unfinished + " THEN NULL ELSE COALESCE(finished_at, ?1) END WHERE id = 1");
  fin.bind(1, now).run();
  tx.commit();
  run_id_ = 0;
}

}  // namespace swarmgrid
