#include "coordinator/zap.h"

#include <zmq.h>

#include <chrono>
#include <ostream>
#include <vector>

namespace swarmgrid::coordinator {
namespace {

using Clock = std::chrono::steady_clock;

std::string z85_of(const zmq::message_t& key) {
  if (key.size() != 32) return {};
  char text[41] = {};
  if (!zmq_z85_encode(text, static_cast<const uint8_t*>(key.data()), 32)) return {};
  return text;
}

}  // namespace

ZapHandler::ZapHandler(zmq::context_t& context, std::set<std::string> allowed_z85,
                       std::ostream& log, int64_t log_every_ms)
    : socket_(context, zmq::socket_type::rep),
      allowed_(std::move(allowed_z85)),
      log_(log),
      log_every_ms_(log_every_ms) {
  socket_.set(zmq::sockopt::linger, 0);
  socket_.bind("inproc://zeromq.zap.01");
  thread_ = std::thread([this] { serve(); });
}

ZapHandler::~ZapHandler() {
  stop_.store(true);
  thread_.join();
}

void ZapHandler::serve() {
  std::set<std::string> logged;  // keys whose refusal was already logged
  int64_t unlogged = 0;          // refusals since the last line
  auto next_line = Clock::now();
  while (!stop_.load()) {
    zmq_pollitem_t items[] = {{socket_.handle(), 0, ZMQ_POLLIN, 0}};
    const int ready = zmq_poll(items, 1, 100);
    if (unlogged > 0 && Clock::now() >= next_line) {
      log_ << "coordinator: refused " << unlogged
           << " more connection(s) with keys not in the allow-list" << std::endl;
      unlogged = 0;
      next_line = Clock::now() + std::chrono::milliseconds(log_every_ms_);
    }
    if (ready <= 0 || !(items[0].revents & ZMQ_POLLIN)) continue;
    // version, request id, domain, address, identity, mechanism, credentials...
    std::vector<zmq::message_t> frames;
    while (true) {
      zmq::message_t frame;
      if (!socket_.recv(frame, zmq::recv_flags::none)) break;
      const bool more = frame.more();
      frames.push_back(std::move(frame));
      if (!more) break;
    }
    if (frames.size() < 6) continue;  // not a ZAP request; REP needs no reply to drop it
    const std::string version = frames[0].to_string();
    const std::string mechanism = frames[5].to_string();
    std::string key;
    if (mechanism == "CURVE" && frames.size() >= 7) key = z85_of(frames[6]);
    const bool ok = version == "1.0" && !key.empty() && allowed_.count(key) > 0;
    const std::string address = frames[3].to_string();
    if (ok) {
      ++accepted_;
    } else {
      ++refused_;
      const std::string who = key.empty() ? "a " + mechanism + " client" : "key " + key;
      if (logged.insert(key.empty() ? mechanism : key).second && Clock::now() >= next_line) {
        log_ << "coordinator: refused a connection from " << address << ": " << who
             << " is not in the allow-list" << std::endl;
        next_line = Clock::now() + std::chrono::milliseconds(log_every_ms_ / 10);
      } else {
        ++unlogged;
      }
    }
    const std::string status = ok ? "200" : "400";
    const std::string text = ok ? "OK" : "key not in the allow-list";
    socket_.send(zmq::buffer(version), zmq::send_flags::sndmore);
    socket_.send(frames[1], zmq::send_flags::sndmore);
    socket_.send(zmq::buffer(status), zmq::send_flags::sndmore);
    socket_.send(zmq::buffer(text), zmq::send_flags::sndmore);
    socket_.send(zmq::buffer(std::string(ok ? key : "")), zmq::send_flags::sndmore);
    socket_.send(zmq::str_buffer(""), zmq::send_flags::none);
  }
}

}  // namespace swarmgrid::coordinator
