#include "proto/endpoint.h"

namespace swarmgrid::proto {
namespace {

struct TcpAddress {
  std::string host;  // without the brackets of an IPv6 address
  std::string port;  // empty when there is none
  bool ok = false;   // false when an IPv6 bracket is not closed
};

// Splits what follows "tcp://" at the last colon outside [brackets].
TcpAddress split_tcp(const std::string& rest) {
  TcpAddress a;
  if (!rest.empty() && rest[0] == '[') {
    const auto close = rest.find(']');
    if (close == std::string::npos) return a;
    a.host = rest.substr(1, close - 1);
    if (close + 1 < rest.size()) {
      if (rest[close + 1] != ':') return a;
      a.port = rest.substr(close + 2);
    }
    a.ok = true;
    return a;
  }
  const auto colon = rest.rfind(':');
  a.host = rest.substr(0, colon);
  if (colon != std::string::npos) a.port = rest.substr(colon + 1);
  a.ok = true;
  return a;
}

bool starts_with(const std::string& s, const char* prefix) {
  return s.rfind(prefix, 0) == 0;
}

}  // namespace

std::string endpoint_problem(const std::string& endpoint, EndpointUse use) {
  const bool bind = use == EndpointUse::bind;
  if (endpoint.find_first_of(" \t\r\n") != std::string::npos) {
    return "the endpoint \"" + endpoint + "\" contains white space.";
  }
  if (starts_with(endpoint, "ipc://") || starts_with(endpoint, "inproc://")) {
    if (endpoint.size() == endpoint.find("//") + 2) {
      return "the endpoint " + endpoint + " names no " +
             (starts_with(endpoint, "ipc://") ? "path" : "name") + ".";
    }
    return {};
  }
  if (!starts_with(endpoint, "tcp://")) {
    // inproc:// is accepted (swarmgrid run uses it) but not suggested: no other process can
    // reach it.
    return "\"" + endpoint + "\" is not an endpoint: use tcp://HOST:PORT or ipc://PATH.";
  }
  const TcpAddress a = split_tcp(endpoint.substr(6));
  if (!a.ok) return "the endpoint " + endpoint + " has an unclosed [ in its IPv6 address.";
  if (a.host.empty() || a.port.empty()) {
    return "the endpoint " + endpoint + " needs a host and a port: tcp://HOST:PORT.";
  }
  if (!bind && a.host == "*") {
    return "a worker cannot connect to " + endpoint +
           ": * is for binding; name the coordinator's host.";
  }
  if (a.port == "*") {
    if (bind) return {};
    return "a worker cannot connect to " + endpoint +
           ": * is for binding; give the coordinator's port.";
  }
  const std::string range = bind ? "1 to 65535, or * for any free port" : "1 to 65535";
  if (a.port.size() > 5 || a.port.find_first_not_of("0123456789") != std::string::npos ||
      std::stoi(a.port) < 1 || std::stoi(a.port) > 65535) {
    return "the endpoint " + endpoint + " has port " + a.port + ", which is not a TCP port (" +
           range + ").";
  }
  return {};
}

bool local_endpoint(const std::string& endpoint) {
  if (starts_with(endpoint, "ipc://") || starts_with(endpoint, "inproc://")) return true;
  if (!starts_with(endpoint, "tcp://")) return false;
  const TcpAddress a = split_tcp(endpoint.substr(6));
  if (!a.ok) return false;
  if (a.host == "localhost" || a.host == "::1") return true;
  if (!starts_with(a.host, "127.")) return false;
  // 127.a.b.c with numeric parts only.
  return a.host.find_first_not_of("0123456789.") == std::string::npos;
}

bool ipv6_endpoint(const std::string& endpoint) {
  return starts_with(endpoint, "tcp://[");
}

std::string bindable_endpoint(const std::string& endpoint) {
  if (starts_with(endpoint, "tcp://localhost:")) return "tcp://127.0.0.1:" + endpoint.substr(16);
  return endpoint;
}

}  // namespace swarmgrid::proto
