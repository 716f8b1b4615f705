#pragma once

// JSON encoding of the wire messages. decode() is the production decoder: it checks every
// frame and field (types, ranges, sizes, nesting) and throws nothing but DecodeError, whatever
// bytes it is given (tests/fuzz/fuzz_wire_decode.cpp fuzzes it).

#include <stdexcept>
#include <string>
#include <string_view>

#include "proto/messages.h"

namespace swarmgrid::proto {

class DecodeError : public std::runtime_error {
 public:
  enum class Kind {
    malformed,         // not a message of this protocol (bad frames, JSON, field)
    protocol_mismatch  // a well-formed header of another protocol version
  };
  DecodeError(Kind kind, const std::string& what, int peer_protocol = 0)
      : std::runtime_error(what), kind_(kind), peer_protocol_(peer_protocol) {}
  Kind kind() const { return kind_; }
  // For protocol_mismatch: the version the peer spoke.
  int peer_protocol() const { return peer_protocol_; }

 private:
  Kind kind_;
  int peer_protocol_;
};

struct Frames {
  std::string type;
  std::string body;
};

// `protocol` is kProtocolVersion except in tests that fake another version.
Frames encode(const Message& message, int protocol = kProtocolVersion);

// Throws DecodeError. A REFUSE decodes whatever its protocol field says (REFUSE is frozen).
Message decode(std::string_view type, std::string_view body);

}  // namespace swarmgrid::proto
