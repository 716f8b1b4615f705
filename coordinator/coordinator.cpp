#include "coordinator/coordinator.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <map>
#include <ostream>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "common/text.h"
#include "coordinator/method_search.h"
#include "coordinator/progress.h"
#include "coordinator/result_check.h"
#include "coordinator/writer.h"
#include "proto/endpoint.h"
#include "proto/sim_result.h"
#include "proto/wire.h"
#include "sim/version.h"

namespace swarmgrid::coordinator {
namespace {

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
    if (spec_.adaptive()) {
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

bool Scheduler::live(const Worker& worker, const proto::Lease& lease) const {
  if (lease.job < 0 || lease.job >= static_cast<int64_t>(slots_.size())) return false;
  const Slot& slot = slots_[static_cast<size_t>(lease.job)];
  return slot.state == JobState::leased && slot.token == lease.token &&
         slot.holder == worker.identity;
}

void Scheduler::drop_late(const std::string& from, const proto::Lease& lease, const char* what) {
  ++summary_.late_dropped;
  std::ostringstream line;
  line << "coordinator: dropped a late or duplicate " << what << " for job " << lease.job
       << " from " << from << " (" << summary_.late_dropped << " dropped so far)";
  say_limited("late", line.str());
}

void Scheduler::release_lease(Worker& worker, int64_t job) {
  std::erase(worker.leases, job);
  Slot& slot = slots_[static_cast<size_t>(job)];
  slot.holder.clear();
  slot.token = 0;
}

void Scheduler::attempt_failed(int64_t job, const std::string& error) {
  Slot& slot = slots_[static_cast<size_t>(job)];
  ++slot.attempts;
  writer_->update(JobUpdate{JobUpdate::error, job, error});
  if (slot.attempts >= options_.max_attempts) {
    slot.state = JobState::failed;
    ++summary_.failed;
    say("coordinator: job " + std::to_string(job) + " (" + job_key(spec_, jobs_[job]) +
        ") failed for good after " + std::to_string(slot.attempts) + " attempts: " + error);
  } else {
    slot.state = JobState::pending;
    pending_.push_front(job);  // redo it soon
  }
}

void Scheduler::lose_worker(const std::string& identity, const std::string& why) {
  auto it = workers_.find(identity);
  if (it == workers_.end()) return;
  Worker& w = it->second;
  std::ostringstream line;
  line << "coordinator: worker " << w.name << " " << why << "; " << w.leases.size()
       << " job(s) back in the queue";
  const std::vector<int64_t> leases = w.leases;
  for (int64_t job : leases) {
    release_lease(w, job);
    attempt_failed(job, "worker " + w.name + " " + why + " while running it");
  }
  const bool idle = leases.empty();
  workers_.erase(it);
  ++summary_.workers_lost;
  // Idle workers lost by the hundred (a flood of fake registrations) are summarised.
  if (idle) {
    say_limited("lost-idle", line.str(), 20);
  } else {
    say(line.str());
  }
}

void Scheduler::refuse(const std::string& identity, const std::string& reason,
                       const std::string& who, const std::string& kind) {
  // Every message of a refused peer gets the answer; the log says it once per connection.
  if (refused_.insert(identity).second) {
    ++summary_.workers_refused;
    say_limited("refused: " + (kind.empty() ? reason : kind),
                "coordinator: refused worker " + who + ": " + reason);
  }
  proto::send(socket_, proto::Refuse{reason}, identity);
}

void Scheduler::tell(Worker& worker, const std::optional<proto::Lease>& lease,
                     const std::string& error) {
  const auto now = Clock::now();
  if (now - worker.told_at < kTellEvery) {
    ++worker.untold;
    return;
  }
  std::string text = error;
  if (worker.untold > 0) {
    text += " (and " + std::to_string(worker.untold) + " more refusal(s) since the last ERROR)";
  }
  worker.told_at = now;
  worker.untold = 0;
  if (proto::send(socket_, proto::Error{lease, text}, worker.identity) ==
      proto::SendStatus::unreachable) {
    unreachable_.push_back(worker.identity);
  }
}

std::string Scheduler::ready_problem(const std::string& identity, const proto::Ready& ready) {
  if (ready.sim_version != sim::kSimVersion) {
    return "the worker's simulator version " + std::to_string(ready.sim_version) +
           " differs from this search's sim_version " + std::to_string(sim::kSimVersion) +
           "; run a worker built from the same release as the coordinator";
  }
  // The name is the worker's identity in the store (workers, results.worker, leases).
  if (ready.worker.empty()) {
    return "the worker sent an empty name; a worker needs a name (--name), its identity in the "
           "results";
  }
  for (char c : ready.worker) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      return "the worker name holds a control character; give it a printable --name";
    }
  }
  for (const auto& [other_identity, other] : workers_) {
    if (other_identity == identity || other.name != ready.worker) continue;
    if (!ready.instance.empty() && ready.instance == other.instance) continue;  // reconnecting
    return "a worker named " + ready.worker + " is already connected (from host " + other.host +
           "); give every worker its own --name";
  }
  return {};
}

void Scheduler::on_ready(const std::string& identity, const proto::Ready& ready) {
  const std::string who = ready.worker + " (" + ready.host + ")";
  const std::string problem = ready_problem(identity, ready);
  if (!problem.empty()) {
    // Names differ from one refusal to the next; their lines are limited as one kind.
    const bool name_taken = problem.rfind("a worker named ", 0) == 0;
    refuse(identity, problem, who, name_taken ? "name taken" : std::string());
    return;
  }
  const bool again = workers_.count(identity) > 0;
  if (again) {
    // Registering again on the same connection: what it held is no longer being run for us.
    Worker& old = workers_[identity];
    for (int64_t job : std::vector<int64_t>(old.leases)) {
      release_lease(old, job);
      slots_[static_cast<size_t>(job)].state = JobState::pending;
      pending_.push_front(job);
      writer_->update(JobUpdate{JobUpdate::release, job, {}});
    }
    workers_.erase(identity);
  }
  Worker w;
  w.identity = identity;
  w.name = ready.worker;
  w.host = ready.host;
  w.instance = ready.instance;
  w.threads = ready.threads;
  w.last_seen = Clock::now();
  // The same worker process on a new connection (it lost the old one before we noticed): its
  // jobs are still running there, so their leases move to the new connection.
  std::string moved_from;
  if (!ready.instance.empty()) {
    for (auto& [other_identity, other] : workers_) {
      if (other_identity != identity && other.name == ready.worker &&
          other.instance == ready.instance) {
        moved_from = other_identity;
        break;
      }
    }
  }
  if (!moved_from.empty()) {
    Worker& old = workers_[moved_from];
    for (int64_t job : old.leases) slots_[static_cast<size_t>(job)].holder = identity;
    w.leases = std::move(old.leases);
    workers_.erase(moved_from);
    say("coordinator: worker " + who + " registered again on a new connection, keeping " +
        std::to_string(w.leases.size()) + " job(s)");
  }
  workers_[identity] = w;
  ++summary_.workers_seen;
  writer_->worker(
      WorkerSeen{w.name, w.host, w.threads, ready.sim_version, proto::kProtocolVersion, 0});
  proto::send(socket_, proto::Welcome{spec_.name, options_.heartbeat_ms}, identity);
  // A flood of registrations (many connections, or READY repeated on one) is not a flood of lines.
  if (!again && moved_from.empty()) {
    say_limited("joined",
                "coordinator: worker " + who + " joined with " +
                    count_text(w.threads, "thread", "threads") + "; " +
                    std::to_string(workers_.size()) + " live",
                20);
  }
}

void Scheduler::on_result(Worker& worker, const proto::Result& r) {
  if (!live(worker, r.lease)) {
    drop_late(worker.name, r.lease, "result");
    return;
  }
  const int64_t job = r.lease.job;
  ResultRecord record;
  record.job_id = job;
  record.run = proto::from_wire(r);
  record.wall_seconds = r.wall_seconds;
  record.worker = worker.name;
  record.worker_host = worker.host;
  release_lease(worker, job);
  // Checked at the door: the store only ever sees results the simulator could have produced.
  const std::string invalid = check_result(spec_, jobs_[static_cast<size_t>(job)], r);
  if (!invalid.empty()) {
    ++summary_.invalid;
    const std::string error = "worker " + worker.name + " returned an invalid result: " + invalid;
    say_limited("invalid",
                "coordinator: refused the result for job " + std::to_string(job) + ": " + error);
    tell(worker, r.lease, "the result for job " + std::to_string(job) + " was refused: " + invalid);
    attempt_failed(job, error);
    return;
  }
  slots_[static_cast<size_t>(job)].state = JobState::done;
  ++summary_.done;
  ++summary_.results;
  const double cost = record.run.cost;
  writer_->result(std::move(record));
  if (method_) {
    if (auto step = method_->record(job, cost, static_cast<int64_t>(jobs_.size()))) {
      add_step(std::move(*step));
    }
  }
}

void Scheduler::on_error(Worker& worker, const proto::Error& e) {
  if (!e.lease) {
    ++summary_.malformed;
    say_limited("malformed",
                "coordinator: ignored a malformed message: ERROR lacks the field "
                "'lease' (from worker " +
                    worker.name + ")");
    tell(worker, std::nullopt, "ERROR lacks the field 'lease'");
    return;
  }
  if (!live(worker, *e.lease)) {
    drop_late(worker.name, *e.lease, "error report");
    return;
  }
  release_lease(worker, e.lease->job);
  attempt_failed(e.lease->job, e.error);
}

void Scheduler::on_bye(Worker& worker, const proto::Bye& bye) {
  // Whatever it still holds, returned or not, will not be reported: back to the queue, no
  // attempt counted (it left on purpose).
  (void)bye;
  const size_t held = worker.leases.size();
  for (int64_t job : std::vector<int64_t>(worker.leases)) {
    release_lease(worker, job);
    slots_[static_cast<size_t>(job)].state = JobState::pending;
    pending_.push_front(job);
    writer_->update(JobUpdate{JobUpdate::release, job, {}});
  }
  const std::string name = worker.name;
  workers_.erase(worker.identity);
  say("coordinator: worker " + name + " left" +
      (held ? ", handing back " + std::to_string(held) + " job(s)" : std::string()) + "; " +
      std::to_string(workers_.size()) + " live");
}

void Scheduler::handle(const proto::Envelope& envelope) {
  const std::string& identity = envelope.identity;
  proto::Message message;
  try {
    message = proto::decode(envelope.frames);
  } catch (const proto::DecodeError& e) {
    if (e.kind() == proto::DecodeError::Kind::protocol_mismatch) {
      lose_worker(identity, "changed protocol");
      refuse(identity,
             "the worker speaks protocol version " + std::to_string(e.peer_protocol()) +
                 " and this coordinator speaks protocol version " +
                 std::to_string(proto::kProtocolVersion) +
                 "; run a worker built from the same release as the coordinator (the versions "
                 "are in docs/protocol.md)",
             "of protocol " + std::to_string(e.peer_protocol()));
    } else {
      ++summary_.malformed;
      auto it = workers_.find(identity);
      say_limited(
          "malformed",
          std::string("coordinator: ignored a malformed message: ") + e.what() +
              (it == workers_.end() ? std::string() : " (from worker " + it->second.name + ")"));
      // A registered worker learns what was wrong; strangers learn nothing.
      if (it != workers_.end()) tell(it->second, std::nullopt, e.what());
    }
    return;
  }
  if (const auto* ready = std::get_if<proto::Ready>(&message)) {
    on_ready(identity, *ready);
    return;
  }
  auto it = workers_.find(identity);
  if (it == workers_.end()) {
    // Declared dead, or registered with a coordinator that has since restarted.
    if (const auto* r = std::get_if<proto::Result>(&message)) {
      drop_late("an unregistered worker", r->lease, "result");
    } else if (const auto* e = std::get_if<proto::Error>(&message); e && e->lease) {
      drop_late("an unregistered worker", *e->lease, "error report");
    }
    if (!std::holds_alternative<proto::Bye>(message)) {
      proto::send(socket_, proto::Reconnect{"this coordinator does not know the worker"}, identity);
    }
    return;
  }
  Worker& worker = it->second;
  worker.last_seen = Clock::now();
  if (const auto* request = std::get_if<proto::Request>(&message)) {
    const int room = worker.threads - static_cast<int>(worker.leases.size());
    worker.credit = std::clamp(worker.credit + request->credit, 0, std::max(room, 0));
  } else if (const auto* result = std::get_if<proto::Result>(&message)) {
    on_result(worker, *result);
  } else if (const auto* error = std::get_if<proto::Error>(&message)) {
    on_error(worker, *error);
  } else if (const auto* bye = std::get_if<proto::Bye>(&message)) {
    on_bye(worker, *bye);
  } else if (!std::holds_alternative<proto::Heartbeat>(message)) {
    // WELCOME, REFUSE, JOB, RECONNECT, DONE: messages only a coordinator sends.
    ++summary_.malformed;
    const std::string what = std::string(proto::type_name(message)) +
                             " is a message of the coordinator, not of a worker";
    say_limited("malformed", "coordinator: ignored a malformed message: " + what +
                                 " (from worker " + worker.name + ")");
    tell(worker, std::nullopt, what);
  }
  // HEARTBEAT: last_seen is all it changes.
}

void Scheduler::dispatch() {
  if (pending_.empty()) return;
  for (auto& [identity, w] : workers_) {
    while (w.credit > 0 && !pending_.empty()) {
      const int64_t job = pending_.front();
      Slot& slot = slots_[static_cast<size_t>(job)];
      if (slot.state != JobState::pending) {  // stale queue entry
        pending_.pop_front();
        continue;
      }
      const Job& j = jobs_[static_cast<size_t>(job)];
      proto::Job message;
      if (++next_token_ > proto::kMaxExactInteger) next_token_ = 1;
      message.lease = proto::Lease{job, next_token_};
      message.seed = j.seed;
      message.scenario = job_scenario_json(spec_, j.values);
      message.series_every = spec_.series_every;
      const proto::SendStatus status = proto::send(socket_, message, identity);
      if (status == proto::SendStatus::unreachable) {
        unreachable_.push_back(identity);
        break;
      }
      if (status == proto::SendStatus::would_block) break;
      pending_.pop_front();
      slot.state = JobState::leased;
      slot.token = message.lease.token;
      slot.holder = identity;
      w.leases.push_back(job);
      --w.credit;
      ++summary_.dispatched;
      writer_->update(JobUpdate{JobUpdate::lease, job, w.name});
      if (options_.verbose) say("coordinator: job " + std::to_string(job) + " -> " + w.name);
    }
    if (pending_.empty()) break;
  }
}

void Scheduler::heartbeat(Clock::time_point now) {
  for (auto& [identity, w] : workers_) {
    if (proto::send(socket_, proto::Heartbeat{}, identity) == proto::SendStatus::unreachable) {
      unreachable_.push_back(identity);
    }
  }
  std::vector<std::string> silent;
  for (const auto& [identity, w] : workers_) {
    if (now - w.last_seen > liveness()) silent.push_back(identity);
  }
  for (const std::string& identity : silent) {
    const auto seconds = std::chrono::duration<double>(now - workers_[identity].last_seen).count();
    std::ostringstream why;
    why.precision(1);
    why << std::fixed << "went silent (" << seconds << " s)";
    lose_worker(identity, why.str());
  }
}

void Scheduler::send_done() {
  // Give DONE a moment to leave when the socket closes.
  socket_.set(zmq::sockopt::linger, 1000);
  for (const auto& [identity, w] : workers_) {
    proto::send(socket_, proto::Done{"search " + spec_.name + " is finished"}, identity);
  }
}

// One poll loop: read what arrived, hand out jobs, keep the clocks (heartbeats, lost workers,
// worker sightings), show progress; then stop and say what the file holds.
Summary Scheduler::run(const std::atomic<int>& stop_requests) {
  const auto start = Clock::now();
  Clock::time_point next_heartbeat = start + milliseconds(options_.heartbeat_ms);
  Clock::time_point next_seen = start + kWorkersSeenEvery;
  bool interrupted = false;
  progress_.tick(progress_state(), true);

  while (!finished()) {
    if (stop_requests.load() > 0) {
      interrupted = true;
      break;
    }
    if (auto error = writer_->error()) {
      say("coordinator: " + *error);
      summary_.exit_code = kExitError;
      break;
    }
    if (!receive(next_heartbeat)) continue;  // a signal interrupted the poll: look again
    dispatch();
    keep_time(next_heartbeat, next_seen);
    if (options_.progress != ProgressMode::none) progress_.tick(progress_state());
  }

  stop(interrupted);
  summarise(start, interrupted);
  return summary_;
}

bool Scheduler::receive(Clock::time_point next_heartbeat) {
  const auto wait = std::clamp<int64_t>(
      std::chrono::duration_cast<milliseconds>(next_heartbeat - Clock::now()).count(), 0, 100);
  zmq_pollitem_t items[] = {{socket_.handle(), 0, ZMQ_POLLIN, 0}};
  if (zmq_poll(items, 1, static_cast<long>(wait)) < 0) {
    if (zmq_errno() == EINTR) return false;
    throw zmq::error_t();
  }
  if (items[0].revents & ZMQ_POLLIN) {
    proto::Envelope envelope;
    for (int i = 0; i < kMaxMessagesPerPass && proto::receive(socket_, true, envelope); ++i) {
      handle(envelope);
    }
  }
  return true;
}

void Scheduler::keep_time(Clock::time_point& next_heartbeat, Clock::time_point& next_seen) {
  const auto now = Clock::now();
  if (now >= next_heartbeat) {
    next_heartbeat = now + milliseconds(options_.heartbeat_ms);
    heartbeat(now);
  }
  for (const std::string& identity : unreachable_) lose_worker(identity, "disconnected");
  unreachable_.clear();
  if (now >= next_seen) {
    next_seen = now + kWorkersSeenEvery;
    for (const auto& [identity, w] : workers_) {
      writer_->worker(
          WorkerSeen{w.name, w.host, w.threads, sim::kSimVersion, proto::kProtocolVersion, 0});
    }
  }
}

void Scheduler::stop(bool interrupted) {
  if (finished()) send_done();
  if (interrupted) {
    int64_t in_flight = 0;
    for (const auto& [identity, w] : workers_) in_flight += static_cast<int64_t>(w.leases.size());
    say("coordinator: stopping on a signal: no more jobs handed out; " + std::to_string(in_flight) +
        " job(s) in flight will run again on resume");
  }
  if (options_.progress != ProgressMode::none) progress_.tick(progress_state(), true);
  progress_.finish();
  if (auto error = writer_->finish()) {
    if (summary_.exit_code != kExitError) log_ << "coordinator: " << *error << std::endl;
    summary_.exit_code = kExitError;
  }
}

void Scheduler::summarise(Clock::time_point start, bool interrupted) {
  // Say what the file holds: after a failed commit, results accepted in memory were not stored.
  summary_.done = done_at_open_ + writer_->results_committed();
  summary_.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (summary_.exit_code == kExitDone) {
    summary_.exit_code = interrupted           ? kExitInterrupted
                         : summary_.failed > 0 ? kExitJobsFailed
                                               : kExitDone;
  }

  std::ostringstream line;
  const char* ending = interrupted                        ? " interrupted"
                       : summary_.exit_code == kExitError ? " stopped"
                                                          : " finished";
  line << "coordinator: search " << spec_.name << ending << ": " << summary_.done << "/"
       << summary_.total << " done, " << summary_.failed << " failed; this run dispatched "
       << summary_.dispatched << " job(s), accepted " << summary_.results << " result(s), dropped "
       << summary_.late_dropped << " late or duplicate result(s), refused "
       << summary_.workers_refused << " worker(s), lost " << summary_.workers_lost
       << " worker(s), in " << duration_text(summary_.seconds);
  log_ << line.str() << std::endl;
  if (summary_.failed > 0 && !interrupted) {
    log_ << "coordinator: " << summary_.failed
         << " job(s) failed for good; `swarmgrid retry --db FILE` puts them back in the queue"
         << std::endl;
  }
}

}  // namespace

std::string plaintext_bind_refusal(const std::string& endpoint, bool curve, bool insecure) {
  if (curve || insecure || proto::local_endpoint(endpoint)) return {};
  return "refusing to listen on " + endpoint +
         " without encryption, since anyone who can reach it could join the search: create "
         "keys with `swarmgrid keygen --out DIR` and pass --curve-secret FILE.key_secret and "
         "--allow DIR (workers pass --curve-secret and --coordinator-key), or pass --insecure "
         "to accept the risk.";
}

zmq::socket_t listen(zmq::context_t& context, const std::string& endpoint,
                     const proto::CurvePair* curve) {
  zmq::socket_t socket(context, zmq::socket_type::router);
  if (curve) {
    socket.set(zmq::sockopt::curve_server, 1);
    // z85 with its terminator (41 bytes), which libzmq decodes itself.
    if (zmq_setsockopt(socket.handle(), ZMQ_CURVE_SECRETKEY, curve->secret_key.c_str(),
                       curve->secret_key.size() + 1) != 0) {
      throw std::invalid_argument("the coordinator's CURVE secret key was refused by libzmq.");
    }
    socket.set(zmq::sockopt::zap_domain, "swarmgrid");
  }
  // A job sent to a worker that is gone fails at once instead of vanishing.
  socket.set(zmq::sockopt::router_mandatory, 1);
  socket.set(zmq::sockopt::linger, 0);
  // libzmq drops a peer that sends a message larger than any the protocol allows.
  socket.set(zmq::sockopt::maxmsgsize, static_cast<int64_t>(2 * proto::kMaxBodyBytes));
  // libzmq binds IPv6 addresses only with ZMQ_IPV6 on.
  if (proto::ipv6_endpoint(endpoint)) socket.set(zmq::sockopt::ipv6, 1);
  try {
    socket.bind(proto::bindable_endpoint(endpoint));
  } catch (const zmq::error_t& e) {
    throw std::invalid_argument("cannot listen on " + endpoint + ": " + e.what() + ".");
  }
  return socket;
}

std::string bound_endpoint(zmq::socket_t& socket) {
  return socket.get(zmq::sockopt::last_endpoint);
}

Summary run(Store store, zmq::socket_t router, const Options& options,
            const std::atomic<int>& stop_requests, std::ostream& log) {
  Scheduler scheduler(std::move(store), std::move(router), options, log);
  return scheduler.run(stop_requests);
}

}  // namespace swarmgrid::coordinator
