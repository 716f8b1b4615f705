// The coordinator's socket: the bind rule for plaintext endpoints, the ROUTER socket with its
// options, and the endpoint it bound. The scheduler that serves it is in scheduler.cpp.

#include "coordinator/coordinator.h"

#include <stdexcept>
#include <string>

#include "proto/endpoint.h"
#include "proto/wire.h"

namespace swarmgrid::coordinator {

std::string plaintext_bind_refusal(const std::string& endpoint, bool curve, bool insecure) {
  if (curve || insecure || proto::local_endpoint(endpoint)) return {};
  return "refusing to listen on " + endpoint +
         " without encryption, since anyone who can reach it could join the search: create "
         "keys with `swarmgrid keygen --out DIR` and pass --curve-secret FILE.key_secret and "
         "--allow DIR (workers pass --curve-secret and --coordinator-key), or pass --insecure "
         "to accept the risk.";
}

zmq::socket_t listen(zmq::context_t& context, const std::string& endpoint,
                     const proto::CurvePair* curve) {
  zmq::socket_t socket(context, zmq::socket_type::router);
  if (curve) {
    socket.set(zmq::sockopt::curve_server, 1);
    // z85 with its terminator (41 bytes), which libzmq decodes itself.
    if (zmq_setsockopt(socket.handle(), ZMQ_CURVE_SECRETKEY, curve->secret_key.c_str(),
                       curve->secret_key.size() + 1) != 0) {
      throw std::invalid_argument("the coordinator's CURVE secret key was refused by libzmq.");
    }
    socket.set(zmq::sockopt::zap_domain, "swarmgrid");
  }
  // A job sent to a worker that is gone fails at once instead of vanishing.
  socket.set(zmq::sockopt::router_mandatory, 1);
  socket.set(zmq::sockopt::linger, 0);
  // libzmq drops a peer that sends a message larger than any the protocol allows.
  socket.set(zmq::sockopt::maxmsgsize, static_cast<int64_t>(2 * proto::kMaxBodyBytes));
  // libzmq binds IPv6 addresses only with ZMQ_IPV6 on.
  if (proto::ipv6_endpoint(endpoint)) socket.set(zmq::sockopt::ipv6, 1);
  try {
    socket.bind(proto::bindable_endpoint(endpoint));
  } catch (const zmq::error_t& e) {
    throw std::invalid_argument("cannot listen on " + endpoint + ": " + e.what() + ".");
  }
  return socket;
}

std::string bound_endpoint(zmq::socket_t& socket) {
  return socket.get(zmq::sockopt::last_endpoint);
}

}  // namespace swarmgrid::coordinator
