#pragma once

// The coordinator (docs/design.md, "Coordinator and workers"): a ROUTER socket, one poll loop, the
// job queue and its leases. Workers register with READY; the coordinator leases jobs against the
// credit each worker asks for, keeps leases alive by heartbeats (both ways, every interval),
// requeues the leases of a worker silent for kLiveness intervals, counts attempts, checks
// every result at the door (coordinator/result_check.h) and hands it to the store writer thread.
// The database is the state: a coordinator started on an existing file continues its search
// (Store::open_for_spec does the resume).

#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <zmq.hpp>

#include "proto/curve.h"
#include "proto/messages.h"
#include "store/store.h"

namespace swarmgrid::coordinator {

// Exit codes of `swarmgrid coordinator` (and `swarmgrid run`).
inline constexpr int kExitDone = 0;           // every job has its result
inline constexpr int kExitError = 1;          // the store could not be written
inline constexpr int kExitJobsFailed = 4;     // finished, but some jobs failed for good
inline constexpr int kExitInterrupted = 130;  // SIGINT/SIGTERM: flushed, resumable

inline constexpr const char* kDefaultBind = "tcp://127.0.0.1:5555";

enum class ProgressMode { automatic, bar, lines, none };

struct Options {
  std::string bind = kDefaultBind;  // tcp://host:port, ipc://path, inproc://name (for logs)
  int max_attempts = 3;             // must match the Store's StoreOptions::max_attempts
  ProgressMode progress = ProgressMode::automatic;  // bar on a terminal, lines otherwise
  int64_t progress_every_ms = 5000;                 // period of progress lines

  // Test knobs (hidden flags): the heartbeat interval; a worker is dead after kLiveness of them.
  int64_t heartbeat_ms = proto::kHeartbeatIntervalMs;
  bool verbose = false;  // one log line per lease
};

// What one run of the coordinator did (also printed as its last log line).
struct Summary {
  int64_t total = 0, done = 0, failed = 0;
  int64_t dispatched = 0;    // leases granted in this run
  int64_t results = 0;       // results accepted in this run
  int64_t late_dropped = 0;  // results for a lease that was no longer live (or unknown)
  int64_t invalid = 0;       // results refused by validation (counted as attempts)
  int64_t malformed = 0;     // messages that did not decode (dropped)
  int64_t workers_seen = 0, workers_refused = 0, workers_lost = 0;
  double seconds = 0;
  int exit_code = kExitDone;
};

// The coordinator's ROUTER (ZMQ_ROUTER_MANDATORY on), bound to `endpoint`. Throws
// std::invalid_argument with a sentence when it cannot bind. Done before the store is opened, so
// that a bad endpoint never touches the database.
// With `curve`, the socket is a CURVE server with that secret key, and libzmq asks the context's
// ZAP handler (coordinator/zap.h, started before this call) about every client.
// `tcp://localhost:PORT` binds 127.0.0.1; `tcp://[IPv6]:PORT` binds with ZMQ_IPV6 on.
zmq::socket_t listen(zmq::context_t& context, const std::string& endpoint,
                     const proto::CurvePair* curve = nullptr);

// The endpoint a socket from listen() is bound to, as libzmq reports it (ZMQ_LAST_ENDPOINT):
// with the port libzmq chose for a `*`.
std::string bound_endpoint(zmq::socket_t& socket);

// The sentence refusing to serve `endpoint` unencrypted, or empty when that is fine: only
// loopback and ipc/inproc endpoints may go without CURVE, unless `insecure` accepts the risk.
std::string plaintext_bind_refusal(const std::string& endpoint, bool curve, bool insecure);

// Runs the search held by `store` on a socket from listen() until every job is done or failed,
// or `stop_requests` becomes non-zero (stop handing out jobs, flush, return kExitInterrupted).
// The store moves to the writer thread.
Summary run(Store store, zmq::socket_t router, const Options& options,
            const std::atomic<int>& stop_requests, std::ostream& log);

}  // namespace swarmgrid::coordinator
