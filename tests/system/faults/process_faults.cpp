// Process faults: a search of 300 short jobs served by a real coordinator on
// 127.0.0.1 to 4 worker processes, while a seeded schedule SIGKILLs workers (and starts new
// ones), SIGSTOPs one past its lease and SIGCONTs it, and SIGKILLs the coordinator (restarted
// on the same file) at least twice. Then, by SQL on the files: every job has exactly one result,
// and each result's metrics are bit-identical to an undisturbed `swarmgrid run` of the spec.
//
//   process_faults --seed N     exit 0 when every check passes, 1 otherwise
//
// Each fault must bite, or it proves nothing: a killed worker's job is redone by another worker,
// and a worker stopped past its lease loses the job to another one and has its late result
// dropped when it wakes. It prints the figures of the run (faults injected, simulations redone,
// late results dropped, wall time).

#include <signal.h>
#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "process.h"
#include "sql.h"

namespace swarmgrid::test {
namespace {

using Clock = std::chrono::steady_clock;

// 5 × 5 controller cells × 12 seeds = 300 jobs of 20 simulated seconds in a small world.
const char* const kSpec = R"({"name": "faults",
  "scenario": {"groups": 3, "robots_per_group": 4, "arena": 100.0, "duration": 20.0},
  "axes": [{"field": "controller.vl2", "from": -1.0, "to": 1.0, "step": 0.5},
           {"field": "controller.vr2", "from": -1.0, "to": 1.0, "step": 0.5}],
  "seeds": 12})";
constexpr int64_t kJobs = 300;
constexpr int kWorkers = 4;
// Each simulation also sleeps this long in the workers, so that the search lasts long enough
// (about 40 s undisturbed) for the faults to land mid-search. It changes no metric.
const std::string kJobDelayMs = "450";

int failures = 0;
void check(bool ok, const std::string& what) {
  if (!ok) {
    ++failures;
    std::cout << "FAILED: " << what << std::endl;
  }
}

// Committed results so far (0 before the coordinator has created its tables).
int64_t results_in(const std::filesystem::path& db) {
  if (!std::filesystem::exists(db)) return 0;
  try {
    SqlFile d(db);
    if (d.scalar("SELECT count(*) FROM sqlite_master WHERE name = 'results'") != 1) return 0;
    return std::max<int64_t>(d.scalar("SELECT count(*) FROM results"), 0);
  } catch (const std::runtime_error&) {
    return 0;  // the coordinator is still creating the file
  }
}

// The metrics of one result that must not depend on who ran it or when.
struct Metrics {
  double cost = 0, d = 0, u = 0, pc = 0;
  std::vector<double> d_groups, u_groups, pc_groups;
  int64_t steps = 0, seed = 0, sim_version = 0;
};

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!same_bits(a[i], b[i])) return false;
  }
  return true;
}

// job key -> metrics, read from one store file.
std::vector<std::pair<std::string, Metrics>> metrics_by_key(const std::filesystem::path& db) {
  SqlFile d(db);
  std::vector<std::pair<std::string, Metrics>> out;
  sqlite3_stmt* st = nullptr;
  const char* sql =
      "SELECT j.key, r.cost, r.d, r.u, r.pc, r.groups_json, r.steps, r.seed, r.sim_version "
      "FROM results r JOIN jobs j ON j.id = r.job_id ORDER BY j.key";
  if (sqlite3_prepare_v2(d.get(), sql, -1, &st, nullptr) != SQLITE_OK) {
    check(false, std::string("query failed on ") + db.string() + ": " + sqlite3_errmsg(d.get()));
    return out;
  }
  while (sqlite3_step(st) == SQLITE_ROW) {
    Metrics m;
    m.cost = sqlite3_column_double(st, 1);
    m.d = sqlite3_column_double(st, 2);
    m.u = sqlite3_column_double(st, 3);
    m.pc = sqlite3_column_double(st, 4);
    const auto groups =
        nlohmann::json::parse(reinterpret_cast<const char*>(sqlite3_column_text(st, 5)));
    m.d_groups = groups.at("d").get<std::vector<double>>();
    m.u_groups = groups.at("u").get<std::vector<double>>();
    m.pc_groups = groups.at("pc").get<std::vector<double>>();
    m.steps = sqlite3_column_int64(st, 6);
    m.seed = sqlite3_column_int64(st, 7);
    m.sim_version = sqlite3_column_int64(st, 8);
    out.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)), std::move(m));
  }
  sqlite3_finalize(st);
  return out;
}

// Every job of the file has exactly one result (the schema's UNIQUE makes "more" impossible;
// these count it anyway).
void check_exactly_once(const std::filesystem::path& db, const std::string& which) {
  SqlFile d(db);
  const int64_t jobs = d.scalar("SELECT count(*) FROM jobs");
  check(jobs == kJobs, which + ": " + std::to_string(jobs) + " jobs, expected 300");
  check(d.scalar("SELECT count(*) FROM results") == jobs, which + ": results != jobs");
  check(d.scalar("SELECT count(DISTINCT job_id) FROM results") == jobs,
        which + ": a job has more than one result");
  check(d.scalar("SELECT count(*) FROM jobs WHERE state <> 'done'") == 0,
        which + ": jobs not done");
  check(d.scalar("SELECT count(*) FROM jobs j WHERE (SELECT count(*) FROM results r "
                 "WHERE r.job_id = j.id) <> 1") == 0,
        which + ": a job without exactly one result");
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(d.get(), "PRAGMA integrity_check", -1, &st, nullptr);
  const bool ok = sqlite3_step(st) == SQLITE_ROW &&
                  std::string(reinterpret_cast<const char*>(sqlite3_column_text(st, 0))) == "ok";
  sqlite3_finalize(st);
  check(ok, which + ": PRAGMA integrity_check is not ok");
}

struct Figures {
  int worker_kills = 0, worker_stops = 0, coordinator_kills = 0, workers_started = 0;
  double stopped_seconds = 0;
};

// A worker a fault hit, and the job it had started last when it was hit (-1: none yet).
struct Hit {
  std::string worker;
  int64_t job = -1;
  std::filesystem::path coordinator_log;  // the coordinator's at the time (SIGSTOP)
};

// The job ids a worker started, in order, from its --test-job-log ("job seed" lines).
std::vector<int64_t> jobs_started(const std::filesystem::path& job_log) {
  std::vector<int64_t> out;
  std::istringstream in(std::filesystem::exists(job_log) ? read_file(job_log) : "");
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) out.push_back(std::stoll(line.substr(0, line.find(' '))));
  }
  return out;
}

class Driver {
 public:
  Driver(uint64_t seed, const TempDir& dir) : rng_(seed), dir_(dir) {
    endpoint_ = "tcp://127.0.0.1:" + std::to_string(free_tcp_port());
    db_ = dir / "faulted.db";
  }

  void start_coordinator() {
    const auto log =
        dir_ /
        std::string("coordinator").append(std::to_string(coordinators_started_++)).append(".log");
    coordinator_logs_.push_back(log);
    coordinator_ = Process({"coordinator", "--spec", (dir_ / "spec.json").string(), "--db",
                            db_.string(), "--bind", endpoint_, "--progress", "lines"},
                           log);
  }

  void start_worker() {
    // append(), not "w" + std::string: GCC 12 warns falsely (-Wrestrict) on the latter.
    const std::string name = std::string("w").append(std::to_string(workers_.size()));
    workers_.emplace_back(
        std::vector<std::string>{"worker", "--connect", endpoint_, "--threads", "1", "--name", name,
                                 "--backoff-initial-ms", "200", "--patience", "60s",
                                 "--test-job-delay-ms", kJobDelayMs, "--test-job-log",
                                 job_log(name).string()},
        dir_ / (name + ".log"));
    ++figures_.workers_started;
  }

  // One job log per worker: which worker started which job, in order.
  std::filesystem::path job_log(const std::string& name) const {
    return dir_ / ("jobs-" + name + ".log");
  }
  std::string name_of(const Process* w) const {
    return std::string("w").append(std::to_string(w - workers_.data()));
  }
  // The job `w` started last (it is running it: one thread, so the log's last line).
  Hit hit(const Process* w) const {
    const auto started = jobs_started(job_log(name_of(w)));
    return Hit{name_of(w), started.empty() ? -1 : started.back(), coordinator_logs_.back()};
  }

  // A worker that is running and not stopped, at random.
  Process* pick_worker() {
    std::vector<Process*> live;
    for (Process& w : workers_) {
      if (w.running()) live.push_back(&w);
    }
    if (live.empty()) return nullptr;
    return live[std::uniform_int_distribution<size_t>(0, live.size() - 1)(rng_)];
  }

  double uniform(double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(rng_); }
  static void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }
  void say(const std::string& what) {
    std::cout << "[" << std::fixed << std::setprecision(1) << elapsed() << " s, " << results_in(db_)
              << "/" << kJobs << " results] " << what << std::endl;
  }

  // The search must still be running when a fault is injected, or the fault proves nothing.
  bool search_running() {
    if (!coordinator_.running()) {
      check(false, "the coordinator exited before the schedule was over (exit " +
                       std::to_string(coordinator_.wait(1s)) + "): lengthen the search");
      return false;
    }
    return true;
  }

  void run() {
    t0_ = Clock::now();
    start_coordinator();
    for (int i = 0; i < kWorkers; ++i) start_worker();

    enum Fault { kill_worker, stop_worker, kill_coordinator };
    std::vector<Fault> schedule = {kill_worker,      kill_worker,      kill_worker,
                                   kill_coordinator, kill_coordinator, stop_worker};
    std::shuffle(schedule.begin(), schedule.end(), rng_);
    if (!eventually([&] { return results_in(db_) >= 8; }, 60s)) {
      check(false, "no progress: " + coordinator_.log());
      return;
    }
    for (Fault fault : schedule) {
      sleep_s(uniform(1.0, 3.5));
      if (!search_running()) return;
      switch (fault) {
        case kill_worker: {
          Process* victim = pick_worker();
          if (victim == nullptr) break;
          victim->signal(SIGKILL);
          victim->wait(10s);
          killed_.push_back(hit(victim));
          ++figures_.worker_kills;
          say("SIGKILL worker pid " + std::to_string(victim->pid()) + ", starting a new one");
          start_worker();
          break;
        }
        case stop_worker: {
          Process* victim = pick_worker();
          if (victim == nullptr) break;
          // Past its 5 s lease (1 s heartbeat x 5): the coordinator declares it dead.
          const double hold = uniform(6.0, 8.0);
          victim->signal(SIGSTOP);
          stopped_.push_back(hit(victim));
          say("SIGSTOP worker pid " + std::to_string(victim->pid()) + " for " +
              std::to_string(hold).substr(0, 3) + " s");
          sleep_s(hold);
          victim->signal(SIGCONT);
          ++figures_.worker_stops;
          figures_.stopped_seconds += hold;
          say("SIGCONT worker pid " + std::to_string(victim->pid()));
          break;
        }
        case kill_coordinator: {
          coordinator_.signal(SIGKILL);
          coordinator_.wait(10s);
          ++figures_.coordinator_kills;
          const double down = uniform(0.0, 1.5);
          say("SIGKILL coordinator; restarting it on the same file in " +
              std::to_string(down).substr(0, 3) + " s");
          sleep_s(down);
          start_coordinator();
          break;
        }
      }
    }
    const int code = coordinator_.wait(120s);
    say("coordinator exited " + std::to_string(code));
    check(code == 0,
          "the last coordinator exits 0, not " + std::to_string(code) + ":\n" + coordinator_.log());
    // Workers get DONE from the coordinator and exit 0; one caught between coordinators may be
    // left waiting for one, and is stopped here (its exit status is no part of the promise).
    // (Killed ones report 137; one left waiting past the deadline is killed and reports -1.)
    std::map<int, int> exits;
    const auto deadline = Clock::now() + 15s;
    for (Process& w : workers_) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          std::max(deadline - Clock::now(), Clock::duration(std::chrono::milliseconds(10))));
      ++exits[w.wait(left)];
    }
    std::cout << "worker exit codes:";
    for (const auto& [exit_code, n] : exits) std::cout << " " << exit_code << " x" << n;
    std::cout << std::endl;
    wall_seconds_ = elapsed();
  }

  Figures figures_;
  std::vector<Hit> killed_, stopped_;
  std::mt19937_64 rng_;
  const TempDir& dir_;
  std::string endpoint_;
  std::filesystem::path db_;
  Process coordinator_;
  std::vector<Process> workers_;
  std::vector<std::filesystem::path> coordinator_logs_;
  int coordinators_started_ = 0;
  Clock::time_point t0_;
  double wall_seconds_ = 0;
};

int main_impl(uint64_t seed) {
  TempDir dir;
  write_file(dir / "spec.json", kSpec);
  std::cout << "process faults, schedule seed " << seed << ", files in " << dir.path() << std::endl;

  // The undisturbed reference.
  const auto reference = dir / "reference.db";
  const auto t_ref = Clock::now();
  const int ref_code = run_swarmgrid({"run", "--spec", (dir / "spec.json").string(), "--db",
                                      reference.string(), "--threads", "2", "--progress", "none"},
                                     dir / "reference.log", 300s);
  check(ref_code == 0, "reference run exits 0: " + read_file(dir / "reference.log"));
  std::cout << "reference: `swarmgrid run` in "
            << std::chrono::duration<double>(Clock::now() - t_ref).count() << " s" << std::endl;
  if (failures > 0) return 1;

  Driver driver(seed, dir);
  driver.run();
  check(driver.figures_.coordinator_kills >= 2, "at least two coordinator kills");
  check(driver.figures_.worker_kills >= 1, "at least one worker kill");
  check(driver.figures_.worker_stops >= 1, "a worker stopped past its lease");

  check_exactly_once(reference, "reference");
  check_exactly_once(driver.db_, "faulted");

  // Job by job, by key: the same jobs, and the same bits.
  const auto want = metrics_by_key(reference);
  const auto got = metrics_by_key(driver.db_);
  check(want.size() == got.size(), "as many results in both files");
  int differing = 0;
  for (size_t i = 0; i < std::min(want.size(), got.size()); ++i) {
    const auto& [key_w, w] = want[i];
    const auto& [key_g, g] = got[i];
    const bool same = key_w == key_g && same_bits(w.cost, g.cost) && same_bits(w.d, g.d) &&
                      same_bits(w.u, g.u) && same_bits(w.pc, g.pc) &&
                      same_bits(w.d_groups, g.d_groups) && same_bits(w.u_groups, g.u_groups) &&
                      same_bits(w.pc_groups, g.pc_groups) && w.steps == g.steps &&
                      w.seed == g.seed && w.sim_version == g.sim_version;
    if (!same && ++differing <= 5) {
      std::cout << "differs: " << key_w << " vs " << key_g << std::endl;
    }
  }
  check(differing == 0, std::to_string(differing) + " job(s) differ from the undisturbed run");
  // The same comparison in plain SQL over both files, as a user would write it.
  {
    SqlFile d(driver.db_);
    const std::string attach = "ATTACH DATABASE '" + reference.string() + "' AS ref";
    sqlite3_exec(d.get(), attach.c_str(), nullptr, nullptr, nullptr);
    const int64_t equal = d.scalar(
        "SELECT count(*) FROM results r JOIN jobs j ON j.id = r.job_id "
        "JOIN ref.jobs rj ON rj.key = j.key JOIN ref.results rr ON rr.job_id = rj.id "
        "WHERE r.cost = rr.cost AND r.d = rr.d AND r.u = rr.u AND r.pc = rr.pc AND "
        "r.groups_json = rr.groups_json AND r.steps = rr.steps AND r.seed = rr.seed AND "
        "r.sim_version = rr.sim_version");
    check(equal == kJobs, "SQL: " + std::to_string(equal) + " of 300 results equal");
  }

  // The faults bit. A killed worker was running a job (it started one and had not sent it): the
  // stored result of that job comes from another worker, so the job was redone. A worker stopped
  // past its lease lost its job to another worker, and when it woke up and sent its result, the
  // coordinator dropped it as late.
  {
    SqlFile d(driver.db_);
    auto stored_by = [&](int64_t job) {
      const auto r = d.rows("SELECT worker FROM results WHERE job_id = " + std::to_string(job));
      return r.empty() ? std::string("(no result)") : r[0][0];
    };
    int redone = 0;
    for (const Hit& k : driver.killed_) {
      const std::string by = k.job < 0 ? "" : stored_by(k.job);
      std::cout << "killed " << k.worker << " was running job " << k.job << "; stored from " << by
                << std::endl;
      if (k.job >= 0 && by != k.worker) ++redone;
    }
    check(redone >= 1,
          "no job of a killed worker was redone by another worker: the kills bit "
          "nothing");
    for (const Hit& s : driver.stopped_) {
      const std::string by = s.job < 0 ? "" : stored_by(s.job);
      std::cout << "stopped " << s.worker << " was running job " << s.job << "; stored from " << by
                << std::endl;
      check(s.job >= 0 && by != s.worker, "the stopped worker " + s.worker + " kept its job " +
                                              std::to_string(s.job) +
                                              ": its lease was never taken back");
      // Its late result for that job is dropped by the coordinator it was talking to, or by its
      // successor (the log names the job in both cases).
      bool dropped_late = false;
      bool from_here = false;
      for (const auto& log : driver.coordinator_logs_) {
        from_here = from_here || log == s.coordinator_log;
        if (from_here && read_file(log).find("late or duplicate result for job " +
                                             std::to_string(s.job) + " ") != std::string::npos) {
          dropped_late = true;
        }
      }
      check(dropped_late, "no late result for job " + std::to_string(s.job) + " of the stopped " +
                              "worker " + s.worker + " was dropped: the SIGSTOP bit nothing");
    }
  }

  // The figures.
  int64_t simulations = 0;
  for (int i = 0; i < driver.figures_.workers_started; ++i) {
    simulations +=
        static_cast<int64_t>(jobs_started(driver.job_log("w" + std::to_string(i))).size());
  }
  int64_t dropped = 0, lost = 0;
  for (const auto& log : driver.coordinator_logs_) {
    const std::string text = read_file(log);
    dropped += count_of(text, "coordinator: dropped a late or duplicate");
    lost += count_of(text, "went silent") + count_of(text, " disconnected");
  }
  int64_t attempts = 0, requeued = 0, runs = 0;
  {
    SqlFile d(driver.db_);
    attempts = d.scalar("SELECT sum(attempts) FROM jobs");
    requeued = d.scalar("SELECT sum(requeued) FROM provenance");
    runs = d.scalar("SELECT count(*) FROM provenance");
  }
  const Figures& f = driver.figures_;
  std::cout << "FIGURES seed=" << seed << ": " << f.worker_kills << " worker SIGKILLs, "
            << f.worker_stops << " SIGSTOP past the lease (" << std::setprecision(1)
            << f.stopped_seconds << " s), " << f.coordinator_kills << " coordinator SIGKILLs ("
            << runs << " coordinator runs on the file), " << f.workers_started
            << " worker processes in all; " << simulations << " simulations started for " << kJobs
            << " jobs (" << simulations - kJobs << " redone), " << attempts << " attempts counted, "
            << requeued << " leases of killed coordinators requeued, " << lost
            << " workers declared lost, " << dropped << " late results dropped; "
            << driver.wall_seconds_ << " s wall time" << std::endl;
  if (failures == 0) {
    std::cout << "PASS: 300 jobs, exactly one result each, all bit-identical to the undisturbed "
                 "run; every fault bit"
              << std::endl;
  } else {
    std::cout << "FAIL: " << failures << " check(s) failed (the FAILED lines above)" << std::endl;
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace
}  // namespace swarmgrid::test

int main(int argc, char** argv) {
  uint64_t seed = 1;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--seed") seed = std::stoull(argv[i + 1]);
  }
  return swarmgrid::test::main_impl(seed);
}
