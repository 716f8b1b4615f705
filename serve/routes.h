#pragma once

// The dashboard's JSON API as HTTP routes: the served databases with their caches, and one
// handler per endpoint of docs/dashboard.md over the functions of serve/api.h.

#include <memory>
#include <string>
#include <vector>

namespace httplib {
class Server;
}  // namespace httplib

namespace swarmgrid::serve {

struct Database;       // one served file, its read-only store and what was computed from it
struct SnapshotCache;  // snapshot strips drawn so far

// What the routes serve: the databases in --db order and the snapshots drawn into `scratch`, a
// temporary folder the caller makes and removes.
struct Dashboard {
  std::vector<std::unique_ptr<Database>> dbs;
  std::unique_ptr<SnapshotCache> snapshots;
  std::string scratch;
  Dashboard();
  ~Dashboard();
};

// Opens every file read-only and takes the first tally of its results per worker (it reads
// them all: before serving, not in the first request).
void open_databases(Dashboard& dashboard, const std::vector<std::string>& paths);

// The /api/ routes over `dashboard`, which must outlive `server`.
void add_api_routes(httplib::Server& server, Dashboard& dashboard);

}  // namespace swarmgrid::serve
