#include "serve/routes.h"

#include <chrono>
#include <cstdio>
#include <list>
#include <map>
#include <mutex>
#include <optional>

#include "analysis/best.h"
#include "analysis/cells.h"
#include "common/text.h"
#include "render/render.h"
#include "serve/api.h"
#include "serve/http.h"
#include "serve/snapshot.h"
#include "store/serve_reads.h"

// Last: httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen's headers (which
// the project's headers may include).
#include <httplib.h>

namespace swarmgrid::serve {

using nlohmann::json;

constexpr size_t kSnapshotCacheEntries = 48;  // ~100 kB each: a few MB at most
constexpr int kMaxPanelPx = 600;
constexpr size_t kMaxCachedQueries = 256;  // distinct heatmap requests kept per database

// A response body computed from the store, with the version it was computed at and its cost.
struct Cached {
  std::string body;
  std::string version;
  double computed_at = 0, seconds = 0;
};

// One served database: its read-only Store (one connection, used by one thread at a time) and
// what was computed from it.
struct Database {
  std::string path;
  std::mutex mutex;
  std::optional<Store> store;
  StoreVersion version;                    // as last read
  WorkerTally tally;                       // results per worker, counted as they land
  std::map<std::string, Cached> by_query;  // heatmap and cells bodies, per request
  Cached overview;
  std::shared_ptr<const Table> cells;  // query_cells for the cell view
  Cached cells_stamp;                  // when `cells` was computed (its body unused)
};

// Snapshots are simulations: one at a time, and each drawn once.
struct SnapshotCache {
  std::mutex simulate;  // held while simulating
  std::mutex mutex;     // guards entries
  std::list<std::pair<std::string, std::shared_ptr<const std::string>>> entries;  // newest first
  std::shared_ptr<const std::string> find(const std::string& key) {
    std::lock_guard lock(mutex);
    for (auto it = entries.begin(); it != entries.end(); ++it) {
      if (it->first == key) {
        entries.splice(entries.begin(), entries, it);
        return it->second;
      }
    }
    return nullptr;
  }
  void put(const std::string& key, std::shared_ptr<const std::string> png) {
    std::lock_guard lock(mutex);
    entries.emplace_front(key, std::move(png));
    while (entries.size() > kSnapshotCacheEntries) entries.pop_back();
  }
};

Dashboard::Dashboard() : snapshots(std::make_unique<SnapshotCache>()) {}
Dashboard::~Dashboard() = default;

namespace {

// A cached body is reused while the store has not changed, and also while it is younger than
// kRecomputeFactor times what it cost: a live search changes every batch, and on a 10^6-job
// store a heatmap costs seconds, so it is redrawn at most every ~5 × its cost (a fifth of a
// core) instead of after every batch. Small stores recompute at every change.
constexpr double kRecomputeFactor = 5;

bool reusable(const Cached& c, const std::string& version, double now) {
  if (c.version.empty()) return false;
  return c.version == version || now - c.computed_at < kRecomputeFactor * c.seconds;
}

template <typename Compute>
const std::string& cached(Cached& c, const std::string& version, Compute compute) {
  const double now = unix_now();
  if (!reusable(c, version, now)) {
    const auto t0 = std::chrono::steady_clock::now();
    c.body = compute();
    c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    c.version = version;
    c.computed_at = unix_now();
  }
  return c.body;
}

// Reads the file's current version and counts the new results per worker. Caller holds
// db.mutex.
void refresh(Database& db) {
  db.version = store_version(*db.store);
  if (db.version.jobs != static_cast<int64_t>(db.store->jobs().size())) {
    // The search was extended: its spec and jobs changed; read them again.
    db.store = Store::open_existing(db.path, false);
    db.version = store_version(*db.store);
    db.by_query.clear();
    db.overview = {};
    db.cells.reset();
    db.cells_stamp = {};
  }
  tally_results_per_worker(*db.store, db.tally);
}

std::shared_ptr<const Table> cells_of(Database& db) {
  cached(db.cells_stamp, db.version.results_key(), [&] {
    db.cells = std::make_shared<const Table>(query_cells(*db.store));
    return std::string("computed");
  });
  return db.cells;
}

// The body of a request with parameters, cached per request. Only valid requests are kept
// (a refused one leaves no entry), and at most kMaxCachedQueries of them. Caller holds
// db.mutex.
template <typename Compute>
const std::string& cached_query(Database& db, const std::string& key, const std::string& version,
                                Compute compute) {
  auto it = db.by_query.find(key);
  if (it == db.by_query.end()) {
    if (db.by_query.size() >= kMaxCachedQueries) db.by_query.clear();
    it = db.by_query.emplace(key, Cached{}).first;
  }
  try {
    return cached(it->second, version, compute);
  } catch (...) {
    if (it->second.version.empty()) db.by_query.erase(it);
    throw;
  }
}

Database& database_of(Dashboard& d, const std::string& text) {
  const int64_t i = parse_id(text, "the database number");
  if (i >= static_cast<int64_t>(d.dbs.size())) {
    throw ApiError(404, "no database " + text + " (this dashboard serves " +
                            std::to_string(d.dbs.size()) + ": 0 to " +
                            std::to_string(d.dbs.size() - 1) + ").");
  }
  return *d.dbs[static_cast<size_t>(i)];
}

void no_params(const httplib::Request& req, const std::string& what) {
  for (const auto& [k, v] : params_of(req)) {
    throw ApiError(400, "unknown parameter \"" + k + "\" (" + what + " takes none).");
  }
}

void get_dbs(Dashboard& d, const httplib::Request& req, httplib::Response& res) {
  no_params(req, "/api/dbs");
  json out = json::array();
  for (size_t i = 0; i < d.dbs.size(); ++i) {
    std::lock_guard lock(d.dbs[i]->mutex);
    out.push_back({{"id", i}, {"path", d.dbs[i]->path}, {"name", d.dbs[i]->store->spec().name}});
  }
  send_json(res, dump(out));
}

void get_overview(Dashboard& d, const httplib::Request& req, httplib::Response& res) {
  Database& db = database_of(d, req.matches[1]);
  no_params(req, "overview");
  std::lock_guard lock(db.mutex);
  refresh(db);
  send_json(res, cached(db.overview, db.version.any_key(),
                        [&] { return dump(overview_json(*db.store, unix_now(), db.tally)); }));
}

void get_cells(Dashboard& d, const httplib::Request& req, httplib::Response& res) {
  Database& db = database_of(d, req.matches[1]);
  no_params(req, "cells");
  std::lock_guard lock(db.mutex);
  refresh(db);
  send_json(res, cached(db.by_query["cells"], db.version.results_key(),
                        [&] { return format_table(*cells_of(db), Format::json); }));
}

void get_best(Dashboard& d, const httplib::Request& req, httplib::Response& res) {
  Database& db = database_of(d, req.matches[1]);
  const Params params = params_of(req);
  int64_t top = 0;
  for (const auto& [k, v] : params) {
    if (k != "top") throw ApiError(400, "unknown parameter \"" + k + "\" (best takes top).");
    top = parse_id(v, "top");
  }
  std::lock_guard lock(db.mutex);
  refresh(db);
  send_json(res, cached(db.by_query["best?top=" + std::to_string(top)], db.version.results_key(),
                        [&] { return format_table(query_best(*db.store, top), Format::json); }));
}

// An endpoint answered from its query parameters and the stored results: computed by
// `answer(store, params, version)` once per parameter list (the cache key is the endpoint's
// name and every parameter, in order) and shared until a result lands.
template <typename Answer>
void send_results_query(Dashboard& d, const httplib::Request& req, httplib::Response& res,
                        const std::string& name, Answer answer) {
  Database& db = database_of(d, req.matches[1]);
  const Params params = params_of(req);
  std::string key = name;
  for (const auto& [k, v] : params) key += "&" + k + "=" + v;
  std::lock_guard lock(db.mutex);
  refresh(db);
  const std::string version = db.version.results_key();
  send_json(res,
            cached_query(db, key, version, [&] { return answer(*db.store, params, version); }));
}

void get_heatmap(Dashboard& d, const httplib::Request& req, httplib::Response& res) {
  send_results_query(d, req, res, "heatmap",
                     [](Store& store, const Params& params, const std::string& version) {
                       json out = heatmap_json(store, params);
                       out["version"] = version;
                       return dump(out);
                     });
}

// A step is committed with the jobs of its next batch: the results version covers it.
void get_strategy(Dashboard& d, const httplib::Request& req, httplib::Response& res) {
  send_results_query(d, req, res, "strategy",
                     [](Store& store, const Params& params, const std::string&) {
                       return dump(strategy_json(store, params));
                     });
}

void get_cell(Dashboard& d, const httplib::Request& req, httplib::Response& res) {
  Database& db = database_of(d, req.matches[1]);
  std::lock_guard lock(db.mutex);
  refresh(db);
  send_json(res, dump(cell_json(*db.store, params_of(req), *cells_of(db))));
}

void get_job(Dashboard& d, const httplib::Request& req, httplib::Response& res) {
  Database& db = database_of(d, req.matches[1]);
  const int64_t id = parse_id(req.matches[2], "the job id");
  no_params(req, "job");
  std::lock_guard lock(db.mutex);
  refresh(db);
  send_json(res, dump(job_json(*db.store, id)));
}

// What a snapshot request asks for: the control steps to draw (`at`, default 0, ¼, ½ and the
// end of the run) and the panel size in pixels.
struct SnapshotRequest {
  std::vector<int64_t> steps;
  int size = 220;
};

SnapshotRequest snapshot_request(const Params& params, double duration) {
  SnapshotRequest out;
  const auto at = params.find("at");
  std::string at_text = at != params.end() ? at->second : "";
  if (at_text.empty()) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "0,%g,%g,%g", duration / 4, duration / 2, duration);
    at_text = buf;
  }
  out.steps = parse_snapshot_times(at_text, duration);
  if (const auto s = params.find("size"); s != params.end()) {
    const int64_t v = parse_id(s->second, "size");
    if (v < 64 || v > kMaxPanelPx) {
      throw ApiError(400, "size must be 64 to " + std::to_string(kMaxPanelPx) +
                              " pixels per panel, not " + s->second + ".");
    }
    out.size = static_cast<int>(v);
  }
  return out;
}

void get_snapshot(Dashboard& d, const httplib::Request& req, httplib::Response& res) {
  Database& db = database_of(d, req.matches[1]);
  const int64_t id = parse_id(req.matches[2], "the job id");
  const Params params = params_of(req);
  for (const auto& [k, v] : params) {
    if (k != "at" && k != "size") {
      throw ApiError(400, "unknown parameter \"" + k + "\" (snapshot takes at and size).");
    }
  }
  Spec spec;
  Job job;
  {
    std::lock_guard lock(db.mutex);
    refresh(db);
    job = job_or_404(*db.store, id);
    spec = db.store->spec();
  }
  const SnapshotRequest wanted = snapshot_request(params, job_scenario(spec, job).duration);
  // The database by its path, the job by its key: both outlive a reopened store.
  std::string key = db.path + "\n" + job_key(spec, job) + "\n" + std::to_string(wanted.size);
  for (int64_t s : wanted.steps) {
    key += ',';
    key += std::to_string(s);
  }
  SnapshotCache& snapshots = *d.snapshots;
  std::shared_ptr<const std::string> png = snapshots.find(key);
  if (!png) {
    std::lock_guard one_at_a_time(snapshots.simulate);
    png = snapshots.find(key);  // drawn while this request waited
    if (!png) {
      png = std::make_shared<const std::string>(
          snapshot_png(spec, job, wanted.steps, wanted.size, d.scratch));
      snapshots.put(key, png);
    }
  }
  res.set_header("Cache-Control", "private, max-age=3600");
  res.set_content(*png, "image/png");
}

}  // namespace

void open_databases(Dashboard& dashboard, const std::vector<std::string>& paths) {
  for (const std::string& path : paths) {
    auto db = std::make_unique<Database>();
    db->path = path;
    db->store = Store::open_existing(path, false);  // read-only: SQLITE_OPEN_READONLY
    refresh(*db);
    dashboard.dbs.push_back(std::move(db));
  }
}

void add_api_routes(httplib::Server& server, Dashboard& dashboard) {
  using Handler = void (*)(Dashboard&, const httplib::Request&, httplib::Response&);
  auto route = [&](const char* pattern, Handler handler) {
    server.Get(pattern, [&dashboard, handler](const httplib::Request& req, httplib::Response& res) {
      handler(dashboard, req, res);
    });
  };
  route("/api/dbs", get_dbs);
  route(R"(/api/db/([^/]+)/overview)", get_overview);
  route(R"(/api/db/([^/]+)/cells)", get_cells);
  route(R"(/api/db/([^/]+)/best)", get_best);
  route(R"(/api/db/([^/]+)/heatmap)", get_heatmap);
  route(R"(/api/db/([^/]+)/cell)", get_cell);
  route(R"(/api/db/([^/]+)/strategy)", get_strategy);
  route(R"(/api/db/([^/]+)/job/([^/]+))", get_job);
  route(R"(/api/db/([^/]+)/job/([^/]+)/snapshot\.png)", get_snapshot);
}

}  // namespace swarmgrid::serve
