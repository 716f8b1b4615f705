// CURVE authentication as a user runs it: `swarmgrid keygen`, a
// coordinator with --curve-secret/--allow, and workers with and without the right keys, as real
// processes on loopback TCP. Public binds without keys are refused.

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <string>
#include <vector>

#include "process.h"
#include "proto/curve.h"
#include "proto/endpoint.h"

namespace swarmgrid::test {
namespace {

const std::string kHeartbeatMs = "200";

int64_t results_in(const std::filesystem::path& db) {
  sqlite3* h = nullptr;
  int64_t n = -1;
  if (sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_busy_timeout(h, 5000);
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(h, "SELECT count(*) FROM results", -1, &st, nullptr) == SQLITE_OK &&
        sqlite3_step(st) == SQLITE_ROW) {
      n = sqlite3_column_int64(st, 0);
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(h);
  return n;
}

void keygen(const std::filesystem::path& dir, const std::string& name) {
  ASSERT_EQ(run_swarmgrid({"keygen", "--out", dir.string(), "--name", name},
                          dir.parent_path() / ("keygen-" + name + ".log")),
            0)
      << read_file(dir.parent_path() / ("keygen-" + name + ".log"));
}

std::vector<std::string> curve_coordinator(const std::filesystem::path& db,
                                           const std::string& endpoint,
                                           const std::filesystem::path& keys,
                                           const std::filesystem::path& allow) {
  return {"coordinator",
          "--preset",
          "test-tiny",
          "--db",
          db.string(),
          "--bind",
          endpoint,
          "--progress",
          "lines",
          "--heartbeat-ms",
          kHeartbeatMs,
          "--curve-secret",
          (keys / "coordinator.key_secret").string(),
          "--allow",
          allow.string()};
}

std::vector<std::string> worker(const std::string& endpoint, const std::string& name,
                                const std::string& patience, std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {
      "worker", "--connect",  endpoint,         "--threads",  "1",
      "--name", name,         "--heartbeat-ms", kHeartbeatMs, "--backoff-initial-ms",
      "200",    "--patience", patience};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

std::vector<std::string> worker_keys(const std::filesystem::path& dir, const std::string& name,
                                     const std::filesystem::path& coordinator_keys) {
  return {"--curve-secret", (dir / (name + ".key_secret")).string(), "--coordinator-key",
          (coordinator_keys / "coordinator.key").string()};
}

TEST(Curve, KeygenWritesAZ85PairWithAPrivateSecret) {
  if (!proto::curve_available()) GTEST_SKIP() << "libzmq without CURVE";
  TempDir dir;
  const auto keys = dir / "keys";
  keygen(keys, "node");
  struct stat st {};
  ASSERT_EQ(::stat((keys / "node.key_secret").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  const proto::CurvePair pair = proto::read_curve_secret(keys / "node.key_secret");
  EXPECT_EQ(proto::read_curve_public(keys / "node.key"), pair.public_key);
  EXPECT_TRUE(proto::valid_z85_key(pair.secret_key));
  // A second keygen never overwrites a key.
  EXPECT_EQ(run_swarmgrid({"keygen", "--out", keys.string(), "--name", "node"}, dir / "again.log"),
            2);
  EXPECT_NE(read_file(dir / "again.log").find("already exists"), std::string::npos);
}

TEST(Curve, AllowedWorkerFinishesUnknownAndPlaintextWorkersGetNoJob) {
  if (!proto::curve_available()) GTEST_SKIP() << "libzmq without CURVE";
  TempDir dir;
  const auto server = dir / "server", allowed = dir / "allowed", other = dir / "other";
  keygen(server, "coordinator");
  keygen(allowed, "good");
  keygen(other, "stranger");
  const auto db = dir / "search.db";
  const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(free_tcp_port());
  Process coordinator(curve_coordinator(db, endpoint, server, allowed), dir / "coordinator.log");
  ASSERT_TRUE(eventually([&] { return coordinator.log().find("listening") != std::string::npos; }))
      << coordinator.log();

  // Neither the stranger nor a plaintext worker is ever given a job: each keeps retrying until
  // its patience runs out (exit 3), while the coordinator waits with nothing done.
  Process stranger(worker(endpoint, "stranger", "3s", worker_keys(other, "stranger", server)),
                   dir / "stranger.log");
  Process plain(worker(endpoint, "plain", "3s"), dir / "plain.log");
  EXPECT_EQ(stranger.wait(30s), 3) << stranger.log();
  EXPECT_EQ(plain.wait(30s), 3) << plain.log();
  for (Process* p : {&stranger, &plain}) {
    EXPECT_EQ(p->log().find("registered with the coordinator"), std::string::npos) << p->log();
    EXPECT_NE(p->log().find("giving up: no coordinator"), std::string::npos) << p->log();
  }
  EXPECT_EQ(results_in(db), 0);
  const std::string before = coordinator.log();
  EXPECT_NE(before.find("is not in the allow-list"), std::string::npos) << before;
  EXPECT_EQ(before.find("joined"), std::string::npos) << before;
  const auto stranger_key = proto::read_curve_public(other / "stranger.key");
  EXPECT_NE(before.find(stranger_key), std::string::npos) << "the refused key is logged";
  // Rate-limited: a dozen retried handshakes, not a dozen lines per key.
  EXPECT_LE(count_of(before, "key " + stranger_key), 1) << before;

  // The allowed worker finishes the search.
  Process good(worker(endpoint, "good", "60s", worker_keys(allowed, "good", server)),
               dir / "good.log");
  EXPECT_EQ(good.wait(), 0) << good.log();
  EXPECT_EQ(coordinator.wait(), 0) << coordinator.log();
  EXPECT_GT(results_in(db), 0);
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(h,
                               "SELECT (SELECT count(*) FROM jobs), (SELECT count(DISTINCT job_id) "
                               "FROM results), (SELECT count(*) FROM results WHERE worker <> "
                               "'good')",
                               -1, &st, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int64(st, 0), sqlite3_column_int64(st, 1));
  EXPECT_EQ(sqlite3_column_int64(st, 2), 0) << "only the allowed worker stored results";
  sqlite3_finalize(st);
  sqlite3_close(h);
}

TEST(Curve, PublicBindWithoutKeysIsRefusedUnlessInsecure) {
  TempDir dir;
  const std::string endpoint = "tcp://0.0.0.0:" + std::to_string(free_tcp_port());
  const auto log = dir / "refused.log";
  EXPECT_EQ(run_swarmgrid({"coordinator", "--preset", "test-tiny", "--db", (dir / "x.db").string(),
                           "--bind", endpoint},
                          log),
            2);
  const std::string text = read_file(log);
  EXPECT_NE(text.find("refusing to listen on " + endpoint + " without encryption"),
            std::string::npos)
      << text;
  for (const char* hint : {"swarmgrid keygen", "--curve-secret", "--allow", "--insecure"}) {
    EXPECT_NE(text.find(hint), std::string::npos) << hint << " in: " << text;
  }
  EXPECT_EQ(count_of(text, "\n"), 1) << "one sentence: " << text;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.db")) << "nothing was created";

  // --insecure accepts the risk: it binds (then is stopped at once).
  Process insecure({"coordinator", "--preset", "test-tiny", "--db", (dir / "y.db").string(),
                    "--bind", endpoint, "--insecure", "--progress", "none"},
                   dir / "insecure.log");
  EXPECT_TRUE(eventually([&] {
    return insecure.log().find("listening on " + endpoint) != std::string::npos;
  })) << insecure.log();
  insecure.signal(SIGTERM);
  EXPECT_EQ(insecure.wait(), 130) << insecure.log();
}

TEST(Curve, LocalEndpointsAreTheOnlyPlaintextOnes) {
  for (const char* ok : {"tcp://127.0.0.1:5555", "tcp://127.1.2.3:9", "tcp://localhost:1",
                         "tcp://[::1]:5555", "ipc:///tmp/x.sock", "inproc://run"}) {
    EXPECT_TRUE(proto::local_endpoint(ok)) << ok;
  }
  for (const char* bad :
       {"tcp://0.0.0.0:5555", "tcp://*:5555", "tcp://10.0.0.1:1", "tcp://eth0:5555",
        "tcp://127.0.0.1.evil.com:1", "tcp://[::]:1", "nonsense://here"}) {
    EXPECT_FALSE(proto::local_endpoint(bad)) << bad;
  }
}

TEST(Endpoints, MalformedOnesAreRefusedWithTheirReason) {
  using proto::EndpointUse;
  for (const char* ok : {"tcp://127.0.0.1:5555", "tcp://*:5555", "tcp://*:*", "tcp://[::1]:1",
                         "tcp://eth0:65535", "ipc:///tmp/x.sock", "inproc://run"}) {
    EXPECT_EQ(proto::endpoint_problem(ok, EndpointUse::bind), "") << ok;
  }
  for (const char* ok : {"tcp://127.0.0.1:5555", "tcp://node-7.cluster:5555", "tcp://[fe80::1]:9",
                         "ipc:///tmp/x.sock"}) {
    EXPECT_EQ(proto::endpoint_problem(ok, EndpointUse::connect), "") << ok;
  }
  const auto bind = [](const char* e) { return proto::endpoint_problem(e, EndpointUse::bind); };
  const auto connect = [](const char* e) {
    return proto::endpoint_problem(e, EndpointUse::connect);
  };
  EXPECT_EQ(bind("tcp://127.0.0.1:99999"),
            "the endpoint tcp://127.0.0.1:99999 has port 99999, which is not a TCP port (1 to "
            "65535, or * for any free port).");
  EXPECT_EQ(connect("tcp://127.0.0.1:0"),
            "the endpoint tcp://127.0.0.1:0 has port 0, which is not a TCP port (1 to 65535).");
  EXPECT_EQ(connect("nonsense"),
            "\"nonsense\" is not an endpoint: use tcp://HOST:PORT or ipc://PATH.");
  EXPECT_EQ(bind("nonsense://here"),
            "\"nonsense://here\" is not an endpoint: use tcp://HOST:PORT or ipc://PATH.");
  EXPECT_EQ(connect("tcp://127.0.0.1"),
            "the endpoint tcp://127.0.0.1 needs a host and a port: tcp://HOST:PORT.");
  EXPECT_EQ(bind("tcp://:5555"),
            "the endpoint tcp://:5555 needs a host and a port: tcp://HOST:PORT.");
  EXPECT_EQ(connect("tcp://*:5555"),
            "a worker cannot connect to tcp://*:5555: * is for binding; name the coordinator's "
            "host.");
  EXPECT_EQ(connect("tcp://10.0.0.1:*"),
            "a worker cannot connect to tcp://10.0.0.1:*: * is for binding; give the "
            "coordinator's port.");
  EXPECT_EQ(bind("tcp://[::1:5555"),
            "the endpoint tcp://[::1:5555 has an unclosed [ in its IPv6 address.");
  EXPECT_EQ(bind("tcp://1.2.3.4:55a"),
            "the endpoint tcp://1.2.3.4:55a has port 55a, which is not a TCP port (1 to 65535, or "
            "* for any free port).");
  EXPECT_EQ(bind("ipc://"), "the endpoint ipc:// names no path.");
  EXPECT_EQ(connect("tcp://a b:1"), "the endpoint \"tcp://a b:1\" contains white space.");
}

}  // namespace
}  // namespace swarmgrid::test
