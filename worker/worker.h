#pragma once

// The stateless worker (docs/design.md, "Coordinator and workers"): connects a DEALER to the
// coordinator, registers, keeps exactly `threads` jobs in flight on a pool of simulation threads
// (off the socket thread), and reports each result. One poll loop on the socket thread watches the
// socket, the pool's wake-up pipe and the timers (heartbeat, liveness, reconnect).
//
// If the coordinator goes silent for kLiveness heartbeat intervals the worker drops the socket
// and reconnects with exponential backoff (1 s -> 32 s, with jitter), saying so on each retry;
// after `patience` without hearing any coordinator it gives up (kExitNoCoordinator); while not
// registered it gives up as soon as `patience` has passed, even within a liveness period.

#include <atomic>
#include <chrono>
#include <functional>
#include <iosfwd>
#include <string>
#include <zmq.hpp>

#include "proto/curve.h"
#include "proto/messages.h"
#include "worker/pool.h"

namespace swarmgrid::worker {

// Exit codes of `swarmgrid worker`.
inline constexpr int kExitDone = 0;           // the search finished, or stopped by a signal
inline constexpr int kExitNoCoordinator = 3;  // patience ran out without a coordinator
inline constexpr int kExitRefused = 4;        // the coordinator refused this worker

// Reconnect backoff (Paranoid Pirate): the first retry after kBackoffInitialMs, doubling up to
// kBackoffMaxMs; each delay is jittered by ±25 % so restarted workers do not stampede.
inline constexpr int64_t kBackoffInitialMs = 1000;
inline constexpr int64_t kBackoffMaxMs = 32000;

struct Options {
  std::string endpoint;  // e.g. tcp://127.0.0.1:5555, ipc:///tmp/x.sock, inproc://run
  int threads = 0;       // simulation threads; 0: every core
  std::chrono::milliseconds patience = std::chrono::minutes(10);
  std::string name;  // the worker's identity in the store and the log; default "host/pid"
  // CURVE (both or neither): this worker's key pair and the coordinator's public key (z85).
  proto::CurvePair curve;
  std::string coordinator_key;

  // Test knobs (hidden flags of `swarmgrid worker`, see cli/worker_command.cpp).
  int64_t heartbeat_ms = proto::kHeartbeatIntervalMs;  // until WELCOME gives the coordinator's
  int64_t backoff_initial_ms = kBackoffInitialMs;
  int protocol_version = proto::kProtocolVersion;  // fake another protocol in READY
  int sim_version = -1;                            // fake another sim_version (-1: the real one)
  int64_t job_delay_ms = 0;  // sleep before each job, so tests can catch a job in flight
  std::string job_log;       // append "job seed" for each simulation run (counts executions)
  bool verbose = false;      // one log line per job
};

// The real runner: the job's scenario through scenario_from_json, then sim::run with the job's
// seed and series_every, exactly what `swarmgrid simulate` does, so results are bit-identical.
proto::Result simulate_job(const proto::Job& job);

// Runs until the search is done, the coordinator refuses us, patience runs out, or
// `stop_requests` becomes non-zero. One stop request: take no more jobs, finish the running
// ones and report them, say BYE, return kExitDone. Two: hand the running jobs back in BYE and
// return at once (their threads are left to finish on their own). Logs go to `log`.
int run(const Options& options, zmq::context_t& context, const std::atomic<int>& stop_requests,
        std::ostream& log, const Runner& runner = simulate_job);

}  // namespace swarmgrid::worker
