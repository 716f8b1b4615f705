// The scheduler's loop: hand out jobs on credit, heartbeats and lost workers, the stop on a
// signal or at the end, and the summary of the run.

#include "coordinator/scheduler.h"

#include <algorithm>
#include <stdexcept>

#include "sim/version.h"

namespace swarmgrid::coordinator {
namespace detail {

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

}  // namespace detail

Summary run(Store store, zmq::socket_t router, const Options& options,
            const std::atomic<int>& stop_requests, std::ostream& log) {
  detail::Scheduler scheduler(std::move(store), std::move(router), options, log);
  return scheduler.run(stop_requests);
}

}  // namespace swarmgrid::coordinator
