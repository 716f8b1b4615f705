#include "store/store.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>
#include <string>

#include "sql.h"
#include "test_util.h"

namespace swarmgrid {
namespace {

using test::TempDir;

std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

int64_t scalar(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sql;
  int64_t v = -1;
  if (sqlite3_step(st) == SQLITE_ROW) v = sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  return v;
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

Spec tiny_with_seeds(int seeds) {
  nlohmann::json j = spec_to_json(load_preset("test-tiny"));
  j["seeds"] = seeds;
  return parse_spec(j);
}

TEST(Store, CreatesEveryJobRowWithAxisColumns) {
  TempDir dir;
  OpenReport report;
  Store store = Store::open_for_spec(dir.file("s.db"), load_preset("test-tiny"),
                                     test::test_provenance(), {}, &report);
  EXPECT_EQ(report.kind, OpenReport::created);
  EXPECT_EQ(report.jobs_added, 8);
  const Counts c = store.counts();
  EXPECT_EQ(c.total, 8);
  EXPECT_EQ(c.pending, 8);
  EXPECT_EQ(store.pending_jobs().size(), 8u);
  EXPECT_EQ(store.axis_columns(), (std::vector<std::string>{"vl2", "vr2"}));
  test::SqlFile sql(store.path(), true);  // a second connection: what another process sees
  EXPECT_EQ(scalar(sql.get(), "PRAGMA user_version"), kStoreSchemaVersion);
  EXPECT_EQ(scalar(sql.get(), "PRAGMA application_id"), kStoreApplicationId);
  EXPECT_EQ(scalar(sql.get(), "SELECT COUNT(*) FROM jobs WHERE vl2 = -0.7 AND vr2 = 0.5"), 2);
  EXPECT_EQ(scalar(sql.get(), "SELECT COUNT(*) FROM provenance WHERE event = 'create'"), 1);
  for (const Job& job : store.jobs()) {
    EXPECT_EQ(store.job_id(job_key(store.spec(), job)), job.index);
  }
  EXPECT_EQ(store.job_id("nonsense"), -1);
  sqlite3* db = sql.get();
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &st, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)), "wal");
  sqlite3_finalize(st);
}

TEST(Store, ResumeKeepsResultsAndRequeuesLeases) {
  TempDir dir;
  const std::string path = dir.file("s.db");
  const Spec spec = load_preset("test-tiny");
  {
    Store store = Store::open_for_spec(path, spec, test::test_provenance());
    store.commit_results({test::run_job(store, 0), test::run_job(store, 1)});
    store.lease(2, "w1");
    store.lease(3, "w1");
    EXPECT_EQ(store.counts().leased, 2);
  }  // the "dead run": its leases stay in the file
  OpenReport report;
  Store store = Store::open_for_spec(path, spec, test::test_provenance(), {}, &report);
  EXPECT_EQ(report.kind, OpenReport::resumed);
  EXPECT_EQ(report.jobs_added, 0);
  EXPECT_EQ(report.requeued, 2);
  const Counts c = store.counts();
  EXPECT_EQ(c.done, 2);
  EXPECT_EQ(c.pending, 6);
  EXPECT_EQ(c.leased, 0);
  EXPECT_EQ(store.pending_jobs().front(), 2);
  test::SqlFile sql(store.path(), true);  // a second connection: what another process sees
  EXPECT_EQ(scalar(sql.get(), "SELECT COUNT(*) FROM provenance"), 2);
  EXPECT_EQ(scalar(sql.get(), "SELECT COUNT(*) FROM provenance WHERE ended_at IS NOT NULL"), 1);
}

TEST(Store, MoreSeedsExtendWithOnlyTheNewJobs) {
  TempDir dir;
  const std::string path = dir.file("s.db");
  {
    Store store = Store::open_for_spec(path, tiny_with_seeds(2), test::test_provenance());
    test::fill(store);
    EXPECT_EQ(store.counts().done, 8);
  }
  OpenReport report;
  Store store =
      Store::open_for_spec(path, tiny_with_seeds(3), test::test_provenance(), {}, &report);
  EXPECT_EQ(report.kind, OpenReport::extended);
  EXPECT_EQ(report.jobs_added, 4);
  const Counts c = store.counts();
  EXPECT_EQ(c.total, 12);
  EXPECT_EQ(c.done, 8);
  EXPECT_EQ(c.pending, 4);
  for (int64_t id : store.pending_jobs()) {
    EXPECT_GE(id, 8);
    EXPECT_EQ(store.jobs()[static_cast<size_t>(id)].seed, 3u);
  }
  // The stored spec is the extended one: reopening with it resumes.
  store = Store::open_existing(path, false);
  EXPECT_EQ(store.spec().grid()->seeds.size(), 3u);
  EXPECT_EQ(store.jobs().size(), 12u);
}

TEST(Store, MoreAxisValuesExtend) {
  TempDir dir;
  const std::string path = dir.file("s.db");
  { Store store = Store::open_for_spec(path, load_preset("test-tiny"), test::test_provenance()); }
  nlohmann::json j = spec_to_json(load_preset("test-tiny"));
  j["axes"][0]["values"] = {-0.7, 0.0, 0.5};  // a value in the middle
  OpenReport report;
  Store store = Store::open_for_spec(path, parse_spec(j), test::test_provenance(), {}, &report);
  EXPECT_EQ(report.kind, OpenReport::extended);
  EXPECT_EQ(report.jobs_added, 4);
  test::SqlFile sql(store.path(), true);  // a second connection: what another process sees
  EXPECT_EQ(scalar(sql.get(), "SELECT COUNT(*) FROM jobs WHERE vl2 = 0.0"), 4);
  EXPECT_EQ(scalar(sql.get(), "SELECT MIN(id) FROM jobs WHERE vl2 = 0.0"), 8);
}

TEST(Store, RefusesAChangedSpecAndLeavesTheFileAlone) {
  TempDir dir;
  const std::string path = dir.file("s.db");
  {
    Store store = Store::open_for_spec(path, load_preset("test-tiny"), test::test_provenance());
    test::fill(store);
  }
  const std::string before = file_bytes(path);
  nlohmann::json j = spec_to_json(load_preset("test-tiny"));
  j["scenario"]["duration"] = 30.0;
  const std::string why =
      refusal([&] { (void)Store::open_for_spec(path, parse_spec(j), test::test_provenance()); });
  EXPECT_NE(why.find("scenario key duration differs (stored 20.0, given 30.0)"), std::string::npos)
      << why;
  EXPECT_NE(why.find(path), std::string::npos);
  j = spec_to_json(load_preset("test-tiny"));
  j["seeds"] = 1;
  EXPECT_NE(refusal([&] {
              (void)Store::open_for_spec(path, parse_spec(j), test::test_provenance());
            }).find("drops seed 2"),
            std::string::npos);
  EXPECT_EQ(file_bytes(path), before);
  Store store = Store::open_existing(path, false);
  EXPECT_EQ(store.counts().done, 8);
}

TEST(Store, AtMostOneResultPerJob) {
  TempDir dir;
  Store store =
      Store::open_for_spec(dir.file("s.db"), load_preset("test-tiny"), test::test_provenance());
  const ResultRecord r = test::run_job(store, 5);
  BatchReport first = store.commit_results({r});
  EXPECT_EQ(first.results_committed, 1);
  EXPECT_TRUE(first.duplicate_results.empty());
  BatchReport again = store.commit_results({r, test::run_job(store, 6), r});
  EXPECT_EQ(again.results_committed, 1);
  EXPECT_EQ(again.duplicate_results, (std::vector<int64_t>{5, 5}));
  test::SqlFile sql(store.path(), true);  // a second connection: what another process sees
  EXPECT_EQ(scalar(sql.get(), "SELECT COUNT(*) FROM results"), 2);
  // The schema itself refuses a second row, whoever writes it.
  char* error = nullptr;
  EXPECT_NE(sqlite3_exec(sql.get(),
                         "INSERT INTO results (job_id, cost, d, u, pc, groups_json, steps, seed, "
                         "wall_seconds, worker, worker_host, sim_version, run_id, committed_at) "
                         "SELECT job_id, cost, d, u, pc, groups_json, steps, seed, wall_seconds, "
                         "worker, worker_host, sim_version, run_id, committed_at FROM results "
                         "WHERE job_id = 5",
                         nullptr, nullptr, &error),
            SQLITE_OK);
  sqlite3_free(error);
  EXPECT_EQ(store.job_row(5).state, JobState::done);
}

TEST(Store, StoredResultIsBitIdenticalToTheRun) {
  TempDir dir;
  Store store =
      Store::open_for_spec(dir.file("s.db"), load_preset("test-tiny"), test::test_provenance());
  const ResultRecord r = test::run_job(store, 3);
  store.commit_results({r});
  sqlite3_stmt* st = nullptr;
  test::SqlFile sql(store.path(), true);  // a second connection: what another process sees
  ASSERT_EQ(sqlite3_prepare_v2(sql.get(),
                               "SELECT cost, d, u, pc, groups_json, seed, steps FROM "
                               "results WHERE job_id = 3",
                               -1, &st, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_double(st, 0), r.run.cost);
  EXPECT_EQ(sqlite3_column_double(st, 1), r.run.final.d);
  EXPECT_EQ(sqlite3_column_double(st, 2), r.run.final.u);
  EXPECT_EQ(sqlite3_column_double(st, 3), r.run.final.pc);
  const auto groups =
      nlohmann::json::parse(reinterpret_cast<const char*>(sqlite3_column_text(st, 4)));
  EXPECT_EQ(groups["pc"].get<std::vector<double>>(), r.run.final.pc_groups);
  EXPECT_EQ(static_cast<uint64_t>(sqlite3_column_int64(st, 5)), store.jobs()[3].seed);
  EXPECT_EQ(sqlite3_column_int64(st, 6), r.run.steps);
  sqlite3_finalize(st);
}

TEST(Store, ABatchIsAllOrNothing) {
  TempDir dir;
  Store store =
      Store::open_for_spec(dir.file("s.db"), load_preset("test-tiny"), test::test_provenance());
  Batch batch;
  batch.updates.push_back({JobUpdate::lease, 0, "w1"});
  batch.results.push_back(test::run_job(store, 1));
  ResultRecord broken = test::run_job(store, 2);
  broken.run.final.pc = std::numeric_limits<double>::infinity();
  batch.results.push_back(broken);
  EXPECT_THROW(store.commit(batch), std::invalid_argument);
  batch.results.pop_back();
  ResultRecord unknown = test::run_job(store, 2);
  unknown.job_id = 99;
  batch.results.push_back(unknown);
  EXPECT_THROW(store.commit(batch), std::invalid_argument);
  // A failure inside SQLite (here: a worker row violating NOT NULL through a trigger we add)
  // rolls the whole transaction back too.
  test::SqlFile sql(store.path(), true);  // a second connection: what another process sees
  ASSERT_EQ(sqlite3_exec(sql.get(),
                         "CREATE TRIGGER boom BEFORE INSERT ON workers BEGIN "
                         "SELECT RAISE(ABORT, 'boom'); END",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  batch.results.pop_back();
  batch.workers.push_back({"w1", "host", 2, 1, 1, 0});
  EXPECT_THROW(store.commit(batch), std::runtime_error);
  EXPECT_EQ(scalar(sql.get(), "SELECT COUNT(*) FROM results"), 0);
  EXPECT_EQ(store.counts().pending, 8);
  ASSERT_EQ(sqlite3_exec(sql.get(), "DROP TRIGGER boom", nullptr, nullptr, nullptr), SQLITE_OK);
  const BatchReport ok = store.commit(batch);
  EXPECT_EQ(ok.results_committed, 1);
  EXPECT_EQ(store.counts().leased, 1);
  EXPECT_EQ(store.counts().done, 1);
  ASSERT_EQ(store.workers().size(), 1u);
  EXPECT_EQ(store.workers()[0].threads, 2);
}

TEST(Store, ErrorsFailAJobAfterMaxAttemptsAndRetryRequeues) {
  TempDir dir;
  const std::string path = dir.file("s.db");
  {
    StoreOptions options;
    options.max_attempts = 3;
    Store store =
        Store::open_for_spec(path, load_preset("test-tiny"), test::test_provenance(), options);
    store.lease(4, "w1");
    EXPECT_FALSE(store.report_error(4, "worker w1 died"));
    EXPECT_EQ(store.job_row(4).state, JobState::pending);
    EXPECT_EQ(store.job_row(4).attempts, 1);
    store.lease(4, "w2");
    EXPECT_EQ(store.job_row(4).lease_holder, "w2");
    EXPECT_FALSE(store.report_error(4, "boom"));
    Batch b;
    b.updates.push_back({JobUpdate::lease, 4, "w3"});
    b.updates.push_back({JobUpdate::error, 4, "placement failed"});
    const BatchReport report = store.commit(b);
    EXPECT_EQ(report.newly_failed, (std::vector<int64_t>{4}));
    const JobRow row = store.job_row(4);
    EXPECT_EQ(row.state, JobState::failed);
    EXPECT_EQ(row.attempts, 3);
    EXPECT_EQ(row.error, "placement failed");
    EXPECT_EQ(store.counts().failed, 1);
    // A failed job is not pending, and a lease does not revive it.
    store.lease(4, "w4");
    EXPECT_EQ(store.job_row(4).state, JobState::failed);
    store.lease(5, "w1");
    store.release(5);
    EXPECT_EQ(store.job_row(5).state, JobState::pending);
    EXPECT_EQ(store.job_row(5).attempts, 0);
  }
  Store store = Store::open_existing(path, true);
  EXPECT_EQ(store.retry_failed(), 1);
  EXPECT_EQ(store.job_row(4).state, JobState::pending);
  EXPECT_EQ(store.job_row(4).attempts, 0);
  EXPECT_EQ(store.retry_failed(), 0);
}

TEST(Store, SecondWriterIsRefused) {
  TempDir dir;
  const std::string path = dir.file("s.db");
  Store first = Store::open_for_spec(path, load_preset("test-tiny"), test::test_provenance());
  const std::string why = refusal(
      [&] { (void)Store::open_for_spec(path, load_preset("test-tiny"), test::test_provenance()); });
  EXPECT_NE(why.find("in use by another swarmgrid process"), std::string::npos) << why;
  EXPECT_NE(refusal([&] { (void)Store::open_existing(path, true); }).find("in use"),
            std::string::npos);
  // Readers are welcome while the writer works.
  Store reader = Store::open_existing(path, false);
  EXPECT_EQ(reader.counts().total, 8);
}

TEST(Store, Refusals) {
  TempDir dir;
  const Spec spec = load_preset("test-tiny");
  auto open = [&](const std::string& path) {
    return refusal([&] { (void)Store::open_for_spec(path, spec, test::test_provenance()); });
  };
  // Not an SQLite file: refused, bytes untouched.
  const std::string text = dir.file("notes.txt");
  { std::ofstream(text) << "my precious notes, not a database\n"; }
  const std::string before = file_bytes(text);
  EXPECT_NE(open(text).find("is not a swarmgrid database (it is not an SQLite file)"),
            std::string::npos);
  EXPECT_EQ(file_bytes(text), before);
  EXPECT_FALSE(std::filesystem::exists(text + "-wal"));

  // An SQLite file of another program.
  const std::string other = dir.file("other.db");
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(other.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE t (x); INSERT INTO t VALUES (42);", nullptr, nullptr,
                           nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  const std::string other_before = file_bytes(other);
  EXPECT_NE(open(other).find("an SQLite database of another program"), std::string::npos);
  EXPECT_EQ(file_bytes(other), other_before);
  EXPECT_NE(refusal([&] { (void)Store::open_existing(other, false); }).find("another program"),
            std::string::npos);

  // A future schema version: refused, and the search in it is intact.
  const std::string future = dir.file("future.db");
  { Store s = Store::open_for_spec(future, spec, test::test_provenance()); }
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(future.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "PRAGMA user_version = 99", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  }
  const std::string future_before = file_bytes(future);
  const std::string why = open(future);
  EXPECT_NE(why.find("schema version 99, newer than this swarmgrid's (2)"), std::string::npos)
      << why;
  EXPECT_EQ(file_bytes(future), future_before);

  // Unwritable paths and directories.
  EXPECT_NE(open(dir.file("missing/dir/s.db")).find("does not exist"), std::string::npos);
  EXPECT_NE(open("/proc/swarmgrid-test.db").find("cannot create database"), std::string::npos);
  EXPECT_NE(open(dir.file("")).find("is a directory"), std::string::npos);
  EXPECT_NE(open("").find("empty"), std::string::npos);
  EXPECT_NE(refusal([&] {
              (void)Store::open_existing(dir.file("nope.db"), false);
            }).find("does not exist"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir.file("nope.db")));
}

TEST(Store, SeriesOnlyWhenTheSpecAsks) {
  TempDir dir;
  {
    Store store = Store::open_for_spec(dir.file("plain.db"), load_preset("test-tiny"),
                                       test::test_provenance());
    ResultRecord r = test::run_job(store, 0);
    r.run.series.push_back({0.0, 1, 2, 0.5, {0.5}});  // even if a worker sends rows
    store.commit_results({r});
    test::SqlFile sql(store.path(), true);  // a second connection: what another process sees
    EXPECT_EQ(scalar(sql.get(), "SELECT COUNT(*) FROM series"), 0);
  }
  Store store = Store::open_for_spec(dir.file("series.db"), load_preset("test-series"),
                                     test::test_provenance());
  test::fill(store);
  test::SqlFile sql(store.path(), true);
  // 20 s every 5 s, t = 0 included: 5 rows per job.
  EXPECT_EQ(scalar(sql.get(), "SELECT COUNT(*) FROM series"), 5 * store.counts().total);
  EXPECT_EQ(scalar(sql.get(), "SELECT COUNT(DISTINCT t) FROM series"), 5);
}

TEST(Store, ProvenanceAndStatusFacts) {
  TempDir dir;
  const std::string path = dir.file("s.db");
  Provenance p = test::test_provenance();
  p.command_line = "swarmgrid run --preset test-tiny --db s.db";
  {
    Store store = Store::open_for_spec(path, load_preset("test-tiny"), p);
    store.record_workers({{"host:1", "host", 4, 1, 1, 0}});
    test::fill(store);
  }
  Store store = Store::open_existing(path, false);
  const SearchInfo info = store.search_info();
  EXPECT_EQ(info.name, "test-tiny");
  EXPECT_GT(info.finished_at, 0);
  EXPECT_EQ(info.spec_json["name"], "test-tiny");
  sqlite3_stmt* st = nullptr;
  test::SqlFile sql(store.path(), true);  // a second connection: what another process sees
  ASSERT_EQ(sqlite3_prepare_v2(sql.get(),
                               "SELECT command_line, compiler, cxx_flags, swarmgrid_release, "
                               "ended_at IS NOT NULL FROM provenance",
                               -1, &st, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(sqlite3_column_text(st, 0))), p.command_line);
  EXPECT_NE(std::string(reinterpret_cast<const char*>(sqlite3_column_text(st, 2)))
                .find("-ffp-contract=off"),
            std::string::npos);
  EXPECT_EQ(sqlite3_column_int(st, 4), 1);
  sqlite3_finalize(st);
  const auto workers = store.workers();
  ASSERT_EQ(workers.size(), 1u);
  EXPECT_EQ(workers[0].id, "host:1");
  EXPECT_GT(workers[0].last_seen, 0);
  EXPECT_GE(store.recent_rate(), 0);
}

// The endpoint a coordinator bound is kept in its run's provenance row.
TEST(Store, ProvenanceKeepsTheBoundEndpoint) {
  TempDir dir;
  const std::string path = dir.file("s.db");
  Provenance p = test::test_provenance();
  p.endpoint = "tcp://127.0.0.1:41234";
  { Store store = Store::open_for_spec(path, load_preset("test-tiny"), p); }
  { Store store = Store::open_for_spec(path, load_preset("test-tiny"), test::test_provenance()); }
  Store store = Store::open_existing(path, false);
  const std::vector<RunRow> runs = store.runs();
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].endpoint, "tcp://127.0.0.1:41234");
  EXPECT_FALSE(runs[1].endpoint) << "a run that bound nothing records NULL";
  EXPECT_EQ(runs[0].pid, p.pid);
  test::SqlFile sql(path);
  EXPECT_EQ(scalar(sql.get(), "SELECT COUNT(*) FROM provenance WHERE endpoint IS NULL"), 1);
}

// Files of schema version 1 (no provenance.endpoint): every read-only open reads them as they
// are, byte for byte untouched; a writable open adds the column, all of it or nothing.
TEST(Store, VersionOneFilesReadAsTheyAreAndMigrateOnAWritableOpen) {
  TempDir dir;
  const std::string path = dir.file("old.db");
  {
    Store store = Store::open_for_spec(path, load_preset("test-tiny"), test::test_provenance());
    test::fill(store);
  }
  {
    test::SqlFile sql(path, true);
    ASSERT_EQ(sqlite3_exec(sql.get(),
                           "ALTER TABLE provenance DROP COLUMN endpoint; PRAGMA user_version = 1; "
                           "PRAGMA journal_mode = DELETE",
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
  }
  const std::string before = file_bytes(path);
  {
    Store store = Store::open_existing(path, false);
    EXPECT_EQ(store.counts().done, 8);
    const std::vector<RunRow> runs = store.runs();
    ASSERT_EQ(runs.size(), 1u);
    EXPECT_FALSE(runs[0].endpoint);
    EXPECT_EQ(store.search_info().name, "test-tiny");
  }
  EXPECT_EQ(file_bytes(path), before) << "a reader never modifies an old file";
  EXPECT_FALSE(std::filesystem::exists(path + "-wal"));

  // A half-done migration is none: a file claiming version 1 that has the column already makes
  // the ALTER fail, and the file is left exactly as it was.
  const std::string odd = dir.file("odd.db");
  std::filesystem::copy_file(path, odd);
  {
    test::SqlFile sql(odd, true);
    ASSERT_EQ(sqlite3_exec(sql.get(), "ALTER TABLE provenance ADD COLUMN endpoint TEXT", nullptr,
                           nullptr, nullptr),
              SQLITE_OK);
  }
  const std::string odd_before = file_bytes(odd);
  const std::string why = refusal([&] { (void)Store::open_existing(odd, true); });
  EXPECT_NE(why.find("could not be brought from store schema version 1 to 2"), std::string::npos)
      << why;
  EXPECT_NE(why.find("the file is left as it was."), std::string::npos) << why;
  EXPECT_EQ(file_bytes(odd), odd_before);

  // A coordinator resuming it: the column is added (NULL for the old run), its own row has it.
  Provenance p = test::test_provenance();
  p.endpoint = "ipc:///tmp/resumed.sock";
  {
    Store store = Store::open_for_spec(path, load_preset("test-tiny"), p);
    EXPECT_EQ(store.counts().done, 8);
  }
  test::SqlFile sql(path);
  EXPECT_EQ(scalar(sql.get(), "PRAGMA user_version"), kStoreSchemaVersion);
  EXPECT_EQ(scalar(sql.get(), "SELECT COUNT(*) FROM results"), 8);
  Store store = Store::open_existing(path, false);
  const std::vector<RunRow> runs = store.runs();
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_FALSE(runs[0].endpoint);
  EXPECT_EQ(runs[1].endpoint, "ipc:///tmp/resumed.sock");
}

// The committed databases are version-1 files: read-only opens leave a copy's bytes alone, and
// a coordinator resuming the copy migrates it with every result kept.
TEST(Store, ACommittedDatabaseReadsUntouchedAndMigrates) {
  TempDir dir;
  const std::string path = dir.file("paper-validation.db");
  std::filesystem::copy_file(
      std::filesystem::path(SWARMGRID_SOURCE_DIR) / "docs/results/paper-validation.db", path);
  int64_t results = 0;
  {
    test::SqlFile sql(path);
    ASSERT_EQ(scalar(sql.get(), "PRAGMA user_version"), 1);
    results = scalar(sql.get(), "SELECT COUNT(*) FROM results");
  }
  ASSERT_GT(results, 0);
  const std::string before = file_bytes(path);
  Spec spec;
  {
    Store store = Store::open_existing(path, false);
    EXPECT_EQ(store.counts().done, results);
    for (const RunRow& run : store.runs()) EXPECT_FALSE(run.endpoint);
    spec = store.spec();
  }
  EXPECT_EQ(file_bytes(path), before);
  Provenance p = test::test_provenance();
  p.endpoint = "tcp://127.0.0.1:5555";
  { Store store = Store::open_for_spec(path, spec, p); }
  test::SqlFile sql(path);
  EXPECT_EQ(scalar(sql.get(), "PRAGMA user_version"), kStoreSchemaVersion);
  EXPECT_EQ(scalar(sql.get(), "SELECT COUNT(*) FROM results"), results);
  EXPECT_EQ(scalar(sql.get(),
                   "SELECT COUNT(*) FROM provenance WHERE endpoint = "
                   "'tcp://127.0.0.1:5555'"),
            1);
}

}  // namespace
}  // namespace swarmgrid
