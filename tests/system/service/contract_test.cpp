// What docs/service.md promises about endpoints, keys, patience and leaving, as a user runs it:
// real `swarmgrid coordinator` and `worker` processes. Each refusal is one sentence and exit 2,
// before anything is bound or written.

#include <gtest/gtest.h>
#include <signal.h>

#include <regex>
#include <string>
#include <vector>

#include "process.h"
#include "sql.h"

namespace swarmgrid::test {
namespace {

std::vector<std::string> coordinator_args(const std::filesystem::path& db,
                                          const std::string& endpoint) {
  return {"coordinator", "--preset",   "test-tiny", "--db",           db.string(), "--bind",
          endpoint,      "--progress", "lines",     "--heartbeat-ms", "200"};
}

std::vector<std::string> worker_args(const std::string& endpoint, const std::string& name,
                                     std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"worker", "--connect",
                                   endpoint, "--threads",
                                   "2",      "--name",
                                   name,     "--heartbeat-ms",
                                   "200",    "--backoff-initial-ms",
                                   "200",    "--patience",
                                   "30s"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// Jobs WHERE `condition`, 0 while the coordinator has not yet created the file's tables.
int64_t jobs_where(const std::filesystem::path& db, const std::string& condition) {
  if (!std::filesystem::exists(db)) return 0;
  SqlFile d(db);
  if (d.scalar("SELECT count(*) FROM sqlite_master WHERE name = 'jobs'") != 1) return 0;
  return d.scalar("SELECT count(*) FROM jobs WHERE " + condition);
}

int64_t jobs_in_state(const std::filesystem::path& db, const std::string& state) {
  return jobs_where(db, "state = '" + state + "'");
}

// One sentence on stderr, exit 2, and nothing created.
void expect_refusal(const std::vector<std::string>& args, const TempDir& dir,
                    const std::string& sentence) {
  const Captured c = run_captured(args, dir.path(), 30s);
  EXPECT_EQ(c.exit_code, 2) << c.err;
  EXPECT_EQ(c.err, "swarmgrid: " + sentence + "\n");
  EXPECT_EQ(c.out, "");
}

// A search served on `bind` and run by a worker connecting to `connect` finishes.
void expect_search_over(const std::string& bind, const std::string& connect) {
  TempDir dir;
  const auto db = dir / "search.db";
  Process coordinator(coordinator_args(db, bind), dir / "coordinator.log");
  Process worker(worker_args(connect, "w"), dir / "worker.log");
  EXPECT_EQ(worker.wait(), 0) << worker.log();
  EXPECT_EQ(coordinator.wait(), 0) << coordinator.log();
  SqlFile d(db);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM results"), d.scalar("SELECT count(*) FROM jobs"));
}

TEST(Contract, LocalhostAndIpv6LoopbackEndpointsServeASearch) {
  const std::string port = std::to_string(free_tcp_port());
  {
    SCOPED_TRACE("localhost");
    expect_search_over("tcp://localhost:" + port, "tcp://localhost:" + port);
  }
  {
    SCOPED_TRACE("[::1]");
    const std::string port6 = std::to_string(free_tcp_port());
    expect_search_over("tcp://[::1]:" + port6, "tcp://[::1]:" + port6);
  }
}

TEST(Contract, AnyPortBindLogsThePortItGotAndStatusShowsIt) {
  TempDir dir;
  const auto db = dir / "search.db";
  Process coordinator(coordinator_args(db, "tcp://127.0.0.1:*"), dir / "coordinator.log");
  static const std::regex listening("listening on tcp://127\\.0\\.0\\.1:([0-9]+)\n");
  std::smatch m;
  std::string log;
  ASSERT_TRUE(eventually([&] {
    log = coordinator.log();
    return std::regex_search(log, m, listening);
  })) << coordinator.log();
  const int port = std::stoi(m[1]);
  EXPECT_GT(port, 0);
  EXPECT_LE(port, 65535);
  const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(port);
  // `status` shows where the live coordinator listens: the real port, not the `*` asked for.
  const Captured live = run_captured({"status", "--db", db.string()}, dir.path(), 30s);
  ASSERT_EQ(live.exit_code, 0) << live.err;
  EXPECT_NE(live.out.find("coordinator: running on "), std::string::npos) << live.out;
  EXPECT_NE(live.out.find(", listening on " + endpoint + "\n"), std::string::npos) << live.out;
  Process worker(worker_args(endpoint, "w"), dir / "worker.log");
  EXPECT_EQ(worker.wait(), 0) << worker.log();
  EXPECT_EQ(coordinator.wait(), 0) << coordinator.log();
  // Once it has stopped, the endpoint is the last run's, and said to be so.
  const Captured ended = run_captured({"status", "--db", db.string()}, dir.path(), 30s);
  ASSERT_EQ(ended.exit_code, 0) << ended.err;
  EXPECT_NE(ended.out.find("coordinator: not running; the last run on "), std::string::npos)
      << ended.out;
  EXPECT_NE(ended.out.find(" and listened on " + endpoint + "\n"), std::string::npos) << ended.out;
  EXPECT_EQ(ended.out.find("listening on"), std::string::npos) << ended.out;
}

TEST(Contract, InprocEndpointsAreRefusedOutsideRun) {
  TempDir dir;
  expect_refusal(coordinator_args(dir / "x.db", "inproc://search"), dir,
                 "a coordinator cannot serve inproc://search: inproc:// reaches only threads of "
                 "the same process (`swarmgrid run` uses it); bind ipc://PATH or tcp://HOST:PORT.");
  expect_refusal(worker_args("inproc://search", "w"), dir,
                 "a worker cannot connect to inproc://search: inproc:// reaches only threads of "
                 "the same process; connect to the coordinator's ipc://PATH or tcp://HOST:PORT.");
  EXPECT_FALSE(std::filesystem::exists(dir / "x.db"));
}

TEST(Contract, KeyFilesOfTheWrongHalfAreRefusedAtStart) {
  TempDir dir;
  ASSERT_EQ(run_swarmgrid({"keygen", "--out", dir.file("server"), "--name", "coordinator"},
                          dir / "keygen1.log"),
            0);
  ASSERT_EQ(run_swarmgrid({"keygen", "--out", dir.file("workers"), "--name", "node1"},
                          dir / "keygen2.log"),
            0);
  const std::string server_public = dir.file("server/coordinator.key");
  const std::string server_secret = dir.file("server/coordinator.key_secret");
  const std::string node_public = dir.file("workers/node1.key");
  const std::string node_secret = dir.file("workers/node1.key_secret");
  // The public key where the secret one belongs, on either side.
  expect_refusal({"coordinator", "--preset", "test-tiny", "--db", dir.file("x.db"), "--bind",
                  "tcp://127.0.0.1:" + std::to_string(free_tcp_port()), "--curve-secret",
                  server_public, "--allow", dir.file("workers")},
                 dir,
                 "the file " + server_public +
                     " holds a public key, where a secret key is needed: pass this peer's own "
                     "NAME.key_secret.");
  expect_refusal(worker_args("tcp://127.0.0.1:1", "w",
                             {"--curve-secret", node_public, "--coordinator-key", server_public}),
                 dir,
                 "the file " + node_public +
                     " holds a public key, where a secret key is needed: pass this peer's own "
                     "NAME.key_secret.");
  // The secret key where a public one belongs.
  expect_refusal(worker_args("tcp://127.0.0.1:1", "w",
                             {"--curve-secret", node_secret, "--coordinator-key", server_secret}),
                 dir,
                 "the file " + server_secret +
                     " holds a secret key, where a public key is needed: pass the peer's "
                     "NAME.key, and keep the secret one private.");
  expect_refusal({"coordinator", "--preset", "test-tiny", "--db", dir.file("x.db"), "--bind",
                  "tcp://127.0.0.1:" + std::to_string(free_tcp_port()), "--curve-secret",
                  server_secret, "--allow", node_secret},
                 dir,
                 "the allow-list " + node_secret +
                     " holds a secret key; list the workers' public keys (NAME.key).");
  EXPECT_FALSE(std::filesystem::exists(dir / "x.db"));
}

TEST(Contract, WorkerNameAndPatienceMustMeanSomething) {
  TempDir dir;
  expect_refusal(worker_args("tcp://127.0.0.1:1", ""), dir,
                 "--name must not be empty: it is the worker's identity in the results.");
  expect_refusal({"worker", "--connect", "tcp://127.0.0.1:1", "--patience", "0s"}, dir,
                 "--patience must be longer than 0, e.g. 500ms or 30s.");
}

// --name is the worker's identity: a second live worker of the same name is refused (exit 4),
// and the search goes on with the first.
TEST(Contract, ASecondWorkerWithATakenNameIsRefused) {
  TempDir dir;
  const auto db = dir / "search.db";
  const std::string endpoint = "ipc://" + (dir / "c.sock").string();
  Process coordinator(coordinator_args(db, endpoint), dir / "coordinator.log");
  Process first(worker_args(endpoint, "node1", {"--test-job-delay-ms", "300"}), dir / "first.log");
  ASSERT_TRUE(eventually([&] { return jobs_in_state(db, "leased") > 0; })) << coordinator.log();
  Process second(worker_args(endpoint, "node1"), dir / "second.log");
  EXPECT_EQ(second.wait(), 4) << second.log();
  EXPECT_NE(second.log().find("refused this worker: a worker named node1 is already connected "
                              "(from host "),
            std::string::npos)
      << second.log();
  EXPECT_EQ(first.wait(), 0) << first.log();
  EXPECT_EQ(coordinator.wait(), 0) << coordinator.log();
  SqlFile d(db);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM results WHERE worker = 'node1'"),
            d.scalar("SELECT count(*) FROM jobs"));
  EXPECT_EQ(d.scalar("SELECT count(*) FROM workers"), 1);
}

// With the default heartbeat a worker needs 5 s of silence to call a coordinator lost; a shorter
// --patience is still what it waits, not 5 s.
TEST(Contract, PatienceShorterThanTheLivenessPeriodIsHonoured) {
  TempDir dir;
  const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(free_tcp_port());
  Process worker({"worker", "--connect", endpoint, "--threads", "1", "--patience", "1s"},
                 dir / "worker.log");
  EXPECT_EQ(worker.wait(3500ms), 3) << worker.log();
  EXPECT_NE(worker.log().find("giving up: no coordinator at " + endpoint), std::string::npos)
      << worker.log();
}

// A worker told twice to stop hands its running jobs back at once (BYE): they go back to the
// queue without counting as attempts, and another worker runs them. The BYE used to be lost now
// and then (the process exited before libzmq had sent it, and the coordinator saw a worker
// disconnect while running jobs), so the hand-back is repeated a few times.
TEST(Contract, SecondSigtermHandsJobsBackWithoutAnAttempt) {
  TempDir dir;
  const auto db = dir / "search.db";
  const std::string endpoint = "ipc://" + (dir / "c.sock").string();
  Process coordinator(coordinator_args(db, endpoint), dir / "coordinator.log");
  for (int round = 0; round < 20; ++round) {
    const std::string name = "leaver" + std::to_string(round);
    SCOPED_TRACE(name);
    Process leaver(worker_args(endpoint, name, {"--test-job-delay-ms", "30000"}),
                   dir / (name + ".log"));
    ASSERT_TRUE(eventually([&] { return jobs_where(db, "lease_holder = '" + name + "'") == 2; }))
        << coordinator.log();
    leaver.signal(SIGTERM);
    ASSERT_TRUE(eventually([&] {
      return leaver.log().find("finishing 2 job(s)") != std::string::npos;
    })) << leaver.log();
    leaver.signal(SIGTERM);
    EXPECT_EQ(leaver.wait(10s), 0) << leaver.log();
    const std::string left = "worker " + name + " left, handing back 2 job(s)";
    const std::string lost = "worker " + name + " disconnected";
    ASSERT_TRUE(eventually([&] {
      const std::string log = coordinator.log();
      return log.find(left) != std::string::npos || log.find(lost) != std::string::npos;
    })) << coordinator.log();
    ASSERT_NE(coordinator.log().find(left), std::string::npos) << coordinator.log();
  }
  Process rest(worker_args(endpoint, "rest"), dir / "rest.log");
  EXPECT_EQ(rest.wait(), 0) << rest.log();
  EXPECT_EQ(coordinator.wait(), 0) << coordinator.log();
  SqlFile d(db);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM jobs WHERE attempts > 0 OR error IS NOT NULL"), 0);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM results WHERE worker <> 'rest'"), 0);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM results"), d.scalar("SELECT count(*) FROM jobs"));
  EXPECT_EQ(coordinator.log().find("went silent"), std::string::npos) << coordinator.log();
}

}  // namespace
}  // namespace swarmgrid::test
