// The grid-search service as a user runs it: real `swarmgrid` processes (coordinator, workers,
// run) on loopback TCP or ipc:// sockets in a temp dir, with workers and coordinators killed,
// stopped and refused on purpose. Tiny presets keep each test to seconds.

#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>

#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "process.h"
#include "search/spec.h"
#include "sql.h"
#include "store/store.h"

namespace swarmgrid::test {
namespace {

// Heartbeat of the test coordinators: a worker is dead after 5 of them (1 s).
const std::string kHeartbeatMs = "200";

// Reads a committed count while a coordinator writes (0 before the file has its tables).
int64_t count_in(const std::filesystem::path& db, const std::string& table,
                 const std::string& where = "1") {
  if (!std::filesystem::exists(db)) return 0;
  SqlFile d(db);
  const auto r = d.rows("SELECT count(*) FROM sqlite_master WHERE name = '" + table + "'");
  if (r.empty() || r[0][0] != "1") return 0;
  return d.scalar("SELECT count(*) FROM " + table + " WHERE " + where);
}

int64_t results_in(const std::filesystem::path& db) {
  return count_in(db, "results");
}

// Every job of the store has exactly one result.
void expect_exactly_once(const std::filesystem::path& db) {
  SqlFile d(db);
  const int64_t jobs = d.scalar("SELECT count(*) FROM jobs");
  EXPECT_GT(jobs, 0);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM results"), jobs);
  EXPECT_EQ(d.scalar("SELECT count(DISTINCT job_id) FROM results"), jobs);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM jobs WHERE state = 'done'"), jobs);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM jobs j LEFT JOIN results r ON r.job_id = j.id "
                     "WHERE r.id IS NULL"),
            0);
}

// "job seed" lines a worker's --test-job-log holds, as job id -> times run.
std::map<int64_t, int> executions(const std::filesystem::path& job_log) {
  std::map<int64_t, int> out;
  std::istringstream in(read_file(job_log));
  int64_t job = 0;
  uint64_t seed = 0;
  while (in >> job >> seed) ++out[job];
  return out;
}

int total(const std::map<int64_t, int>& runs) {
  int n = 0;
  for (const auto& [job, times] : runs) n += times;
  return n;
}

// The last "this run dispatched N job(s)" of a coordinator log.
int64_t dispatched(const std::string& log) {
  static const std::regex pattern("this run dispatched ([0-9]+) job");
  int64_t n = -1;
  for (auto it = std::sregex_iterator(log.begin(), log.end(), pattern);
       it != std::sregex_iterator(); ++it) {
    n = std::stoll((*it)[1]);
  }
  return n;
}

int64_t dropped(const std::string& log) {
  static const std::regex pattern("dropped ([0-9]+) late or duplicate result");
  std::smatch m;
  return std::regex_search(log, m, pattern) ? std::stoll(m[1]) : -1;
}

std::vector<std::string> coordinator_args(const std::string& preset_or_spec, const std::string& db,
                                          const std::string& endpoint) {
  std::vector<std::string> args = {"coordinator", "--db",           db,
                                   "--bind",      endpoint,         "--progress",
                                   "lines",       "--heartbeat-ms", kHeartbeatMs};
  if (std::filesystem::exists(preset_or_spec)) {
    args.insert(args.end(), {"--spec", preset_or_spec});
  } else {
    args.insert(args.end(), {"--preset", preset_or_spec});
  }
  return args;
}

std::vector<std::string> worker_args(const std::string& endpoint, const std::string& name,
                                     int threads, std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"worker",
                                   "--connect",
                                   endpoint,
                                   "--threads",
                                   std::to_string(threads),
                                   "--name",
                                   name,
                                   "--heartbeat-ms",
                                   kHeartbeatMs,
                                   "--backoff-initial-ms",
                                   "200",
                                   "--patience",
                                   "60s"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

std::string ipc(const TempDir& dir) {
  return "ipc://" + (dir / "coordinator.sock").string();
}

// --- exactly once ------------------------------------------------------------------------------

TEST(Service, ThreeWorkersGiveExactlyOneResultPerJobEqualToSimulate) {
  TempDir dir;
  const auto db = dir / "search.db";
  const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(free_tcp_port());
  Process coordinator(coordinator_args("test-small", db, endpoint), dir / "coordinator.log");
  std::vector<Process> workers;
  for (int i = 0; i < 3; ++i) {
    workers.emplace_back(worker_args(endpoint, std::string("w").append(std::to_string(i)), 1,
                                     {"--test-job-delay-ms", "10"}),
                         dir / ("worker" + std::to_string(i) + ".log"));
  }
  EXPECT_EQ(coordinator.wait(), 0) << coordinator.log();
  for (Process& w : workers) EXPECT_EQ(w.wait(), 0) << w.log();
  expect_exactly_once(db);
  {
    SqlFile d(db);
    EXPECT_GE(d.scalar("SELECT count(DISTINCT worker) FROM results"), 2)
        << "the jobs should have been shared between the workers";
  }

  // Every stored result equals `swarmgrid simulate` for its job, bit for bit.
  const Store store = Store::open_existing(db, false);
  SqlFile d(db);
  const auto rows = d.rows("SELECT job_id FROM results ORDER BY job_id");
  ASSERT_EQ(rows.size(), store.jobs().size());
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(d.get(),
                               "SELECT cost, d, u, pc, groups_json, steps, seed, sim_version "
                               "FROM results WHERE job_id = ?",
                               -1, &st, nullptr),
            SQLITE_OK);
  for (const Job& job : store.jobs()) {
    const auto scenario_file = dir / "scenario.json";
    write_file(scenario_file, job_scenario_json(store.spec(), job.values).dump());
    const auto out = dir / "simulate.json";
    std::filesystem::remove(out);
    ASSERT_EQ(run_swarmgrid({"simulate", "--scenario", scenario_file.string(), "--seed",
                             std::to_string(job.seed)},
                            out),
              0)
        << read_file(out);
    const auto expected = nlohmann::json::parse(read_file(out));
    sqlite3_reset(st);
    sqlite3_bind_int64(st, 1, job.index);
    ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
    EXPECT_EQ(sqlite3_column_double(st, 0), expected["cost"].get<double>()) << job.index;
    EXPECT_EQ(sqlite3_column_double(st, 1), expected["d"].get<double>()) << job.index;
    EXPECT_EQ(sqlite3_column_double(st, 2), expected["u"].get<double>()) << job.index;
    EXPECT_EQ(sqlite3_column_double(st, 3), expected["pc"].get<double>()) << job.index;
    const auto groups =
        nlohmann::json::parse(reinterpret_cast<const char*>(sqlite3_column_text(st, 4)));
    EXPECT_EQ(groups["d"].get<std::vector<double>>(),
              expected["d_groups"].get<std::vector<double>>());
    EXPECT_EQ(groups["u"].get<std::vector<double>>(),
              expected["u_groups"].get<std::vector<double>>());
    EXPECT_EQ(groups["pc"].get<std::vector<double>>(),
              expected["pc_groups"].get<std::vector<double>>());
    EXPECT_EQ(sqlite3_column_int64(st, 5), expected["steps"].get<int64_t>());
    EXPECT_EQ(static_cast<uint64_t>(sqlite3_column_int64(st, 6)), expected["seed"].get<uint64_t>());
    EXPECT_EQ(sqlite3_column_int64(st, 7), expected["sim_version"].get<int64_t>());
  }
  sqlite3_finalize(st);
}

// --- faults ------------------------------------------------------------------------------------

TEST(Service, KilledWorkersJobsAreRedoneElsewhere) {
  TempDir dir;
  const auto db = dir / "search.db";
  const std::string endpoint = ipc(dir);
  Process coordinator(coordinator_args("test-small", db, endpoint), dir / "coordinator.log");
  Process victim(worker_args(endpoint, "victim", 2,
                             {"--test-job-delay-ms", "100", "--test-job-log", dir / "victim.jobs"}),
                 dir / "victim.log");
  ASSERT_TRUE(eventually([&] { return results_in(db) >= 6; })) << coordinator.log();
  victim.signal(SIGKILL);
  EXPECT_EQ(victim.wait(), 128 + SIGKILL);
  const int64_t before = results_in(db);
  Process rescuer(worker_args(endpoint, "rescuer", 2,
                              {"--test-job-delay-ms", "5", "--test-job-log", dir / "rescuer.jobs"}),
                  dir / "rescuer.log");
  EXPECT_EQ(coordinator.wait(), 0) << coordinator.log();
  EXPECT_EQ(rescuer.wait(), 0) << rescuer.log();
  expect_exactly_once(db);

  const std::string log = coordinator.log();
  // Found gone when a heartbeat could not be delivered, or else silent for 5 intervals.
  EXPECT_TRUE(log.find("worker victim disconnected") != std::string::npos ||
              log.find("worker victim went silent") != std::string::npos)
      << log;
  // The victim held two leases when it died: they ran again, each counted as an attempt.
  SqlFile d(db);
  EXPECT_GE(d.scalar("SELECT count(*) FROM jobs WHERE attempts = 1"), 1);
  EXPECT_LE(d.scalar("SELECT count(*) FROM results WHERE worker = 'rescuer'"), 100 - before);
  EXPECT_GE(d.scalar("SELECT count(*) FROM results WHERE worker = 'rescuer'"), 100 - before - 4);
  const auto victim_runs = executions(dir / "victim.jobs");
  const auto rescuer_runs = executions(dir / "rescuer.jobs");
  int redone = 0;
  for (const auto& [job, times] : rescuer_runs) {
    EXPECT_EQ(times, 1);
    if (victim_runs.count(job)) ++redone;
  }
  EXPECT_GE(redone, 1) << "a job the victim was running was redone by the rescuer";
}

TEST(Service, RestartedCoordinatorFinishesWithoutRerunningFinishedJobs) {
  TempDir dir;
  const auto db = dir / "search.db";
  const std::string endpoint = ipc(dir);
  const auto job_log = dir / "jobs.log";
  auto first = std::make_unique<Process>(coordinator_args("test-small", db, endpoint),
                                         dir / "coordinator1.log");
  std::vector<Process> workers;
  for (int i = 0; i < 2; ++i) {
    workers.emplace_back(worker_args(endpoint, std::string("w").append(std::to_string(i)), 1,
                                     {"--test-job-delay-ms", "30", "--test-job-log", job_log}),
                         dir / ("worker" + std::to_string(i) + ".log"));
  }
  ASSERT_TRUE(eventually([&] { return results_in(db) >= 30; })) << first->log();
  first->signal(SIGKILL);
  EXPECT_EQ(first->wait(), 128 + SIGKILL);

  std::set<int64_t> finished;
  {
    SqlFile d(db);
    for (const auto& row : d.rows("SELECT job_id FROM results"))
      finished.insert(std::stoll(row[0]));
  }
  ASSERT_GE(finished.size(), 30u);
  ASSERT_LT(finished.size(), 100u) << "the kill should come mid-search";

  Process second(coordinator_args("test-small", db, endpoint), dir / "coordinator2.log");
  EXPECT_EQ(second.wait(), 0) << second.log();
  for (Process& w : workers) EXPECT_EQ(w.wait(), 0) << w.log();
  expect_exactly_once(db);

  const std::string log = second.log();
  EXPECT_NE(log.find("resuming search test-small"), std::string::npos) << log;
  // The second run leased exactly the jobs that had no committed result.
  EXPECT_EQ(dispatched(log), static_cast<int64_t>(100 - finished.size())) << log;
  // Over both runs, a job finished before the kill ran exactly once.
  const auto runs = executions(job_log);
  for (int64_t job : finished) EXPECT_EQ(runs.count(job) ? runs.at(job) : 0, 1) << "job " << job;
  // Everything else ran at least once; only the few in flight at the kill ran twice.
  EXPECT_EQ(runs.size(), 100u);
  EXPECT_LE(total(runs), 100 + 2 + 4) << "simulations over both runs";
}

TEST(Service, WorkersOfAnotherProtocolOrSimVersionAreRefused) {
  TempDir dir;
  const auto db = dir / "search.db";
  const std::string endpoint = ipc(dir);
  Process coordinator(coordinator_args("test-tiny", db, endpoint), dir / "coordinator.log");

  const auto protocol_log = dir / "protocol.log";
  EXPECT_EQ(
      run_swarmgrid(worker_args(endpoint, "old-protocol", 1, {"--fake-protocol-version", "99"}),
                    protocol_log, 30s),
      4);
  EXPECT_NE(read_file(protocol_log)
                .find("refused this worker: the worker speaks protocol version 99 and this "
                      "coordinator speaks protocol version 2"),
            std::string::npos)
      << read_file(protocol_log);

  const auto sim_log = dir / "sim.log";
  EXPECT_EQ(run_swarmgrid(worker_args(endpoint, "old-sim", 1, {"--fake-sim-version", "99"}),
                          sim_log, 30s),
            4);
  EXPECT_NE(read_file(sim_log).find("refused this worker: the worker's simulator version 99 "
                                    "differs from this search's sim_version"),
            std::string::npos)
      << read_file(sim_log);
  EXPECT_EQ(results_in(db), 0) << "a refused worker gets no job";

  // A worker of the right versions then does the whole search.
  EXPECT_EQ(run_swarmgrid(worker_args(endpoint, "good", 1), dir / "good.log", 60s), 0);
  EXPECT_EQ(coordinator.wait(), 0) << coordinator.log();
  expect_exactly_once(db);
  EXPECT_EQ(count_of(coordinator.log(), "coordinator: refused worker"), 2) << coordinator.log();
}

TEST(Service, StoppedWorkersLateResultsAreDropped) {
  TempDir dir;
  const auto db = dir / "search.db";
  const std::string endpoint = ipc(dir);
  Process coordinator(coordinator_args("test-tiny", db, endpoint), dir / "coordinator.log");
  Process sleeper(worker_args(endpoint, "sleeper", 1, {"--test-job-delay-ms", "1500"}),
                  dir / "sleeper.log");
  // Wait for its first lease (committed by the writer within a batch interval).
  ASSERT_TRUE(eventually([&] { return count_in(db, "jobs", "state = 'leased'") == 1; }))
      << coordinator.log();
  sleeper.signal(SIGSTOP);
  // Stopped past its lease: the coordinator declares it dead (1 s of silence).
  ASSERT_TRUE(eventually([&] {
    return coordinator.log().find("worker sleeper went silent") != std::string::npos;
  })) << coordinator.log();
  sleeper.signal(SIGCONT);
  // Its job finishes after all, and the result comes in for a lease that is gone.
  ASSERT_TRUE(eventually([&] {
    return coordinator.log().find("dropped a late or duplicate result") != std::string::npos;
  })) << coordinator.log();
  EXPECT_EQ(results_in(db), 0) << "the late result must not be stored";
  Process helper(worker_args(endpoint, "helper", 2), dir / "helper.log");
  EXPECT_EQ(coordinator.wait(), 0) << coordinator.log();
  EXPECT_EQ(helper.wait(), 0) << helper.log();
  EXPECT_EQ(sleeper.wait(), 0) << sleeper.log();
  expect_exactly_once(db);
  EXPECT_GE(dropped(coordinator.log()), 1) << coordinator.log();
}

TEST(Service, WorkerWithoutCoordinatorRetriesThenExits3) {
  TempDir dir;
  const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(free_tcp_port());
  const auto log = dir / "worker.log";
  EXPECT_EQ(run_swarmgrid({"worker", "--connect", endpoint, "--threads", "1", "--heartbeat-ms",
                           "100", "--backoff-initial-ms", "300", "--patience", "3s"},
                          log, 30s),
            3);
  const std::string text = read_file(log);
  EXPECT_GE(count_of(text, "no reply from the coordinator at " + endpoint), 2) << text;
  EXPECT_GE(count_of(text, "; retry "), 2) << text;
  EXPECT_NE(text.find("giving up: no coordinator at " + endpoint), std::string::npos) << text;
}

TEST(Service, TerminatedWorkerFinishesItsJobsAndLeaves) {
  TempDir dir;
  const auto db = dir / "search.db";
  const std::string endpoint = ipc(dir);
  Process coordinator(coordinator_args("test-tiny", db, endpoint), dir / "coordinator.log");
  Process leaver(worker_args(endpoint, "leaver", 2, {"--test-job-delay-ms", "700"}),
                 dir / "leaver.log");
  ASSERT_TRUE(eventually([&] { return count_in(db, "jobs", "state = 'leased'") == 2; }))
      << coordinator.log();
  leaver.signal(SIGTERM);
  EXPECT_EQ(leaver.wait(20s), 0) << leaver.log();
  EXPECT_NE(leaver.log().find("finishing 2 job(s) in flight"), std::string::npos) << leaver.log();
  // Its two jobs were reported before it said goodbye.
  EXPECT_TRUE(eventually([&] { return results_in(db) == 2; })) << coordinator.log();
  EXPECT_NE(coordinator.log().find("worker leaver left"), std::string::npos) << coordinator.log();
  Process rest(worker_args(endpoint, "rest", 2), dir / "rest.log");
  EXPECT_EQ(coordinator.wait(), 0) << coordinator.log();
  EXPECT_EQ(rest.wait(), 0) << rest.log();
  expect_exactly_once(db);
  SqlFile d(db);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM results WHERE worker = 'leaver'"), 2);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM jobs WHERE attempts > 0"), 0);
}

TEST(Service, AJobThatKeepsFailingIsMarkedFailedAndTheSearchGoesOn) {
  TempDir dir;
  const auto db = dir / "search.db";
  // 3 x 10 robots do not fit in a 40 cm arena: those jobs fail on every attempt.
  write_file(dir / "crowded.json", R"({"name": "crowded",
    "scenario": {"groups": 3, "arena": 40.0, "duration": 10.0},
    "axes": [{"field": "robots_per_group", "values": [2, 10]}], "seeds": 2})");
  const auto log = dir / "run.log";
  EXPECT_EQ(
      run_swarmgrid({"run", "--spec", dir / "crowded.json", "--db", db, "--threads", "2"}, log), 4)
      << read_file(log);
  EXPECT_NE(read_file(log).find("failed for good after 3 attempts: cannot place 30 robots"),
            std::string::npos)
      << read_file(log);
  SqlFile d(db);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM jobs WHERE state = 'done' AND robots_per_group = 2"), 2);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM jobs WHERE state = 'failed' AND attempts = 3 AND "
                     "robots_per_group = 10 AND error LIKE 'cannot place 30 robots%'"),
            2);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM results"), 2);
}

// --- resume and extend -------------------------------------------------------------------------

std::string tiny_spec(int seeds) {
  return R"({"name": "extend-me",
  "scenario": {"groups": 3, "robots_per_group": 4, "arena": 100.0, "duration": 20.0},
  "axes": [{"field": "controller.vl2", "values": [-0.7, 0.5]},
           {"field": "controller.vr2", "values": [-1.0, 0.5]}],
  "seeds": )" +
         std::to_string(seeds) + "}";
}

TEST(Service, ExtendingWithMoreSeedsRunsOnlyTheNewJobs) {
  TempDir dir;
  const auto db = dir / "search.db";
  write_file(dir / "two.json", tiny_spec(2));
  write_file(dir / "four.json", tiny_spec(4));
  ASSERT_EQ(run_swarmgrid({"run", "--spec", dir / "two.json", "--db", db, "--threads", "2",
                           "--test-job-log", dir / "first.jobs"},
                          dir / "first.log"),
            0)
      << read_file(dir / "first.log");
  EXPECT_EQ(total(executions(dir / "first.jobs")), 8);
  std::vector<std::vector<std::string>> old_results;
  {
    SqlFile d(db);
    old_results = d.rows("SELECT job_id, cost, committed_at FROM results ORDER BY job_id");
  }
  ASSERT_EQ(old_results.size(), 8u);

  ASSERT_EQ(run_swarmgrid({"run", "--spec", dir / "four.json", "--db", db, "--threads", "2",
                           "--test-job-log", dir / "second.jobs"},
                          dir / "second.log"),
            0)
      << read_file(dir / "second.log");
  const auto second = executions(dir / "second.jobs");
  EXPECT_EQ(total(second), 8) << "only the 8 jobs of seeds 3 and 4 run";
  expect_exactly_once(db);
  SqlFile d(db);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM jobs"), 16);
  for (const auto& [job, times] : second) {
    EXPECT_EQ(d.scalar("SELECT seed FROM jobs WHERE id = " + std::to_string(job)) >= 3, true);
  }
  EXPECT_EQ(d.rows("SELECT job_id, cost, committed_at FROM results WHERE job_id IN (" +
                   [&] {
                     std::string ids;
                     for (const auto& r : old_results) ids += (ids.empty() ? "" : ",") + r[0];
                     return ids;
                   }() +
                   ") ORDER BY job_id"),
            old_results)
      << "the old results are untouched";

  // The same spec again: nothing to do.
  ASSERT_EQ(run_swarmgrid({"run", "--spec", dir / "four.json", "--db", db, "--test-job-log",
                           dir / "third.jobs"},
                          dir / "third.log"),
            0);
  EXPECT_EQ(total(executions(dir / "third.jobs")), 0);
}

TEST(Service, InterruptedRunResumesOnTheSameFile) {
  TempDir dir;
  const auto db = dir / "search.db";
  Process run({"run", "--preset", "test-small", "--db", db, "--threads", "2", "--test-job-delay-ms",
               "20", "--test-job-log", dir / "jobs.log"},
              dir / "run1.log");
  ASSERT_TRUE(eventually([&] { return results_in(db) >= 10; })) << run.log();
  run.signal(SIGINT);
  EXPECT_EQ(run.wait(), 130) << run.log();
  EXPECT_NE(run.log().find("stopping on a signal"), std::string::npos) << run.log();
  const int64_t before = results_in(db);
  EXPECT_LT(before, 100);
  ASSERT_EQ(run_swarmgrid({"run", "--preset", "test-small", "--db", db, "--threads", "2",
                           "--test-job-log", dir / "jobs.log"},
                          dir / "run2.log"),
            0)
      << read_file(dir / "run2.log");
  expect_exactly_once(db);
  EXPECT_EQ(dispatched(read_file(dir / "run2.log")), 100 - before);
}

// A closed terminal (SIGHUP) stops a run as Ctrl-C does: flushed, its end recorded, resumable.
TEST(Service, HangupStopsARunLikeAnInterrupt) {
  TempDir dir;
  const auto db = dir / "search.db";
  Process run(
      {"run", "--preset", "test-small", "--db", db, "--threads", "2", "--test-job-delay-ms", "20"},
      dir / "run.log");
  ASSERT_TRUE(eventually([&] { return results_in(db) >= 5; })) << run.log();
  run.signal(SIGHUP);
  EXPECT_EQ(run.wait(), 130) << run.log();
  EXPECT_NE(run.log().find("stopping on a signal"), std::string::npos) << run.log();
  SqlFile d(db);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM provenance WHERE ended_at IS NULL"), 0);
}

// SIGINT while a large search is being created: the creation finishes, then the run stops at
// once; the file holds the whole search and resumes.
TEST(Service, InterruptWhileCreatingLeavesAWholeSearch) {
  TempDir dir;
  const auto db = dir / "big.db";
  write_file(dir / "big.json", R"({"name": "big", "axes": [
    {"field": "controller.vl2", "from": -1, "to": 1, "step": 0.002}], "seeds": 400})");
  Process run({"run", "--spec", dir / "big.json", "--db", db, "--threads", "1"}, dir / "run.log");
  ASSERT_TRUE(eventually([&] { return std::filesystem::exists(db); })) << run.log();
  run.signal(SIGINT);
  EXPECT_EQ(run.wait(), 130) << run.log();
  const auto status = dir / "status.log";
  ASSERT_EQ(run_swarmgrid({"status", "--db", db}, status), 0) << read_file(status);
  EXPECT_NE(read_file(status).find("big (400400 jobs"), std::string::npos) << read_file(status);
  SqlFile d(db);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM jobs"), 400400);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM provenance WHERE ended_at IS NULL"), 0);
}

// --- bad input ---------------------------------------------------------------------------------

// One sentence on stderr, exit 2.
void expect_refusal(const std::vector<std::string>& args, const TempDir& dir,
                    const std::string& needle) {
  const auto log = dir / "refusal.log";
  std::filesystem::remove(log);
  EXPECT_EQ(run_swarmgrid(args, log, 30s), 2) << read_file(log);
  const std::string text = read_file(log);
  EXPECT_EQ(text.rfind("swarmgrid: ", 0), 0u) << text;
  EXPECT_EQ(count_of(text, "\n"), 1) << text;
  EXPECT_NE(text.find(needle), std::string::npos) << text;
}

std::string sha_of(const std::filesystem::path& path) {
  return read_file(path);
}

TEST(Service, BadInputIsASentenceAndExit2AndLeavesTheDatabaseAlone) {
  TempDir dir;
  for (const std::string command : {"run", "coordinator"}) {
    // Never the default port: tests run in parallel.
    auto refuse = [&](std::vector<std::string> args, const std::string& needle) {
      if (command == "coordinator") args.insert(args.end(), {"--bind", ipc(dir)});
      expect_refusal(args, dir, needle);
    };
    refuse({command, "--preset", "test-tiny", "--db", (dir / "no/such/dir/x.db").string()}, "x.db");
    refuse({command, "--preset", "no-such-preset", "--db", (dir / "x.db").string()},
           "no-such-preset");
    write_file(dir / "bad.json", R"({"name": "bad", "axes": [{"field": "controller.vl2",
      "from": 1.0, "to": 0.0, "step": 0.0}], "seeds": 2})");
    refuse({command, "--spec", (dir / "bad.json").string(), "--db", (dir / "x.db").string()},
           "bad.json");
    write_file(dir / "broken.json", "{\"name\": ");
    refuse({command, "--spec", (dir / "broken.json").string(), "--db", (dir / "x.db").string()},
           "broken.json");
    refuse({command, "--db", (dir / "x.db").string()}, "--preset");
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "x.db")) << "a refused spec creates no file";

  // A finished search, then a spec that changes it (another arena): refused, file unchanged.
  const auto db = dir / "search.db";
  write_file(dir / "spec.json", tiny_spec(2));
  ASSERT_EQ(run_swarmgrid({"run", "--spec", dir / "spec.json", "--db", db}, dir / "run.log"), 0)
      << read_file(dir / "run.log");
  std::string changed = tiny_spec(2);
  changed.replace(changed.find("\"arena\": 100.0"), 14, "\"arena\": 120.0");
  write_file(dir / "changed.json", changed);
  const std::string before = sha_of(db);
  for (const std::string command : {"run", "coordinator"}) {
    std::vector<std::string> args = {command, "--spec", (dir / "changed.json").string(), "--db",
                                     db.string()};
    if (command == "coordinator") args.insert(args.end(), {"--bind", ipc(dir)});
    expect_refusal(args, dir, "arena");
  }
  EXPECT_EQ(sha_of(db), before) << "the refused spec left the database as it was";
  expect_exactly_once(db);

  expect_refusal({"worker", "--connect", "tcp://127.0.0.1:1", "--patience", "soon"}, dir,
                 "--patience");
  expect_refusal({"coordinator", "--preset", "test-tiny", "--db", (dir / "z.db").string(), "--bind",
                  "nonsense://here"},
                 dir, "nonsense://here");
}

}  // namespace
}  // namespace swarmgrid::test
