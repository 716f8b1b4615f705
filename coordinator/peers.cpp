// What the scheduler does with each message of a worker: READY (registration or refusal),
// RESULT (checked at the door, then stored), ERROR, BYE, and the lease bookkeeping they share.

#include <algorithm>
#include <stdexcept>

#include "coordinator/result_check.h"
#include "coordinator/scheduler.h"
#include "proto/sim_result.h"
#include "sim/version.h"

namespace swarmgrid::coordinator::detail {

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

}  // namespace swarmgrid::coordinator::detail
