#pragma once

// What the service benchmarks share: a loopback port for the coordinator, and a job runner that
// returns at once a result the coordinator accepts (right seed, steps, group count and
// sim_version), so that only dispatch is measured; and the small search both serve.

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <sstream>
#include <string>

#include "proto/messages.h"
#include "search/spec.h"
#include "sim/version.h"

namespace swarmgrid::bench {

// A TCP port on 127.0.0.1 that nothing listened on a moment ago.
inline int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(fd);
  return ntohs(addr.sin_port);
}

inline proto::Result no_op(const proto::Job& job) {
  proto::Result r;
  r.lease = job.lease;
  r.seed = job.seed;
  r.sim_version = sim::kSimVersion;
  const auto groups = static_cast<size_t>(job.scenario.at("groups").get<int>());
  r.steps = std::llround(job.scenario.at("duration").get<double>() / 0.1);
  r.cost = 1;
  r.d = r.u = r.pc = 0.5;
  r.d_groups.assign(groups, 0.1);
  r.u_groups.assign(groups, 0.2);
  r.pc_groups.assign(groups, 0.3);
  return r;
}

// The benchmarks' search: 101 cells × `seeds` of a small scenario (never simulated).
inline Spec no_op_spec(const std::string& name, int seeds) {
  std::ostringstream json;
  json << R"({"name": ")" << name << R"(",
    "scenario": {"groups": 3, "robots_per_group": 4, "arena": 100.0, "duration": 20.0},
    "axes": [{"field": "controller.vl2", "from": -1.0, "to": 1.0, "step": 0.02}],
    "seeds": )"
       << seeds << "}";
  return parse_spec(nlohmann::json::parse(json.str()));
}

}  // namespace swarmgrid::bench
