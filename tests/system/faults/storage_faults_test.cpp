// Storage faults: the results file is read-only, a directory, another program's file,
// from a future schema, truncated, corrupted, or its disk fills up mid-search. Each case runs
// the real `swarmgrid` binary: it must answer with one sentence on stderr and a non-zero exit,
// never lose what was stored (PRAGMA integrity_check = ok, every finished result still there)
// and, once space is freed, resume to the end.

#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "process.h"
#include "spawn.h"
#include "sql.h"

namespace swarmgrid::test {
namespace {

// 5 × 5 cells × 8 seeds of a tiny world, with a time series every 0.1 s (201 rows a job) so
// that the file grows quickly: about 4 MB when finished.
const char* const kBigSpec = R"({"name": "fill-the-disk",
  "scenario": {"groups": 3, "robots_per_group": 4, "arena": 100.0, "duration": 20.0},
  "axes": [{"field": "controller.vl2", "from": -1.0, "to": 1.0, "step": 0.5},
           {"field": "controller.vr2", "from": -1.0, "to": 1.0, "step": 0.5}],
  "seeds": 8, "series_every": 0.1})";

std::string small_spec(int seeds) {
  return R"({"name": "stored",
  "scenario": {"groups": 3, "robots_per_group": 4, "arena": 100.0, "duration": 20.0},
  "axes": [{"field": "controller.vl2", "values": [-0.7, 0.5]},
           {"field": "controller.vr2", "values": [-1.0, 0.5]}],
  "seeds": )" +
         std::to_string(seeds) + "}";
}

// The `swarmgrid: ...` lines of an output.
std::vector<std::string> error_lines(const std::string& output) {
  std::vector<std::string> out;
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("swarmgrid: ", 0) == 0) out.push_back(line);
  }
  return out;
}

// A refusal: non-zero exit, exactly one `swarmgrid:` sentence naming `needle`, nothing that
// looks like a crash. Prints the sentence for the record.
void expect_one_sentence(const Outcome& o, const std::string& needle, const std::string& what) {
  EXPECT_NE(o.code, 0) << what << ": " << o.output;
  EXPECT_LT(o.code, 128) << what << " died of a signal: " << o.output;
  const auto lines = error_lines(o.output);
  ASSERT_EQ(lines.size(), 1u) << what << ": " << o.output;
  EXPECT_NE(lines[0].find(needle), std::string::npos) << what << ": " << lines[0];
  EXPECT_EQ(lines[0].back(), '.') << what << ": one sentence: " << lines[0];
  for (const char* crash : {"internal error", "terminate", "what()", "Aborted", "Sanitizer"}) {
    EXPECT_EQ(o.output.find(crash), std::string::npos) << what << ": " << o.output;
  }
  std::cout << "  " << what << ": exit " << o.code << ": " << lines[0] << std::endl;
}

std::string integrity(const std::filesystem::path& db) {
  SqlFile s(db);
  const auto r = s.rows("PRAGMA integrity_check");
  return r.empty() ? "no answer" : r[0][0];
}

// job key -> every stored metric of its result, as SQL text (exact for doubles via printf %!).
std::map<std::string, std::string> results_of(const std::filesystem::path& db) {
  SqlFile s(db);
  std::map<std::string, std::string> out;
  for (const auto& row :
       s.rows("SELECT j.key, printf('%!.17g %!.17g %!.17g %!.17g %s %d', r.cost, r.d, r.u, "
              "r.pc, r.groups_json, r.steps) FROM results r JOIN jobs j ON j.id = r.job_id")) {
    out[row[0]] = row[1];
  }
  return out;
}

// Every result of `before` is in `after`, unchanged.
void expect_kept(const std::map<std::string, std::string>& before,
                 const std::map<std::string, std::string>& after, const std::string& what) {
  int missing = 0;
  for (const auto& [key, metrics] : before) {
    auto it = after.find(key);
    if (it == after.end() || it->second != metrics) ++missing;
  }
  EXPECT_EQ(missing, 0) << what << ": finished results lost or changed";
}

class StorageFaults : public ::testing::Test {
 protected:
  // A finished search of the small spec (8 jobs) in `db`.
  void finished_search(const std::filesystem::path& db) {
    write_file(dir / "stored.json", small_spec(2));
    const Outcome o = run_limited(run_args(dir / "stored.json", db), dir / "setup.log");
    ASSERT_EQ(o.code, 0) << o.output;
  }
  std::vector<std::string> run_args(const std::filesystem::path& spec,
                                    const std::filesystem::path& db) {
    return {"run",       "--spec", spec.string(), "--db", db.string(),
            "--threads", "2",      "--progress",  "none"};
  }
  // `run` (the writer), `status` and `query` (readers) on a bad file: each one sentence.
  void expect_refused_everywhere(const std::filesystem::path& db, const std::string& needle,
                                 const std::string& what) {
    write_file(dir / "more.json", small_spec(3));
    expect_one_sentence(run_limited(run_args(dir / "more.json", db), dir / "o.log"), needle,
                        what + ", run");
    expect_one_sentence(run_limited({"status", "--db", db.string()}, dir / "o.log"), needle,
                        what + ", status");
    expect_one_sentence(run_limited({"query", "cells", "--db", db.string()}, dir / "o.log"), needle,
                        what + ", query cells");
  }

  TempDir dir;
};

TEST_F(StorageFaults, ReadOnlyDatabaseIsRefusedAndKept) {
  // Root ignores file modes: the refused commands run as nobody then, and nobody must reach the
  // binary and every file they name. A clone in root's home or in a `mktemp -d` folder puts the
  // build tree (and maybe TMPDIR) under a directory only root may enter, so this test starts
  // from that case on purpose: its binary sits under a 0700 directory, and what nobody runs and
  // reads is copied into a SharedDir.
  const bool root = ::geteuid() == 0;
  const auto private_build = dir / "private" / "build";
  std::filesystem::create_directories(private_build);
  std::filesystem::permissions(dir / "private", std::filesystem::perms::owner_all);
  const auto private_exe = copy_binary(SWARMGRID_EXE, private_build);
  SharedDir shared;
  Limits nobody;
  nobody.as_nobody = true;
  nobody.cwd = shared.path();
  if (root) {
    nobody.exe = private_exe;
    EXPECT_EQ(run_limited({"--version"}, dir / "o.log", nobody).code, 127)
        << "nobody cannot start a binary under a 0700 directory: the case this test guards";
  }
  nobody.exe = copy_binary(private_exe, shared.path());
  ASSERT_EQ(run_limited({"--version"}, dir / "o.log", nobody).code, 0)
      << "nobody starts the copy: " << read_file(dir / "o.log");

  const auto db = shared / "search.db";
  write_file(shared / "stored.json", small_spec(2));
  ASSERT_EQ(run_limited(run_args(shared / "stored.json", db), dir / "setup.log").code, 0)
      << read_file(dir / "setup.log");
  const auto before = results_of(db);
  ASSERT_EQ(before.size(), 8u);
  std::filesystem::permissions(db, std::filesystem::perms::owner_read |
                                       std::filesystem::perms::group_read |
                                       std::filesystem::perms::others_read);
  std::cout << "  (running as " << (root ? "nobody: the test runs as root" : "self") << ")"
            << std::endl;
  write_file(shared / "more.json", small_spec(3));
  for (const char* file : {"stored.json", "more.json"}) {
    std::filesystem::permissions(shared / file, std::filesystem::perms::others_read,
                                 std::filesystem::perm_options::add);  // whatever the umask
  }
  const std::string bytes = read_file(db);
  expect_one_sentence(run_limited(run_args(shared / "more.json", db), dir / "o.log", nobody),
                      db.filename().string(), "read-only file, run extending the search");
  expect_one_sentence(run_limited(run_args(shared / "stored.json", db), dir / "o.log", nobody),
                      db.filename().string(), "read-only file, run resuming the search");
  expect_one_sentence(run_limited({"retry", "--db", db.string()}, dir / "o.log", nobody),
                      db.filename().string(), "read-only file, retry");
  // Readers may still read it.
  const Outcome status = run_limited({"status", "--db", db.string()}, dir / "o.log", nobody);
  std::cout << "  read-only file, status: exit " << status.code << std::endl;
  EXPECT_EQ(status.code, 0) << status.output;
  EXPECT_EQ(read_file(db), bytes) << "the read-only file was not modified";
  EXPECT_EQ(integrity(db), "ok");
  expect_kept(before, results_of(db), "read-only");
}

TEST_F(StorageFaults, DirectoryIsRefused) {
  const auto db = dir / "a-directory";
  std::filesystem::create_directory(db);
  expect_refused_everywhere(db, "is a directory", "directory");
  EXPECT_TRUE(std::filesystem::is_empty(db)) << "nothing was created inside the directory";
}

TEST_F(StorageFaults, ForeignSqliteFileIsRefusedUntouched) {
  const auto db = dir / "customers.db";
  {
    SqlFile s(db, true);
    s.exec("CREATE TABLE customers (id INTEGER PRIMARY KEY, name TEXT)");
    s.exec("INSERT INTO customers (name) VALUES ('Ada'), ('Grace')");
  }
  const std::string bytes = read_file(db);
  expect_refused_everywhere(db, "customers.db", "SQLite file of another program");
  EXPECT_EQ(read_file(db), bytes) << "another program's file is never modified";
  EXPECT_FALSE(std::filesystem::exists(dir / "customers.db-wal"));
}

TEST_F(StorageFaults, NonSqliteFileIsRefusedUntouched) {
  const auto db = dir / "notes.db";
  std::string text;
  for (int i = 0; i < 200; ++i) text += "These are somebody's notes, not a database.\n";
  write_file(db, text);
  expect_refused_everywhere(db, "notes.db", "non-SQLite file");
  EXPECT_EQ(read_file(db), text) << "the file is never modified";
}

TEST_F(StorageFaults, FutureSchemaVersionIsRefusedUntouched) {
  const auto db = dir / "future.db";
  finished_search(db);
  const auto before = results_of(db);
  {
    SqlFile s(db, true);
    s.exec("PRAGMA user_version = 3");
  }
  const std::string bytes = read_file(db);
  expect_refused_everywhere(db, "newer swarmgrid", "future schema version");
  EXPECT_EQ(read_file(db), bytes) << "the file is never modified";
  EXPECT_EQ(integrity(db), "ok");
  expect_kept(before, results_of(db), "future schema");
}

TEST_F(StorageFaults, TruncatedFileIsRefusedUntouched) {
  const auto db = dir / "truncated.db";
  finished_search(db);
  std::string bytes = read_file(db);
  ASSERT_GT(bytes.size(), 8192u);
  bytes.resize(bytes.size() / 2);
  write_file(db, bytes);
  expect_refused_everywhere(db, "truncated.db", "truncated file");
  EXPECT_EQ(read_file(db), bytes) << "the file is never modified";
}

TEST_F(StorageFaults, CorruptedFileIsRefusedUntouched) {
  const auto db = dir / "corrupted.db";
  finished_search(db);
  std::string bytes = read_file(db);
  // Every page but the first (the header and schema) gets garbage over its b-tree header.
  const size_t page = 4096;
  ASSERT_EQ(bytes.size() % page, 0u);
  for (size_t at = page; at < bytes.size(); at += page) {
    for (size_t i = 0; i < 64; ++i) bytes[at + i] = static_cast<char>(0xA5 ^ i);
  }
  write_file(db, bytes);
  expect_refused_everywhere(db, "corrupted.db", "corrupted file");
  EXPECT_EQ(read_file(db), bytes) << "the file is never modified";
}

// A small tmpfs mounted on `dir` when the test may mount (root in a privileged container);
// unmounted at destruction.
class Tmpfs {
 public:
  Tmpfs(const std::filesystem::path& dir, size_t bytes) : dir_(dir) {
    std::filesystem::create_directory(dir);
    const std::string options = "size=" + std::to_string(bytes);
    // SWARMGRID_FAULTS_NO_MOUNT=1 tries the RLIMIT_FSIZE fallback on a machine that can mount.
    mounted_ = std::getenv("SWARMGRID_FAULTS_NO_MOUNT") == nullptr &&
               ::mount("tmpfs", dir.c_str(), "tmpfs", 0, options.c_str()) == 0;
  }
  ~Tmpfs() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  Tmpfs(const Tmpfs&) = delete;
  Tmpfs& operator=(const Tmpfs&) = delete;
  bool mounted() const { return mounted_; }
  bool grow(size_t bytes) {
    const std::string options = "size=" + std::to_string(bytes);
    return ::mount("tmpfs", dir_.c_str(), "tmpfs", MS_REMOUNT, options.c_str()) == 0;
  }

 private:
  std::filesystem::path dir_;
  bool mounted_ = false;
};

TEST_F(StorageFaults, FullDiskMidSearchKeepsResultsAndResumeFinishes) {
  write_file(dir / "big.json", kBigSpec);
  Tmpfs disk(dir / "disk", 1 << 20);
  const auto db = dir / "disk" / "search.db";
  Limits limits;
  if (disk.mounted()) {
    std::cout << "  disk full: a 1 MiB tmpfs mounted on " << (dir / "disk") << std::endl;
  } else {
    limits.file_size = 1 << 20;
    std::cout << "  disk full: mounting a tmpfs is not permitted here; RLIMIT_FSIZE = 1 MiB "
                 "instead (writes past it fail with EFBIG)"
              << std::endl;
  }
  const Outcome full = run_limited(run_args(dir / "big.json", db), dir / "full.log", limits);
  // The coordinator's writer says why it stopped, in one sentence among its progress lines.
  EXPECT_NE(full.code, 0) << full.output;
  EXPECT_LT(full.code, 128) << full.output;
  std::vector<std::string> why;
  std::istringstream lines(full.output);
  for (std::string line; std::getline(lines, line);) {
    if (line.find("failed") != std::string::npos && line.find("0 failed") == std::string::npos)
      why.push_back(line);
  }
  ASSERT_EQ(why.size(), 1u) << full.output;
  EXPECT_TRUE(why[0].find("disk is full") != std::string::npos ||
              why[0].find("I/O error") != std::string::npos)
      << why[0];
  EXPECT_EQ(full.output.find("internal error"), std::string::npos) << full.output;
  std::cout << "  disk full mid-search: exit " << full.code << ": " << why[0] << std::endl;
  ASSERT_TRUE(std::filesystem::exists(db));
  EXPECT_EQ(integrity(db), "ok");
  const auto before = results_of(db);
  std::cout << "  " << before.size() << " of 200 results were stored before the disk filled up"
            << std::endl;
  EXPECT_GT(before.size(), 0u) << "the disk should fill up mid-search, not at creation";
  EXPECT_LT(before.size(), 200u) << "the disk should fill up mid-search";
  // The closing summary counts what was stored, not what was accepted before the disk filled.
  const std::string summary = "search fill-the-disk stopped: ";
  const auto at = full.output.find(summary);
  ASSERT_NE(at, std::string::npos) << full.output;
  EXPECT_EQ(full.output.substr(at + summary.size(), 40)
                .rfind(std::to_string(before.size()) + "/200 done", 0),
            0u)
      << full.output;

  // Space freed: resume finishes and keeps what was there.
  if (disk.mounted()) {
    ASSERT_TRUE(disk.grow(64 << 20));
  }
  const Outcome resumed = run_limited(run_args(dir / "big.json", db), dir / "resume.log");
  EXPECT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_EQ(integrity(db), "ok");
  const auto after = results_of(db);
  EXPECT_EQ(after.size(), 200u);
  expect_kept(before, after, "disk full");
  SqlFile s(db);
  EXPECT_EQ(s.rows("SELECT count(*) FROM jobs WHERE state = 'done'")[0][0], "200");
  EXPECT_EQ(s.rows("SELECT count(*) FROM series")[0][0], std::to_string(200 * 201));
  EXPECT_EQ(s.rows("SELECT count(DISTINCT job_id) FROM series")[0][0], "200");
}

// A WAL database in a folder this user cannot write is still read (status), and a writer is
// told why it cannot write; a -shm left unwritable names itself and the fix. Nothing changes.
TEST_F(StorageFaults, ReadOnlyFolderAndSideFilesAreNamed) {
  // What nobody reads and writes lives in a SharedDir: `dir` may be under a private TMPDIR.
  SharedDir shared;
  const auto folder = shared / "ro";
  std::filesystem::create_directory(folder);
  const auto db = folder / "search.db";
  finished_search(db);
  std::filesystem::copy_file(dir / "stored.json", shared / "stored.json");
  std::filesystem::permissions(shared / "stored.json", std::filesystem::perms::others_read,
                               std::filesystem::perm_options::add);  // whatever the umask
  ASSERT_FALSE(std::filesystem::exists(db.string() + "-shm"));
  const std::string bytes = read_file(db);
  Limits nobody;
  nobody.as_nobody = true;
  std::filesystem::permissions(db, std::filesystem::perms::all);
  using std::filesystem::perms;
  std::filesystem::permissions(folder, perms::owner_all | perms::group_read | perms::group_exec |
                                           perms::others_read | perms::others_exec);
  const Outcome status = run_limited({"status", "--db", db.string()}, dir / "o.log", nobody);
  EXPECT_EQ(status.code, 0) << status.output;
  EXPECT_NE(status.output.find("8 done"), std::string::npos) << status.output;
  expect_one_sentence(run_limited(run_args(shared / "stored.json", db), dir / "o.log", nobody),
                      "is not writable by this user", "read-only folder, run");
  std::filesystem::permissions(folder, perms::all);
  write_file(db.string() + "-shm", "");
  std::filesystem::permissions(db.string() + "-shm",
                               perms::owner_read | perms::group_read | perms::others_read);
  const Outcome shm = run_limited(run_args(shared / "stored.json", db), dir / "o.log", nobody);
  expect_one_sentence(shm, db.string() + "-shm is not writable by this user",
                      "read-only -shm, run");
  EXPECT_NE(shm.output.find("remove it (SQLite rebuilds it)"), std::string::npos) << shm.output;
  EXPECT_EQ(read_file(db), bytes) << "the database was not modified";
}

// A run as nobody gets a binary it can start whatever folder the build tree is in, and a path
// it cannot reach is named as the test's mistake (exit 124), not left to fail as the product's.
TEST_F(StorageFaults, RunsAsNobodyGetABinaryAndAreToldWhatTheyCannotReach) {
  if (::geteuid() != 0) GTEST_SKIP() << "only root can run a command as nobody";
  Limits nobody;
  nobody.as_nobody = true;
  const Outcome version = run_limited({"--version"}, dir / "o.log", nobody);
  EXPECT_EQ(version.code, 0) << version.output;
  const auto private_folder = dir / "private";
  std::filesystem::create_directories(private_folder);
  std::filesystem::permissions(private_folder, std::filesystem::perms::owner_all);
  finished_search(private_folder / "search.db");
  const Outcome status = run_limited({"status", "--db", (private_folder / "search.db").string()},
                                     dir / "o.log", nobody);
  EXPECT_EQ(status.code, 124) << status.output;
  EXPECT_NE(status.output.find("nobody cannot reach " + private_folder.string() + "/search.db"),
            std::string::npos)
      << status.output;
  nobody.cwd = private_folder;
  const Outcome in_private = run_limited({"--version"}, dir / "o.log", nobody);
  EXPECT_EQ(in_private.code, 124) << in_private.output;
}

}  // namespace
}  // namespace swarmgrid::test
