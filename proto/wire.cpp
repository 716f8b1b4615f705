#include "proto/wire.h"

namespace swarmgrid::proto {

SendStatus send(zmq::socket_t& socket, const Message& message, std::string_view identity,
                int protocol) {
  const Frames frames = encode(message, protocol);
  try {
    if (!identity.empty()) {
      if (!socket.send(zmq::buffer(identity.data(), identity.size()),
                       zmq::send_flags::sndmore | zmq::send_flags::dontwait)) {
        return SendStatus::would_block;
      }
    }
    // Once the first frame is accepted, the rest of the message is queued atomically.
    if (!socket.send(zmq::buffer(frames.type),
                     zmq::send_flags::sndmore | zmq::send_flags::dontwait)) {
      return SendStatus::would_block;
    }
    socket.send(zmq::buffer(frames.body), zmq::send_flags::dontwait);
    return SendStatus::sent;
  } catch (const zmq::error_t& e) {
    if (e.num() == EHOSTUNREACH) return SendStatus::unreachable;
    throw;
  }
}

bool receive(zmq::socket_t& socket, bool with_identity, Envelope& out) {
  out.identity.clear();
  out.frames.clear();
  zmq::message_t part;
  if (!socket.recv(part, zmq::recv_flags::dontwait)) return false;
  bool first = true;
  while (true) {
    if (first && with_identity) {
      out.identity.assign(part.data<char>(), part.size());
    } else {
      out.frames.emplace_back(part.data<char>(), part.size());
    }
    first = false;
    if (!part.more()) break;
    // The remaining parts of a multipart message are already here.
    if (!socket.recv(part, zmq::recv_flags::none)) break;
  }
  return true;
}

Message decode(const std::vector<std::string>& frames) {
  if (frames.size() != 2) {
    throw DecodeError(DecodeError::Kind::malformed,
                      "a message has " + std::to_string(frames.size()) + " frames instead of 2");
  }
  return decode(frames[0], frames[1]);
}

}  // namespace swarmgrid::proto
