#pragma once

// `swarmgrid serve`: the live dashboard of one or more searches. An HTTP server (cpp-httplib)
// with the page compiled in and a JSON API under /api/ (docs/dashboard.md). Every database is
// opened read-only; the coordinator writing it is never blocked (WAL readers, short read
// transactions, results cached until the next one lands).

#include <string>
#include <vector>

namespace swarmgrid::serve {

struct ServeOptions {
  std::vector<std::string> dbs;         // one page per database, /api/db/0, /api/db/1, …
  std::string bind = "127.0.0.1:8080";  // HOST:PORT; port 0 picks a free one (printed)
  std::string token;                    // when set, /api/ requests must carry it
  bool insecure = false;                // serve a non-loopback address without a token
  int threads = 16;                     // HTTP worker threads
};

struct BindAddress {
  std::string host;
  int port = 0;
  bool loopback = false;  // 127.0.0.0/8, ::1 or "localhost"
};
// "127.0.0.1:8080", "[::1]:8080", "localhost:0", "0.0.0.0:80". Throws std::invalid_argument
// with a sentence for anything else.
BindAddress parse_bind(const std::string& text);
// Why this bind may not be served with these options (empty when it may): a non-loopback
// address needs a token (or --insecure), as the coordinator's rule for CURVE; a token must be at
// least 16 characters without spaces.
std::string bind_refusal(const BindAddress& bind, const ServeOptions& options);

// Serves until SIGINT or SIGTERM; prints the address on `out` once listening. Returns the exit
// code. Bad options and unreadable databases throw std::invalid_argument (one sentence).
int serve(const ServeOptions& options);

}  // namespace swarmgrid::serve
