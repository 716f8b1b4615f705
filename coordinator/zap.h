#pragma once

// The coordinator's ZAP handler (ZeroMQ RFC 27): a thread answering libzmq's authentication
// requests on inproc://zeromq.zap.01 of the coordinator's context. A CURVE client is accepted
// only when its public key is in the allow-list; a refusal is logged, at most one line per key
// and one summary line per interval, so a flood of bad handshakes cannot flood the log.

#include <atomic>
#include <iosfwd>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <zmq.hpp>

namespace swarmgrid::coordinator {

class ZapHandler {
 public:
  // Binds inproc://zeromq.zap.01 before returning, so no handshake can slip past it.
  ZapHandler(zmq::context_t& context, std::set<std::string> allowed_z85, std::ostream& log,
             int64_t log_every_ms = 10000);
  ~ZapHandler();
  ZapHandler(const ZapHandler&) = delete;
  ZapHandler& operator=(const ZapHandler&) = delete;

  int64_t accepted() const { return accepted_.load(); }
  int64_t refused() const { return refused_.load(); }

 private:
  void serve();

  zmq::socket_t socket_;
  std::set<std::string> allowed_;
  std::ostream& log_;
  int64_t log_every_ms_;
  std::atomic<bool> stop_{false};
  std::atomic<int64_t> accepted_{0}, refused_{0};
  std::thread thread_;
};

}  // namespace swarmgrid::coordinator
