#pragma once

// The coordinator's scheduler: one poll loop over the ROUTER socket with the store on a writer
// thread. scheduler.cpp holds the loop (dispatch, heartbeats, the stop and the summary),
// peers.cpp what it does with each message of a worker (registration, results, errors,
// leaving, refusals). Internal to coordinator/.

#include <unistd.h>

#include <chrono>
#include <deque>
#include <map>
#include <optional>
#include <ostream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/text.h"
#include "coordinator/coordinator.h"
#include "coordinator/method_search.h"
#include "coordinator/progress.h"
#include "coordinator/writer.h"
#include "proto/wire.h"

namespace swarmgrid::coordinator::detail {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// How many messages one pass of the loop takes before it dispatches and checks its timers.
constexpr int kMaxMessagesPerPass = 4096;
// Workers' last-seen times go to the store this often (for `swarmgrid status`).
constexpr std::chrono::seconds kWorkersSeenEvery{5};

// Lines about misbehaving peers (malformed messages, late results, refusals): the first of each
// kind at once, then at most one per interval with how many were not logged, so that a hostile
// or broken peer cannot flood the log.
constexpr std::chrono::seconds kPeerLogEvery{5};
// A worker is told (ERROR) why a message or result of its was refused at most this often; the
// refusals in between are counted in the next ERROR it gets.
constexpr std::chrono::seconds kTellEvery{1};

struct RateLimited {
  Clock::time_point window_end{};
  int in_window = 0;
  int64_t suppressed = 0;
};

struct Slot {
  JobState state = JobState::pending;
  int attempts = 0;
  int64_t token = 0;   // the live lease, when leased
  std::string holder;  // identity of the worker holding it, when leased
};

struct Worker {
  std::string identity;  // ROUTER routing id
  std::string name, host;
  std::string instance;  // READY's instance: the same worker process across connections
  int threads = 0;
  int credit = 0;
  Clock::time_point last_seen;
  std::vector<int64_t> leases;
  Clock::time_point told_at{};  // last ERROR sent to it
  int64_t untold = 0;           // refusals since then that it was not told about
};

class Scheduler {
 public:
  Scheduler(Store store, zmq::socket_t router, const Options& options, std::ostream& log)
      : options_(options),
        log_(log),
        spec_(store.spec()),
        jobs_(store.jobs()),
        slots_(jobs_.size()),
        socket_(std::move(router)),
        progress_(log, use_bar(options), milliseconds(options.progress_every_ms)),
        rng_(std::random_device{}()) {
    const Counts counts = store.counts();
    summary_.total = static_cast<int64_t>(jobs_.size());
    summary_.done = counts.done;
    summary_.failed = counts.failed;
    done_at_open_ = counts.done;
    // Everything not pending is finished (done or failed); leases of a dead run were put back
    // to pending when the store was opened.
    for (Slot& slot : slots_) slot.state = JobState::done;
    for (int64_t id : store.pending_jobs()) {
      slots_[static_cast<size_t>(id)].state = JobState::pending;
      slots_[static_cast<size_t>(id)].attempts = store.job_row(id).attempts;
      pending_.push_back(id);
    }
    next_token_ = static_cast<int64_t>(rng_() >> 12);  // [0, 2^52): far from the 2^53 cap

    std::optional<StrategyStep> first;
    if (spec_.method_search() != nullptr) {
      method_.emplace(store);
      first = method_->start(static_cast<int64_t>(jobs_.size()));
    }
    writer_.emplace(std::move(store));
    if (first) add_step(std::move(*first));
  }

  Summary run(const std::atomic<int>& stop_requests);

 private:
  static bool use_bar(const Options& options) {
    if (options.progress == ProgressMode::bar) return true;
    if (options.progress == ProgressMode::automatic) return ::isatty(STDERR_FILENO) == 1;
    return false;
  }
  milliseconds liveness() const { return milliseconds(options_.heartbeat_ms * proto::kLiveness); }
  void say(const std::string& line) {
    if (options_.progress == ProgressMode::none) {
      log_ << line << std::endl;
    } else {
      progress_.log(line);
    }
  }
  ProgressState progress_state() const {
    ProgressState st{summary_.total, summary_.done, summary_.failed,
                     static_cast<int>(workers_.size()), 0};
    for (const auto& [id, w] : workers_) st.threads += w.threads;
    return st;
  }
  bool finished() const {
    // A method search waits for its strategy; a job failed for good stops it, since its batch
    // can never complete (`swarmgrid retry` and a resume go on from there).
    if (method_) return summary_.failed > 0 || (method_->finished() && all_jobs_finished());
    return all_jobs_finished();
  }
  bool all_jobs_finished() const { return summary_.done + summary_.failed >= summary_.total; }
  // The jobs of a method search's next batch join the queue; the step goes to the store.
  void add_step(StrategyStep step) {
    for (const Job& job : step.jobs) {
      jobs_.push_back(job);
      slots_.emplace_back();
      pending_.push_back(job.index);
    }
    summary_.total += static_cast<int64_t>(step.jobs.size());
    if (step.finished) {
      const strategy::Incumbent best = method_->strategy().best();
      say("coordinator: method " + method_->strategy().name() + " finished after " +
          std::to_string(step.simulations_used) + " simulations; best candidate " +
          std::to_string(best.id) + " (mean cost over " + std::to_string(best.seeds) + " seeds)");
    }
    writer_->step(std::move(step));
  }

  void handle(const proto::Envelope& envelope);
  void on_ready(const std::string& identity, const proto::Ready& ready);
  void on_result(Worker& worker, const proto::Result& result);
  void on_error(Worker& worker, const proto::Error& error);
  void on_bye(Worker& worker, const proto::Bye& bye);
  // The lease is live: this worker holds this grant of this job.
  bool live(const Worker& worker, const proto::Lease& lease) const;
  void drop_late(const std::string& from, const proto::Lease& lease, const char* what);
  void release_lease(Worker& worker, int64_t job);
  // An attempt failed (error reported, worker died): requeue, or fail the job after
  // max_attempts.
  void attempt_failed(int64_t job, const std::string& error);
  void lose_worker(const std::string& identity, const std::string& why);
  // `kind` groups the log lines that are rate-limited together (default: the reason itself).
  void refuse(const std::string& identity, const std::string& reason, const std::string& who,
              const std::string& kind = {});
  // Sends the worker an ERROR saying what was refused, at most once per kTellEvery.
  void tell(Worker& worker, const std::optional<proto::Lease>& lease, const std::string& error);
  // Empty when a READY may register, else the sentence of its REFUSE.
  std::string ready_problem(const std::string& identity, const proto::Ready& ready);
  void dispatch();
  void heartbeat(Clock::time_point now);
  void send_done();
  // The parts of run(): one poll and the messages it brought (false when a signal cut the poll
  // short), the timed duties of a pass, the stop after the loop, and the final summary.
  bool receive(Clock::time_point next_heartbeat);
  void keep_time(Clock::time_point& next_heartbeat, Clock::time_point& next_seen);
  void stop(bool interrupted);
  void summarise(Clock::time_point start, bool interrupted);

  const Options& options_;
  std::ostream& log_;
  const Spec spec_;
  std::vector<Job> jobs_;  // grows batch by batch in a method search
  std::optional<MethodSearch> method_;
  std::vector<Slot> slots_;
  std::deque<int64_t> pending_;
  std::map<std::string, Worker> workers_;
  zmq::socket_t socket_;
  std::optional<Writer> writer_;
  Progress progress_;
  std::mt19937_64 rng_;
  int64_t next_token_ = 0;
  Summary summary_;
  int64_t done_at_open_ = 0;                      // results the file held before this run
  std::vector<std::string> unreachable_;          // workers found gone while sending
  std::set<std::string> refused_;                 // identities already refused
  std::map<std::string, RateLimited> peer_logs_;  // by kind of line
  // Logs `line` unless `burst` lines of this kind were logged in the last kPeerLogEvery.
  void say_limited(const std::string& kind, const std::string& line, int burst = 1) {
    RateLimited& r = peer_logs_[kind];
    const auto now = Clock::now();
    if (now >= r.window_end) {
      r.window_end = now + kPeerLogEvery;
      r.in_window = 0;
    }
    if (r.in_window >= burst) {
      ++r.suppressed;
      return;
    }
    ++r.in_window;
    if (r.suppressed > 0) {
      say(line + " (and " + std::to_string(r.suppressed) + " more like it not logged)");
      r.suppressed = 0;
    } else {
      say(line);
    }
  }
};

}  // namespace swarmgrid::coordinator::detail
