#pragma once

// Framing over ZeroMQ multipart: a message is [type][JSON body]; a ROUTER socket sees the
// peer's identity frame in front of it.

#include <string>
#include <string_view>
#include <vector>
#include <zmq.hpp>

#include "proto/codec.h"

namespace swarmgrid::proto {

enum class SendStatus {
  sent,
  unreachable,  // ROUTER_MANDATORY: no peer with that identity is connected
  would_block   // the peer's queue is full (high-water mark)
};

// Never blocks. `identity` is the ROUTER envelope (empty on a DEALER). `protocol` is only for
// tests that fake another version.
SendStatus send(zmq::socket_t& socket, const Message& message, std::string_view identity = {},
                int protocol = kProtocolVersion);

// One multipart message as received: the identity (ROUTER only) and the remaining frames.
struct Envelope {
  std::string identity;
  std::vector<std::string> frames;
};

// Non-blocking: false when nothing is waiting. A ROUTER passes with_identity = true.
bool receive(zmq::socket_t& socket, bool with_identity, Envelope& out);

// Decodes a received message: exactly two frames. Throws DecodeError only.
Message decode(const std::vector<std::string>& frames);

}  // namespace swarmgrid::proto
