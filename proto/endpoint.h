#pragma once

// ZeroMQ endpoints as the service accepts them: which are well formed, and which only this
// machine can reach (those may be served without CURVE).

#include <string>

namespace swarmgrid::proto {

enum class EndpointUse { bind, connect };

// Empty when `endpoint` is one the coordinator can bind (EndpointUse::bind) or a worker can
// connect to; otherwise one sentence saying what is wrong. Accepted: tcp://HOST:PORT (PORT
// 1–65535, or * for any free port when binding; HOST may be * when binding, or [IPv6]),
// ipc://PATH and inproc://NAME. Checked before libzmq sees it, whose own error for a bad
// endpoint is only "Invalid argument" and which accepts a port above 65535 without a word.
std::string endpoint_problem(const std::string& endpoint, EndpointUse use);

// True for endpoints only this machine can reach: ipc://, inproc://, and tcp:// on 127.0.0.0/8,
// ::1 or localhost.
bool local_endpoint(const std::string& endpoint);

// True for tcp:// endpoints whose host is a bracketed IPv6 address: libzmq binds and connects
// those only with ZMQ_IPV6 on.
bool ipv6_endpoint(const std::string& endpoint);

// What to hand libzmq's bind for `endpoint`: libzmq binds interfaces and addresses, not host
// names, so `tcp://localhost:PORT` becomes `tcp://127.0.0.1:PORT`; anything else is unchanged.
std::string bindable_endpoint(const std::string& endpoint);

}  // namespace swarmgrid::proto
