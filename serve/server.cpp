#include <arpa/inet.h>
#include <netdb.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <list>
#include <memory>
#include <mutex>
#include <regex>
#include <sstream>
#include <thread>

#include "analysis/best.h"
#include "analysis/cells.h"
#include "common/text.h"
#include "render/render.h"
#include "serve/api.h"
#include "serve/assets.h"
#include "serve/serve.h"
#include "serve/snapshot.h"
#include "store/serve_reads.h"

// Last: httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen's headers (which
// the project's headers may include).
#include <httplib.h>

namespace swarmgrid::serve {
namespace {

using nlohmann::json;

constexpr size_t kSnapshotCacheEntries = 48;  // ~100 kB each: a few MB at most
constexpr int kMaxPanelPx = 600;
constexpr size_t kMaxCachedQueries = 256;  // distinct heatmap requests kept per database

std::string dump(const json& j) {
  // Worker error texts are stored as given; never let an odd byte turn a page into a 500.
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

// A response body computed from the store, with the version it was computed at and its cost.
struct Cached {
  std::string body;
  std::string version;
  double computed_at = 0, seconds = 0;
};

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

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string percent_decoded(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '+') {
      out += ' ';
    } else if (s[i] == '%' && i + 2 < s.size() && hex_digit(s[i + 1]) >= 0 &&
               hex_digit(s[i + 2]) >= 0) {
      out += static_cast<char>(hex_digit(s[i + 1]) * 16 + hex_digit(s[i + 2]));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

// The query of the request target, split at the FIRST '=' of each item: httplib's own parser
// keeps only the text after the last one, and `fix=groups=3` needs both.
Params query_of(const httplib::Request& req) {
  Params p;
  const auto q = req.target.find('?');
  if (q == std::string::npos) return p;
  std::stringstream items(req.target.substr(q + 1));
  std::string item;
  while (std::getline(items, item, '&')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    p.emplace(percent_decoded(item.substr(0, eq)),
              eq == std::string::npos ? "" : percent_decoded(item.substr(eq + 1)));
  }
  return p;
}

// The request's parameters without the token (which only authenticates).
Params params_of(const httplib::Request& req) {
  Params p = query_of(req);
  p.erase("token");
  return p;
}

void send_json(httplib::Response& res, const std::string& body) {
  res.set_header("Cache-Control", "no-store");
  res.set_content(body, "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& sentence, bool api) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  if (api) {
    res.set_content(dump(json{{"error", sentence}, {"status", status}}) + "\n", "application/json");
  } else {
    res.set_content(sentence + "\n", "text/plain; charset=utf-8");
  }
}

bool equal_constant_time(const std::string& a, const std::string& b) {
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned>(a[i] ^ b[i % (b.size() + 1)]);
  return diff == 0;
}

// The host part of a Host header ("127.0.0.1:8080" → "127.0.0.1", "[::1]:80" → "::1").
std::string host_of(const std::string& header) {
  if (!header.empty() && header[0] == '[') {
    const auto close = header.find(']');
    return close == std::string::npos ? header : header.substr(1, close - 1);
  }
  return header.substr(0, header.find(':'));
}

bool is_loopback_host(const std::string& host) {
  if (host == "localhost" || host == "::1") return true;
  in_addr a{};
  return inet_pton(AF_INET, host.c_str(), &a) == 1 && (ntohl(a.s_addr) >> 24) == 127;
}

// httplib binds with SO_REUSEPORT, so a second server on a taken port would share it silently.
// A plain bind first says whether the port is free.
bool port_taken(const std::string& host, int port) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found) != 0) return false;
  bool taken = false;
  for (addrinfo* a = found; a != nullptr && !taken; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) continue;
    const int yes = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);  // TIME_WAIT is not "taken"
    taken = ::bind(fd, a->ai_addr, a->ai_addrlen) != 0 && errno == EADDRINUSE;
    ::close(fd);
  }
  freeaddrinfo(found);
  return taken;
}

}  // namespace

BindAddress parse_bind(const std::string& text) {
  const std::string usage =
      "--bind must be HOST:PORT (e.g. 127.0.0.1:8080, [::1]:8080, 0.0.0.0:8080), not \"" + text +
      "\".";
  BindAddress b;
  std::string port;
  if (!text.empty() && text[0] == '[') {
    const auto close = text.find("]:");
    if (close == std::string::npos) throw std::invalid_argument(usage);
    b.host = text.substr(1, close - 1);
    port = text.substr(close + 2);
    in6_addr a{};
    if (inet_pton(AF_INET6, b.host.c_str(), &a) != 1) throw std::invalid_argument(usage);
  } else {
    const auto colon = text.rfind(':');
    if (colon == std::string::npos || colon == 0) throw std::invalid_argument(usage);
    b.host = text.substr(0, colon);
    port = text.substr(colon + 1);
    if (b.host.find(':') != std::string::npos) throw std::invalid_argument(usage);
  }
  if (port.empty() || port.size() > 5 ||
      port.find_first_not_of("0123456789") != std::string::npos) {
    throw std::invalid_argument(usage);
  }
  b.port = std::stoi(port);
  if (b.port > 65535) {
    throw std::invalid_argument("--bind port must be 0 (any free port) to 65535, not " + port +
                                ".");
  }
  b.loopback = is_loopback_host(b.host);
  return b;
}

std::string bind_refusal(const BindAddress& bind, const ServeOptions& o) {
  if (!o.token.empty()) {
    if (o.token.size() < 16 || o.token.find_first_of(" \t\r\n") != std::string::npos) {
      return "--token must be at least 16 characters without spaces (e.g. from 'openssl rand "
             "-hex 16').";
    }
    if (o.insecure) return "--token and --insecure contradict each other; give one.";
    return {};
  }
  if (bind.loopback || o.insecure) return {};
  return "refusing to serve " + bind.host + ":" + std::to_string(bind.port) +
         " without --token: a non-loopback address lets anyone who reaches it read the results "
         "(give --token SECRET, or --insecure to allow it anyway).";
}

int serve(const ServeOptions& o) {
  if (o.dbs.empty()) throw std::invalid_argument("give at least one --db FILE.");
  if (o.threads < 1 || o.threads > 256) {
    throw std::invalid_argument("--threads must be between 1 and 256.");
  }
  const BindAddress bind = parse_bind(o.bind);
  if (const std::string why = bind_refusal(bind, o); !why.empty()) {
    throw std::invalid_argument(why);
  }
  std::vector<std::unique_ptr<Database>> dbs;
  for (const std::string& path : o.dbs) {
    auto db = std::make_unique<Database>();
    db->path = path;
    db->store = Store::open_existing(path, false);  // read-only: SQLITE_OPEN_READONLY
    refresh(*db);  // the first tally of results per worker reads them all: before serving
    dbs.push_back(std::move(db));
  }
  // Scratch space for the PNGs cairo writes; removed at exit.
  std::string scratch =
      (std::filesystem::temp_directory_path() / "swarmgrid-serve-XXXXXX").string();
  if (mkdtemp(scratch.data()) == nullptr) {
    throw std::runtime_error(std::string("cannot create a temporary directory: ") +
                             std::strerror(errno) + ".");
  }
  SnapshotCache snapshots;

  httplib::Server svr;
  const int threads = o.threads;
  svr.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<size_t>(threads)); };
  // One request per connection: httplib gives each open connection a thread, so 50 idle
  // keep-alive pages would hold 50 threads while new requests queue.
  svr.set_keep_alive_max_count(1);
  svr.set_read_timeout(5, 0);
  svr.set_write_timeout(5, 0);
  svr.set_payload_max_length(64 * 1024);

  const bool loopback = bind.loopback;
  const std::string token = o.token;
  svr.set_pre_routing_handler([&, loopback, token](const httplib::Request& req,
                                                   httplib::Response& res) {
    const bool api = req.path.rfind("/api/", 0) == 0 || req.path == "/api";
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Content-Security-Policy",
                   "default-src 'self'; img-src 'self' data:; frame-ancestors 'none'");
    res.set_header("Referrer-Policy", "no-referrer");
    if (req.method != "GET" && req.method != "HEAD") {
      res.set_header("Allow", "GET, HEAD");
      send_error(res, 405,
                 "the dashboard is read-only: " + req.method + " is not allowed (use GET).", api);
      return httplib::Server::HandlerResponse::Handled;
    }
    // A page on another site that resolves its own name to 127.0.0.1 (DNS rebinding) sends its
    // own name as Host: a loopback server answers loopback names only.
    if (loopback && req.has_header("Host") &&
        !is_loopback_host(host_of(req.get_header_value("Host")))) {
      send_error(res, 403,
                 "this dashboard serves loopback only; Host \"" + req.get_header_value("Host") +
                     "\" is refused.",
                 api);
      return httplib::Server::HandlerResponse::Handled;
    }
    if (!token.empty() && api) {
      std::string given;
      const std::string auth = req.get_header_value("Authorization");
      if (auth.rfind("Bearer ", 0) == 0) given = auth.substr(7);
      if (given.empty()) {
        const Params query = query_of(req);
        if (const auto t = query.find("token"); t != query.end()) given = t->second;
      }
      if (given.empty() || !equal_constant_time(given, token)) {
        res.set_header("WWW-Authenticate", "Bearer");
        send_error(res, 401,
                   given.empty() ? "this dashboard needs its token: send 'Authorization: Bearer "
                                   "TOKEN' or add ?token=TOKEN."
                                 : "the token is wrong.",
                   true);
        return httplib::Server::HandlerResponse::Handled;
      }
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  svr.set_error_handler(
      httplib::Server::HandlerWithResponse([](const httplib::Request& req, httplib::Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        const bool api = req.path.rfind("/api/", 0) == 0 || req.path == "/api";
        send_error(res, res.status,
                   res.status == 404 ? "nothing here: " + req.path +
                                           (api ? " is not an endpoint (see docs/dashboard.md)."
                                                : " is not a page of the dashboard.")
                                     : "the request could not be served.",
                   api);
        return httplib::Server::HandlerResponse::Handled;
      }));
  svr.set_exception_handler([](const httplib::Request& req, httplib::Response& res,
                               std::exception_ptr ep) {
    const bool api = req.path.rfind("/api/", 0) == 0;
    try {
      std::rethrow_exception(ep);
    } catch (const ApiError& e) {
      send_error(res, e.status(), e.what(), api);
    } catch (const std::invalid_argument& e) {
      send_error(res, 400, e.what(), api);
    } catch (const std::exception& e) {
      std::cerr << "swarmgrid serve: " << req.method << " " << req.path << ": " << e.what() << "\n";
      send_error(res, 500, std::string("internal error: ") + e.what(), api);
    } catch (...) {
      send_error(res, 500, "internal error.", api);
    }
  });

  for (const Asset& a : assets()) {
    const std::string type(a.type);
    const std::string body(a.body);
    svr.Get(std::string(a.path), [type, body](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-cache");
      res.set_content(body, type);
    });
  }

  auto database = [&dbs](const std::string& text) -> Database& {
    const int64_t i = parse_id(text, "the database number");
    if (i >= static_cast<int64_t>(dbs.size())) {
      throw ApiError(404, "no database " + text + " (this dashboard serves " +
                              std::to_string(dbs.size()) + ": 0 to " +
                              std::to_string(dbs.size() - 1) + ").");
    }
    return *dbs[static_cast<size_t>(i)];
  };
  auto no_params = [](const httplib::Request& req, const std::string& what) {
    for (const auto& [k, v] : params_of(req)) {
      throw ApiError(400, "unknown parameter \"" + k + "\" (" + what + " takes none).");
    }
  };

  svr.Get("/api/dbs", [&](const httplib::Request& req, httplib::Response& res) {
    no_params(req, "/api/dbs");
    json out = json::array();
    for (size_t i = 0; i < dbs.size(); ++i) {
      std::lock_guard lock(dbs[i]->mutex);
      out.push_back({{"id", i}, {"path", dbs[i]->path}, {"name", dbs[i]->store->spec().name}});
    }
    send_json(res, dump(out));
  });
  svr.Get(R"(/api/db/([^/]+)/overview)", [&](const httplib::Request& req, httplib::Response& res) {
    Database& db = database(req.matches[1]);
    no_params(req, "overview");
    std::lock_guard lock(db.mutex);
    refresh(db);
    send_json(res, cached(db.overview, db.version.any_key(),
                          [&] { return dump(overview_json(*db.store, unix_now(), db.tally)); }));
  });
  svr.Get(R"(/api/db/([^/]+)/cells)", [&](const httplib::Request& req, httplib::Response& res) {
    Database& db = database(req.matches[1]);
    no_params(req, "cells");
    std::lock_guard lock(db.mutex);
    refresh(db);
    send_json(res, cached(db.by_query["cells"], db.version.results_key(),
                          [&] { return format_table(*cells_of(db), Format::json); }));
  });
  svr.Get(R"(/api/db/([^/]+)/best)", [&](const httplib::Request& req, httplib::Response& res) {
    Database& db = database(req.matches[1]);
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
  });
  svr.Get(R"(/api/db/([^/]+)/heatmap)", [&](const httplib::Request& req, httplib::Response& res) {
    Database& db = database(req.matches[1]);
    const Params params = params_of(req);
    std::string key = "heatmap";
    for (const auto& [k, v] : params) key += "&" + k + "=" + v;
    std::lock_guard lock(db.mutex);
    refresh(db);
    const std::string version = db.version.results_key();
    // Only valid requests are kept, and at most kMaxCachedQueries of them.
    auto it = db.by_query.find(key);
    if (it == db.by_query.end()) {
      if (db.by_query.size() >= kMaxCachedQueries) db.by_query.clear();
      it = db.by_query.emplace(key, Cached{}).first;
    }
    try {
      send_json(res, cached(it->second, version, [&] {
                  json out = heatmap_json(*db.store, params);
                  out["version"] = version;
                  return dump(out);
                }));
    } catch (...) {
      if (it->second.version.empty()) db.by_query.erase(it);
      throw;
    }
  });
  svr.Get(R"(/api/db/([^/]+)/cell)", [&](const httplib::Request& req, httplib::Response& res) {
    Database& db = database(req.matches[1]);
    std::lock_guard lock(db.mutex);
    refresh(db);
    send_json(res, dump(cell_json(*db.store, params_of(req), *cells_of(db))));
  });
  svr.Get(R"(/api/db/([^/]+)/job/([^/]+))",
          [&](const httplib::Request& req, httplib::Response& res) {
            Database& db = database(req.matches[1]);
            const int64_t id = parse_id(req.matches[2], "the job id");
            no_params(req, "job");
            std::lock_guard lock(db.mutex);
            refresh(db);
            send_json(res, dump(job_json(*db.store, id)));
          });
  svr.Get(R"(/api/db/([^/]+)/job/([^/]+)/snapshot\.png)", [&](const httplib::Request& req,
                                                              httplib::Response& res) {
    Database& db = database(req.matches[1]);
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
    const auto at = params.find("at");
    const double duration = job_scenario(spec, job).duration;
    std::string at_text = at != params.end() ? at->second : "";
    if (at_text.empty()) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "0,%g,%g,%g", duration / 4, duration / 2, duration);
      at_text = buf;
    }
    const std::vector<int64_t> steps = parse_snapshot_times(at_text, duration);
    int size = 220;
    if (const auto s = params.find("size"); s != params.end()) {
      const int64_t v = parse_id(s->second, "size");
      if (v < 64 || v > kMaxPanelPx) {
        throw ApiError(400, "size must be 64 to " + std::to_string(kMaxPanelPx) +
                                " pixels per panel, not " + s->second + ".");
      }
      size = static_cast<int>(v);
    }
    // The database by its path, the job by its key: both outlive a reopened store.
    std::string key = db.path + "\n" + job_key(spec, job) + "\n" + std::to_string(size);
    for (int64_t s : steps) {
      key += ',';
      key += std::to_string(s);
    }
    std::shared_ptr<const std::string> png = snapshots.find(key);
    if (!png) {
      std::lock_guard one_at_a_time(snapshots.simulate);
      png = snapshots.find(key);  // drawn while this request waited
      if (!png) {
        png = std::make_shared<const std::string>(snapshot_png(spec, job, steps, size, scratch));
        snapshots.put(key, png);
      }
    }
    res.set_header("Cache-Control", "private, max-age=3600");
    res.set_content(*png, "image/png");
  });

  bool bound = false;
  int port = bind.port;
  if (bind.port == 0) {
    port = svr.bind_to_any_port(bind.host);
    bound = port > 0;
  } else if (!port_taken(bind.host, bind.port)) {
    bound = svr.bind_to_port(bind.host, bind.port);
  }
  if (!bound) {
    std::filesystem::remove_all(scratch);
    throw std::invalid_argument("cannot listen on " + o.bind +
                                " (in use, or not an address of this machine).");
  }

  // SIGINT / SIGTERM stop the server from a thread of its own (httplib's stop() is not
  // async-signal-safe, so no signal handler calls it).
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::thread stopper([&] {
    int sig = 0;
    sigwait(&stop_signals, &sig);
    svr.stop();
  });

  const std::string shown =
      bind.host.find(':') != std::string::npos ? "[" + bind.host + "]" : bind.host;
  std::cout << "swarmgrid serve: http://" << shown << ":" << port << "/ (" << dbs.size()
            << (dbs.size() == 1 ? " database" : " databases") << ", read-only"
            << (token.empty() ? "" : ", token required") << ")" << std::endl;
  svr.listen_after_bind();
  // When listening ended for another reason than a signal, wake the stopper (blocked signals
  // left pending are discarded at exit).
  ::kill(::getpid(), SIGTERM);
  stopper.join();
  std::filesystem::remove_all(scratch);
  std::cout << "swarmgrid serve: stopped" << std::endl;
  return 0;
}

}  // namespace swarmgrid::serve
