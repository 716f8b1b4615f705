#pragma once

// The wire messages between coordinator and worker; docs/protocol.md is their reference (every
// field, its range, who sends it and what the receiver does). Every message is two ZeroMQ
// frames, [type][JSON body], and every body carries "protocol": the version below. A ROUTER
// adds the peer's identity frame in front; proto/wire.h handles that envelope.
//
// Worker -> coordinator: READY, REQUEST, RESULT, ERROR, HEARTBEAT, BYE.
// Coordinator -> worker: WELCOME, REFUSE, JOB, ERROR, HEARTBEAT, RECONNECT, DONE.
//
// The conversation (Paranoid Pirate with credit): a worker sends READY; the coordinator answers
// WELCOME (or REFUSE, saying what differs). The worker then sends REQUEST{credit: k} for its k
// free threads, and the coordinator sends at most that many JOBs, each under a lease. Every
// RESULT or ERROR frees a thread, which the worker asks to refill with another REQUEST.
// Both sides send HEARTBEAT every interval; a peer silent for kLiveness intervals is dead.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace swarmgrid::proto {

// Bump on any change to a message's frames or fields. REFUSE is frozen across versions (type
// "REFUSE", fields "protocol" and "reason") so that any worker can read why it was refused.
// Version 2: lease tokens below 2^53 (exact in every JSON decoder), READY's "instance", ERROR
// sent back to a worker whose message or result was refused.
inline constexpr int kProtocolVersion = 2;

// Heartbeat defaults: both sides send one every interval; a peer silent for kLiveness intervals
// is dead (1 s and 5 -> dead after 5 s of silence).
inline constexpr int64_t kHeartbeatIntervalMs = 1000;
inline constexpr int kLiveness = 5;

// Limits a decoder enforces before it trusts anything in a message.
inline constexpr size_t kMaxBodyBytes = size_t{1} << 20;
inline constexpr int kMaxJsonDepth = 16;
inline constexpr size_t kMaxStringBytes = 4096;
inline constexpr int kMaxThreads = 4096;
inline constexpr size_t kMaxGroups = 4096;
inline constexpr size_t kMaxReturned = 65536;
inline constexpr size_t kMaxSeriesRows = 100000;
// Integers on the wire that are not seeds stay at or below 2^53 - 1, the largest integer every
// JSON decoder reads exactly (JavaScript numbers, jq, decoders that parse into a double).
inline constexpr int64_t kMaxExactInteger = (int64_t{1} << 53) - 1;

// A lease: the coordinator's grant of one job to one worker. The token (1 to kMaxExactInteger)
// is unique per grant, so a result for an older grant of the same job is recognised as late.
struct Lease {
  int64_t job = 0;
  int64_t token = 0;
  friend bool operator==(const Lease&, const Lease&) = default;
};

// --- worker -> coordinator -------------------------------------------------------------------

struct Ready {
  int sim_version = 0;
  std::string host;    // hostname of the worker's machine
  std::string worker;  // the worker's identity in the store (--name; default "host/pid")
  int threads = 0;     // simulation threads (the most jobs it will ever hold)
  // Chosen once per worker process and kept across reconnects, so that the coordinator can
  // tell the same worker registering on a new connection from another worker of the same
  // name. Optional on the wire (empty: not sent).
  std::string instance;
  friend bool operator==(const Ready&, const Ready&) = default;
};

struct Request {
  int credit = 0;  // how many more jobs the worker can take now
  friend bool operator==(const Request&, const Request&) = default;
};

// One time-series row of a run (sim::SeriesRow on the wire).
struct SeriesRow {
  double t = 0, d = 0, u = 0, pc = 0;
  std::vector<double> pc_groups;
  friend bool operator==(const SeriesRow&, const SeriesRow&) = default;
};

struct Result {
  Lease lease;
  uint64_t seed = 0;
  int sim_version = 0;
  double cost = 0;
  double d = 0, u = 0, pc = 0;  // at the end of the run
  std::vector<double> d_groups, u_groups, pc_groups;
  int64_t steps = 0;
  std::vector<SeriesRow> series;
  double wall_seconds = 0;  // time the simulation took on the worker
  friend bool operator==(const Result&, const Result&) = default;
};

// Worker -> coordinator: the job under `lease` could not be run (bad scenario, exception in the
// simulator). Coordinator -> worker: a message of the worker was refused (a result that failed
// the checks, with its lease; or a message that did not decode, without one).
struct Error {
  std::optional<Lease> lease;
  std::string error;  // one sentence
  friend bool operator==(const Error&, const Error&) = default;
};

// Sent both ways.
struct Heartbeat {
  friend bool operator==(const Heartbeat&, const Heartbeat&) = default;
};

// The worker leaves (SIGTERM). `returned` are leases it hands back unfinished.
struct Bye {
  std::vector<Lease> returned;
  friend bool operator==(const Bye&, const Bye&) = default;
};

// --- coordinator -> worker -------------------------------------------------------------------

struct Welcome {
  std::string search;                           // name of the search being run
  int64_t heartbeat_ms = kHeartbeatIntervalMs;  // the interval the worker should use
  friend bool operator==(const Welcome&, const Welcome&) = default;
};

struct Refuse {
  std::string reason;  // one sentence saying what differs
  friend bool operator==(const Refuse&, const Refuse&) = default;
};

struct Job {
  Lease lease;
  uint64_t seed = 0;
  nlohmann::json scenario;  // an object in scenario_to_json's form (search/scenario_json.h)
  double series_every = 0;  // sim::RunOptions::series_every
  friend bool operator==(const Job&, const Job&) = default;
};

// The coordinator does not know this worker (it was declared dead, or the coordinator
// restarted): register again with READY.
struct Reconnect {
  std::string reason;
  friend bool operator==(const Reconnect&, const Reconnect&) = default;
};

// The search is finished: the worker exits 0.
struct Done {
  std::string reason;
  friend bool operator==(const Done&, const Done&) = default;
};

using Message = std::variant<Ready, Request, Result, Error, Heartbeat, Bye, Welcome, Refuse, Job,
                             Reconnect, Done>;

// The type frame of a message, e.g. "READY".
const char* type_name(const Message& message);

}  // namespace swarmgrid::proto
