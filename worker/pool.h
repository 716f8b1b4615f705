#pragma once

// The worker's simulation threads. The socket thread submits jobs; each pool thread runs one
// job at a time and queues its outcome (RESULT or ERROR), then writes a byte to a pipe the
// socket thread polls beside the socket, so a finished job is reported without delay.

#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "proto/messages.h"

namespace swarmgrid::worker {

// Runs one job on a pool thread. Throws (any std::exception) to report an ERROR.
using Runner = std::function<proto::Result(const proto::Job&)>;

class Pool {
 public:
  Pool(int threads, Runner runner);
  Pool(const Pool&) = delete;
  Pool& operator=(const Pool&) = delete;
  // Stops and joins the threads (after their current jobs), unless abandon() was called.
  ~Pool();

  void submit(proto::Job job);
  // Outcomes finished since the last call, in completion order.
  std::vector<proto::Message> take_finished();
  // Readable when outcomes are waiting; drain() empties it.
  int wake_fd() const;
  void drain();
  // Leaves the threads to finish their jobs on their own and drops their outcomes.
  void abandon();

 private:
  struct Shared;
  static void loop(const std::shared_ptr<Shared>& shared);
  std::shared_ptr<Shared> shared_;
  std::vector<std::thread> threads_;
};

}  // namespace swarmgrid::worker
