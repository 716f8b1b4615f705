#include "worker/worker.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <iomanip>
#include <memory>
#include <optional>
#include <ostream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <type_traits>

#include "common/text.h"
#include "proto/endpoint.h"
#include "proto/sim_result.h"
#include "proto/wire.h"
#include "search/scenario_json.h"
#include "sim/run.h"
#include "sim/version.h"
#include "worker/pool.h"

namespace swarmgrid::worker {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

std::string host_name() {
  char buffer[256] = {};
  if (::gethostname(buffer, sizeof buffer - 1) != 0) return "unknown";
  return buffer;
}

std::string seconds_text(double seconds) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(seconds < 10 ? 1 : 0) << seconds << " s";
  return out.str();
}

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// Appends one line with a single write(2): O_APPEND keeps lines of concurrent writers whole.
void append_line(const std::string& path, const std::string& line) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) return;
  [[maybe_unused]] const ssize_t n = ::write(fd, line.data(), line.size());
  ::close(fd);
}

// The socket side of one worker: the state machine of the Paranoid Pirate worker.
class Session {
 public:
  Session(const Options& options, zmq::context_t& context, std::ostream& log, Pool& pool,
          int threads)
      : options_(options),
        context_(context),
        log_(log),
        pool_(pool),
        threads_(threads),
        interval_ms_(options.heartbeat_ms),
        backoff_ms_(options.backoff_initial_ms),
        rng_(std::random_device{}()) {
    name_ = options.name.empty() ? host_name() + "/" + std::to_string(::getpid()) : options.name;
    // One per process run, kept across reconnects (READY's instance).
    std::ostringstream instance;
    instance << std::hex << std::setw(16) << std::setfill('0') << rng_();
    instance_ = instance.str();
    last_contact_ = Clock::now();
    reconnect_at_ = last_contact_;  // connect at once
  }

  int loop(const std::atomic<int>& stop_requests);

 private:
  enum class State { disconnected, registering, connected };

  void connect();
  void drop_socket();
  // Liveness ran out (or never started): schedule the next attempt. False when patience is
  // exhausted.
  bool schedule_retry(const std::string& why);
  // The steps of one turn of loop(); each returns an exit code when the worker must stop.
  std::optional<int> check_stop(int stop_requests);
  std::optional<int> run_timers(Clock::time_point now);
  bool poll(Clock::time_point now, bool& pool_ready, bool& socket_ready);
  void collect_finished();
  std::optional<int> read_socket();
  void handle(const proto::Message& message, int& exit_code);
  void send(const proto::Message& message);
  void flush(bool allow_requests);
  milliseconds liveness() const { return milliseconds(interval_ms_ * proto::kLiveness); }

  const Options& options_;
  zmq::context_t& context_;
  std::ostream& log_;
  Pool& pool_;
  const int threads_;
  std::string name_;
  std::string instance_;

  std::unique_ptr<zmq::socket_t> socket_;
  State state_ = State::disconnected;
  int64_t interval_ms_;
  int64_t backoff_ms_;
  int retries_ = 0;
  std::mt19937_64 rng_;
  Clock::time_point last_contact_;  // last message from any coordinator (patience)
  Clock::time_point last_heard_;    // last message on the current socket (liveness)
  Clock::time_point last_sent_;
  Clock::time_point reconnect_at_;

  std::vector<proto::Lease> running_;   // leases submitted to the pool, not yet reported
  std::vector<proto::Message> outbox_;  // outcomes waiting for a registered connection
  int requested_ = 0;                   // credit asked for and not yet used by a JOB
  bool stopping_ = false;
};

void Session::connect() {
  socket_ = std::make_unique<zmq::socket_t>(context_, zmq::socket_type::dealer);
  socket_->set(zmq::sockopt::linger, 0);
  socket_->set(zmq::sockopt::maxmsgsize, static_cast<int64_t>(2 * proto::kMaxBodyBytes));
  if (proto::ipv6_endpoint(options_.endpoint)) socket_->set(zmq::sockopt::ipv6, 1);
  if (!options_.coordinator_key.empty()) {
    // z85 keys with their terminators (41 bytes), which libzmq decodes itself.
    const auto key = [this](int option, const std::string& z85) {
      if (zmq_setsockopt(socket_->handle(), option, z85.c_str(), z85.size() + 1) != 0) {
        throw std::invalid_argument("libzmq refused a CURVE key of this worker.");
      }
    };
    key(ZMQ_CURVE_SERVERKEY, options_.coordinator_key);
    key(ZMQ_CURVE_PUBLICKEY, options_.curve.public_key);
    key(ZMQ_CURVE_SECRETKEY, options_.curve.secret_key);
  }
  try {
    socket_->connect(options_.endpoint);
  } catch (const zmq::error_t& e) {
    // A well-formed endpoint libzmq still refuses, e.g. a host name it cannot parse.
    throw std::invalid_argument("cannot connect to " + options_.endpoint + ": " + e.what() + ".");
  }
  proto::Ready ready;
  ready.sim_version = options_.sim_version >= 0 ? options_.sim_version : sim::kSimVersion;
  ready.host = host_name();
  ready.worker = name_;
  ready.threads = threads_;
  ready.instance = instance_;
  state_ = State::registering;
  last_heard_ = Clock::now();
  requested_ = 0;
  send(ready);
}

void Session::drop_socket() {
  socket_.reset();
  state_ = State::disconnected;
  requested_ = 0;
}

bool Session::schedule_retry(const std::string& why) {
  drop_socket();
  const auto now = Clock::now();
  const double without = seconds_between(last_contact_, now);
  const double patience = std::chrono::duration<double>(options_.patience).count();
  if (without >= patience) {
    log_ << "worker: giving up: no coordinator at " << options_.endpoint << " for "
         << seconds_text(without) << " (--patience " << seconds_text(patience) << ")" << std::endl;
    return false;
  }
  std::uniform_real_distribution<double> jitter(0.75, 1.25);
  double delay_ms = std::min<double>(static_cast<double>(backoff_ms_) * jitter(rng_),
                                     static_cast<double>(kBackoffMaxMs));
  delay_ms = std::min(delay_ms, (patience - without) * 1000.0);
  backoff_ms_ = std::min(backoff_ms_ * 2, kBackoffMaxMs);
  ++retries_;
  log_ << "worker: " << why << "; retry " << retries_ << " in " << seconds_text(delay_ms / 1000.0)
       << " (giving up after " << seconds_text(patience) << " without a coordinator)" << std::endl;
  reconnect_at_ = now + milliseconds(static_cast<int64_t>(delay_ms));
  return true;
}

void Session::send(const proto::Message& message) {
  if (!socket_) return;
  const int protocol = options_.protocol_version;
  if (proto::send(*socket_, message, {}, protocol) == proto::SendStatus::sent) {
    last_sent_ = Clock::now();
  }
}

// Reports finished jobs and asks for as many new ones as there are free threads.
void Session::flush(bool allow_requests) {
  if (state_ != State::connected) return;
  for (const proto::Message& m : outbox_) send(m);
  outbox_.clear();
  if (!allow_requests || stopping_) return;
  const int free = threads_ - static_cast<int>(running_.size()) - requested_;
  if (free > 0) {
    send(proto::Request{free});
    requested_ += free;
  }
}

void Session::handle(const proto::Message& message, int& exit_code) {
  if (const auto* welcome = std::get_if<proto::Welcome>(&message)) {
    if (state_ != State::connected) {
      log_ << "worker: " << name_ << " registered with the coordinator at " << options_.endpoint
           << " (search " << welcome->search << ", " << count_text(threads_, "thread", "threads")
           << ")" << std::endl;
    }
    state_ = State::connected;
    interval_ms_ = welcome->heartbeat_ms;
    backoff_ms_ = options_.backoff_initial_ms;
    retries_ = 0;
    requested_ = 0;
  } else if (const auto* refuse = std::get_if<proto::Refuse>(&message)) {
    log_ << "worker: the coordinator at " << options_.endpoint
         << " refused this worker: " << refuse->reason << std::endl;
    exit_code = kExitRefused;
  } else if (const auto* job = std::get_if<proto::Job>(&message)) {
    if (requested_ > 0) --requested_;
    running_.push_back(job->lease);
    pool_.submit(*job);
  } else if (const auto* reconnect = std::get_if<proto::Reconnect>(&message)) {
    log_ << "worker: the coordinator asks to register again (" << reconnect->reason << ")"
         << std::endl;
    drop_socket();
    connect();
  } else if (const auto* error = std::get_if<proto::Error>(&message)) {
    // The coordinator refused something this worker sent: say so, and keep working.
    log_ << "worker: the coordinator refused "
         << (error->lease ? "the outcome of job " + std::to_string(error->lease->job)
                          : std::string("a message"))
         << ": " << error->error << std::endl;
  } else if (const auto* done = std::get_if<proto::Done>(&message)) {
    log_ << "worker: the search is finished (" << done->reason << "); exiting" << std::endl;
    exit_code = kExitDone;
  }
  // HEARTBEAT: being heard is all it says.
}

// Two stop requests: hand the running jobs back in BYE and leave at once. One: take no more
// jobs, and leave once the running ones are reported.
std::optional<int> Session::check_stop(int stops) {
  if (stops >= 2) {
    if (state_ == State::connected) {
      send(proto::Bye{running_});
      socket_->set(zmq::sockopt::linger, 1000);
    }
    log_ << "worker: stopping now, handing back " << running_.size() << " job(s)" << std::endl;
    pool_.abandon();
    return kExitDone;
  }
  if (stops == 1 && !stopping_) {
    stopping_ = true;
    log_ << "worker: stopping: finishing " << running_.size() << " job(s) in flight" << std::endl;
  }
  if (stopping_ && running_.empty() && (outbox_.empty() || state_ == State::disconnected)) {
    if (state_ == State::connected) {
      send(proto::Bye{});
      socket_->set(zmq::sockopt::linger, 1000);
    }
    log_ << "worker: stopped" << std::endl;
    return kExitDone;
  }
  return std::nullopt;
}

// Patience, reconnect, liveness, heartbeat. Not registered and nothing heard from any
// coordinator for --patience: give up now, without waiting out a liveness period.
std::optional<int> Session::run_timers(Clock::time_point now) {
  if (state_ != State::connected && now - last_contact_ >= options_.patience) {
    drop_socket();
    log_ << "worker: giving up: no coordinator at " << options_.endpoint << " for "
         << seconds_text(seconds_between(last_contact_, now)) << " (--patience "
         << seconds_text(std::chrono::duration<double>(options_.patience).count()) << ")"
         << std::endl;
    return kExitNoCoordinator;
  }
  if (state_ == State::disconnected && now >= reconnect_at_) connect();
  if (state_ != State::disconnected && now - last_heard_ > liveness()) {
    std::string why = state_ == State::registering
                          ? "no reply from the coordinator at " + options_.endpoint
                          : "lost the coordinator at " + options_.endpoint;
    why += " (silent for " + seconds_text(seconds_between(last_heard_, now)) + ")";
    if (!schedule_retry(why)) return kExitNoCoordinator;
  }
  if (state_ != State::disconnected && now - last_sent_ >= milliseconds(interval_ms_)) {
    send(proto::Heartbeat{});
  }
  return std::nullopt;
}

// Waits for the pool's wake-up pipe or the socket, at most 100 ms (the stop flag is looked at
// this often), until the next reconnect, or until patience runs out while unregistered. False when
// interrupted by a signal.
bool Session::poll(Clock::time_point now, bool& pool_ready, bool& socket_ready) {
  zmq_pollitem_t items[2] = {{nullptr, pool_.wake_fd(), ZMQ_POLLIN, 0},
                             {nullptr, 0, ZMQ_POLLIN, 0}};
  int count = 1;
  if (socket_) {
    items[1].socket = socket_->handle();
    count = 2;
  }
  auto next = now + milliseconds(100);
  if (state_ == State::disconnected) next = std::min(next, reconnect_at_);
  if (state_ != State::connected) {
    next = std::min(next,
                    last_contact_ + std::chrono::duration_cast<Clock::duration>(options_.patience));
  }
  const auto wait = std::chrono::duration_cast<milliseconds>(next - now).count();
  if (zmq_poll(items, count, static_cast<long>(std::max<int64_t>(wait, 0))) < 0) {
    if (zmq_errno() == EINTR) return false;
    throw zmq::error_t();
  }
  pool_ready = (items[0].revents & ZMQ_POLLIN) != 0;
  socket_ready = count == 2 && (items[1].revents & ZMQ_POLLIN) != 0;
  return true;
}

// Finished jobs leave the running list and wait in the outbox.
void Session::collect_finished() {
  pool_.drain();
  for (proto::Message& outcome : pool_.take_finished()) {
    const proto::Lease lease = std::visit(
        [](const auto& m) -> proto::Lease {
          if constexpr (std::is_same_v<std::decay_t<decltype(m)>, proto::Error>) {
            return m.lease.value_or(proto::Lease{});
          } else if constexpr (requires { m.lease; }) {
            return m.lease;
          } else {
            return {};
          }
        },
        outcome);
    std::erase(running_, lease);
    outbox_.push_back(std::move(outcome));
  }
}

// Every waiting message from the coordinator; a malformed one is logged and ignored, another
// protocol version ends the worker.
std::optional<int> Session::read_socket() {
  proto::Envelope envelope;
  int exit_code = -1;
  while (socket_ && proto::receive(*socket_, false, envelope)) {
    last_heard_ = last_contact_ = Clock::now();
    try {
      handle(proto::decode(envelope.frames), exit_code);
    } catch (const proto::DecodeError& e) {
      if (e.kind() == proto::DecodeError::Kind::protocol_mismatch) {
        log_ << "worker: the coordinator at " << options_.endpoint << " speaks protocol "
             << e.peer_protocol() << ", this worker " << proto::kProtocolVersion << "; exiting"
             << std::endl;
        return kExitRefused;
      }
      log_ << "worker: ignored a malformed message: " << e.what() << std::endl;
    }
    if (exit_code >= 0) return exit_code;
  }
  return std::nullopt;
}

int Session::loop(const std::atomic<int>& stop_requests) {
  while (true) {
    const auto now = Clock::now();
    if (const auto code = check_stop(stop_requests.load())) return *code;
    if (const auto code = run_timers(now)) return *code;
    bool pool_ready = false, socket_ready = false;
    if (!poll(now, pool_ready, socket_ready)) continue;
    if (pool_ready) collect_finished();
    if (socket_ready) {
      if (const auto code = read_socket()) return *code;
    }
    flush(true);
  }
}

}  // namespace

proto::Result simulate_job(const proto::Job& job) {
  const sim::Scenario scenario = scenario_from_json(job.scenario);
  sim::RunOptions run_options;
  run_options.series_every = job.series_every;
  const auto start = Clock::now();
  const sim::RunResult run = sim::run(scenario, job.seed, run_options);
  const double wall_seconds = seconds_between(start, Clock::now());
  // JSON has no NaN or infinity: say so instead of sending an unreadable message.
  if (!sim::non_finite_metric(run).empty()) {
    throw std::runtime_error("the simulation produced a non-finite metric");
  }
  return proto::to_wire(run, job.lease, wall_seconds);
}

int run(const Options& options, zmq::context_t& context, const std::atomic<int>& stop_requests,
        std::ostream& log, const Runner& runner) {
  int threads = options.threads;
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  // The pool's runner adds the test knobs; it captures copies (abandoned threads outlive us).
  Runner wrapped = [runner, delay = options.job_delay_ms, job_log = options.job_log,
                    verbose = options.verbose, &log](const proto::Job& job) {
    if (!job_log.empty()) {
      append_line(job_log, std::to_string(job.lease.job) + " " + std::to_string(job.seed) + "\n");
    }
    if (delay > 0) std::this_thread::sleep_for(milliseconds(delay));
    proto::Result r = runner(job);
    if (verbose) {
      std::ostringstream line;
      line << "worker: job " << job.lease.job << " seed " << job.seed << " cost " << r.cost << "\n";
      log << line.str() << std::flush;
    }
    return r;
  };
  Pool pool(threads, wrapped);
  Session session(options, context, log, pool, threads);
  return session.loop(stop_requests);
}

}  // namespace swarmgrid::worker
