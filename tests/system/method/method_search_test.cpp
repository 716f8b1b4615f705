// Method searches on the real service: `swarmgrid run --spec` with a method, `query best`, and a
// coordinator killed with SIGKILL mid-search and restarted on its file, which must end with the
// same strategy states (so the same proposals) and the same best as an undisturbed run.

#include <signal.h>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "process.h"
#include "spec_texts.h"
#include "sql.h"

namespace swarmgrid::test {
namespace {

// A small world (12 robots, 20 simulated seconds) so that a search takes about a second.
std::string method_spec(const std::string& method) {
  return std::string(R"({"name": "method-e2e",
  "scenario": {"groups": 3, "robots_per_group": 4, "arena": 100.0, "duration": 20.0},
  )") + all_wheels_space() +
         R"(
  "method": )" +
         method +
         R"(,
  "seeds": {"first": 1000001, "count": 100000}})";
}

const char* const kCmaes =
    R"({"name": "cmaes", "budget": 300, "seed": 3, "seeds_min": 2, "seeds_max": 4,
        "final_race_block": 2})";

int64_t scalar(const std::filesystem::path& db, const std::string& sql) {
  return SqlFile(db).scalar(sql);
}

// Everything a method search decided, as text: each step's state and batch, the candidates,
// and every job with its cost.
std::string decisions(const std::filesystem::path& db) {
  SqlFile d(db);
  std::ostringstream out;
  for (const auto& r : d.rows("SELECT step, first_job, jobs, finished, simulations_used, "
                              "best_candidate, state_json FROM strategy_states ORDER BY step")) {
    for (const auto& v : r) out << v << "|";
    out << "\n";
  }
  for (const auto& r : d.rows("SELECT id, batch, generation, phase, vl0, vr0, vl1, vr1, vl2, vr2 "
                              "FROM candidates ORDER BY id")) {
    for (const auto& v : r) out << v << "|";
    out << "\n";
  }
  for (const auto& r : d.rows("SELECT j.id, j.key, j.batch, j.candidate, j.seed, r.cost FROM jobs "
                              "j JOIN results r ON r.job_id = j.id ORDER BY j.id")) {
    for (const auto& v : r) out << v << "|";
    out << "\n";
  }
  return out.str();
}

TEST(MethodSearch, RunsEndToEndAndQueryBestShowsTheCandidates) {
  for (const std::string& method :
       {std::string(kCmaes),
        std::string(R"({"name": "race", "budget": 200, "block": 2, "iterations": 2})"),
        std::string(R"({"name": "random", "budget": 60, "seeds_per_candidate": 3})")}) {
    TempDir dir;
    write_file(dir / "spec.json", method_spec(method));
    const auto db = dir / "search.db";
    const auto log = dir / "run.log";
    ASSERT_EQ(run_swarmgrid({"run", "--spec", dir.file("spec.json"), "--db", db.string(),
                             "--threads", "2", "--progress", "none"},
                            log),
              0)
        << read_file(log);
    const int64_t budget = nlohmann::json::parse(method).at("budget").get<int64_t>();
    const int64_t jobs = scalar(db, "SELECT count(*) FROM jobs");
    EXPECT_GT(jobs, 0) << method;
    EXPECT_LE(jobs, budget) << method;
    EXPECT_EQ(scalar(db, "SELECT count(*) FROM jobs WHERE state = 'done'"), jobs);
    EXPECT_EQ(scalar(db, "SELECT finished FROM strategy_states ORDER BY step DESC LIMIT 1"), 1);
    EXPECT_EQ(scalar(db, "SELECT simulations_used FROM strategy_states ORDER BY step DESC LIMIT 1"),
              jobs);
    // Every batch is the strategy's: step k's jobs are exactly the jobs of batch k.
    EXPECT_EQ(scalar(db,
                     "SELECT count(*) FROM strategy_states s WHERE s.jobs <> (SELECT count(*) "
                     "FROM jobs j WHERE j.batch = s.step)"),
              0);
    EXPECT_NE(read_file(log).find("finished after " + std::to_string(jobs) + " simulations"),
              std::string::npos)
        << read_file(log);

    const Captured best = run_captured(
        {"query", "best", "--db", db.string(), "--top", "3", "--format", "csv"}, dir.path());
    ASSERT_EQ(best.exit_code, 0) << best.err;
    std::istringstream lines(best.out);
    std::string header;
    std::getline(lines, header);
    EXPECT_EQ(header,
              "candidate,vl0,vr0,vl1,vr1,vl2,vr2,generation,phase,n,mean_cost,ln_mean_cost,"
              "sem_cost,strategy_best");
    int rows = 0;
    for (std::string line; std::getline(lines, line);) ++rows;
    EXPECT_EQ(rows, 3) << best.out;
    // The top row has the lowest mean cost of all candidates (by SQL, independently).
    const std::string lowest =
        SqlFile(db)
            .rows(
                "SELECT j.candidate FROM jobs j JOIN results r ON r.job_id = j.id GROUP BY "
                "j.candidate ORDER BY avg(r.cost) LIMIT 1")
            .at(0)
            .at(0);
    EXPECT_EQ(best.out.substr(header.size() + 1, lowest.size() + 1), lowest + ",") << best.out;
  }
}

TEST(MethodSearch, ResumesAfterSigkillWithTheSameProposalsAndBest) {
  TempDir dir;
  write_file(dir / "spec.json", method_spec(kCmaes));
  const auto reference = dir / "reference.db";
  ASSERT_EQ(run_swarmgrid({"run", "--spec", dir.file("spec.json"), "--db", reference.string(),
                           "--threads", "2", "--progress", "none"},
                          dir / "reference.log"),
            0)
      << read_file(dir / "reference.log");
  const int64_t total = scalar(reference, "SELECT count(*) FROM jobs");

  const auto db = dir / "killed.db";
  const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(free_tcp_port());
  auto coordinator = [&](int n) {
    return Process({"coordinator", "--spec", dir.file("spec.json"), "--db", db.string(), "--bind",
                    endpoint, "--progress", "none"},
                   dir / std::string("coordinator").append(std::to_string(n)).append(".log"));
  };
  auto results = [&] {
    try {
      return std::filesystem::exists(db) ? scalar(db, "SELECT count(*) FROM results") : 0;
    } catch (const std::runtime_error&) {
      return int64_t{0};  // the tables are being created
    }
  };
  Process c = coordinator(0);
  std::vector<Process> workers;
  for (int w = 0; w < 2; ++w) {
    workers.emplace_back(
        std::vector<std::string>{"worker", "--connect", endpoint, "--threads", "1", "--name",
                                 std::string("w").append(std::to_string(w)), "--backoff-initial-ms",
                                 "100", "--patience", "60s", "--test-job-delay-ms", "25"},
        dir / std::string("worker").append(std::to_string(w)).append(".log"));
  }
  // Two kills at fixed points of the search, each while a batch is part done.
  int restarts = 0;
  for (int64_t at : {total / 4, (2 * total) / 3}) {
    ASSERT_TRUE(eventually([&] { return results() >= at; }, 60s)) << c.log();
    c.signal(SIGKILL);
    c.wait(10s);
    EXPECT_LT(results(), total) << "the search ended before the kill";
    c = coordinator(++restarts);
  }
  ASSERT_EQ(c.wait(120s), 0) << c.log();
  for (Process& w : workers) w.wait(20s);
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM provenance"), 3);
  EXPECT_EQ(decisions(db), decisions(reference));
  const Captured a =
      run_captured({"query", "best", "--db", db.string(), "--format", "csv"}, dir.path());
  const Captured b =
      run_captured({"query", "best", "--db", reference.string(), "--format", "csv"}, dir.path());
  EXPECT_EQ(a.out, b.out);
}

TEST(MethodSearch, SpecShowPrintsTheMethodSearchInFull) {
  TempDir dir;
  write_file(dir / "spec.json", method_spec(kCmaes));
  const Captured shown = run_captured({"spec", "show", dir.file("spec.json")}, dir.path());
  ASSERT_EQ(shown.exit_code, 0) << shown.err;
  const nlohmann::json j = nlohmann::json::parse(shown.out);
  EXPECT_EQ(j.at("space").size(), 6u);
  EXPECT_EQ(j.at("method").at("name"), "cmaes");
  EXPECT_EQ(j.at("seeds"), (nlohmann::json{{"first", 1000001}, {"count", 100000}}));
  EXPECT_EQ(j.at("jobs"), 0);
  // What it prints is itself a spec that runs the same search.
  write_file(dir / "shown.json", shown.out);
  const Captured again = run_captured({"spec", "show", dir.file("shown.json")}, dir.path());
  EXPECT_EQ(again.out, shown.out);
}

TEST(MethodSearch, ASpecChangeOnResumeIsRefused) {
  TempDir dir;
  write_file(dir / "spec.json", method_spec(kCmaes));
  const auto db = dir / "search.db";
  ASSERT_EQ(run_swarmgrid({"run", "--spec", dir.file("spec.json"), "--db", db.string(), "--threads",
                           "2", "--progress", "none"},
                          dir / "run.log"),
            0);
  const std::string before = decisions(db);
  std::string changed = method_spec(kCmaes);
  changed.replace(changed.find("\"seed\": 3"), 9, "\"seed\": 4");
  write_file(dir / "changed.json", changed);
  const Captured again = run_captured(
      {"run", "--spec", dir.file("changed.json"), "--db", db.string(), "--progress", "none"},
      dir.path());
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("spec key method differs"), std::string::npos) << again.err;
  EXPECT_EQ(decisions(db), before);
}

}  // namespace
}  // namespace swarmgrid::test
