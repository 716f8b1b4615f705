#include <arpa/inet.h>
#include <netdb.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <thread>

#include "serve/api.h"
#include "serve/assets.h"
#include "serve/http.h"
#include "serve/routes.h"
#include "serve/serve.h"

// Last: httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen's headers (which
// the project's headers may include).
#include <httplib.h>

namespace swarmgrid::serve {
namespace {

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

// A temporary folder for the PNGs cairo writes; the caller removes it.
std::string make_scratch() {
  std::string scratch =
      (std::filesystem::temp_directory_path() / "swarmgrid-serve-XXXXXX").string();
  if (mkdtemp(scratch.data()) == nullptr) {
    throw std::runtime_error(std::string("cannot create a temporary directory: ") +
                             std::strerror(errno) + ".");
  }
  return scratch;
}

void configure(httplib::Server& svr, int threads) {
  svr.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<size_t>(threads)); };
  // One request per connection: httplib gives each open connection a thread, so 50 idle
  // keep-alive pages would hold 50 threads while new requests queue.
  svr.set_keep_alive_max_count(1);
  svr.set_read_timeout(5, 0);
  svr.set_write_timeout(5, 0);
  svr.set_payload_max_length(64 * 1024);
}

// Before any route: security headers, GET only, loopback names only on a loopback bind, and
// the token for the API when one is set.
void add_guards(httplib::Server& svr, bool loopback, const std::string& token) {
  svr.set_pre_routing_handler([loopback, token](const httplib::Request& req,
                                                httplib::Response& res) {
    const bool api = is_api_path(req.path);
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
}

// Errors as sentences: a missing page or endpoint, and an exception of a handler (4xx for the
// client's mistakes, 500 with the reason otherwise).
void add_error_handlers(httplib::Server& svr) {
  svr.set_error_handler(
      httplib::Server::HandlerWithResponse([](const httplib::Request& req, httplib::Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        const bool api = is_api_path(req.path);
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
}

// The page and its scripts, compiled in.
void add_pages(httplib::Server& svr) {
  for (const Asset& a : assets()) {
    const std::string type(a.type);
    const std::string body(a.body);
    svr.Get(std::string(a.path), [type, body](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-cache");
      res.set_content(body, type);
    });
  }
}

// Binds `bind` (port 0: any free port) and returns the port, or throws with a sentence.
int bind_server(httplib::Server& svr, const BindAddress& bind, const std::string& text) {
  bool bound = false;
  int port = bind.port;
  if (bind.port == 0) {
    port = svr.bind_to_any_port(bind.host);
    bound = port > 0;
  } else if (!port_taken(bind.host, bind.port)) {
    bound = svr.bind_to_port(bind.host, bind.port);
  }
  if (!bound) {
    throw std::invalid_argument("cannot listen on " + text +
                                " (in use, or not an address of this machine).");
  }

  return port;
}

// Serves until SIGINT or SIGTERM; says `announcement` once those stop it cleanly.
void listen_until_signal(httplib::Server& svr, const std::string& announcement) {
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

  std::cout << announcement << std::endl;
  svr.listen_after_bind();
  // When listening ended for another reason than a signal, wake the stopper (blocked signals
  // left pending are discarded at exit).
  ::kill(::getpid(), SIGTERM);
  stopper.join();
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
  Dashboard dashboard;
  open_databases(dashboard, o.dbs);
  dashboard.scratch = make_scratch();

  httplib::Server svr;
  configure(svr, o.threads);
  add_guards(svr, bind.loopback, o.token);
  add_error_handlers(svr);
  add_pages(svr);
  add_api_routes(svr, dashboard);
  int port = 0;
  try {
    port = bind_server(svr, bind, o.bind);
  } catch (...) {
    std::filesystem::remove_all(dashboard.scratch);
    throw;
  }

  const std::string shown =
      bind.host.find(':') != std::string::npos ? "[" + bind.host + "]" : bind.host;
  const size_t n = dashboard.dbs.size();
  listen_until_signal(svr, "swarmgrid serve: http://" + shown + ":" + std::to_string(port) + "/ (" +
                               std::to_string(n) + (n == 1 ? " database" : " databases") +
                               ", read-only" + (o.token.empty() ? "" : ", token required") + ")");
  std::filesystem::remove_all(dashboard.scratch);
  std::cout << "swarmgrid serve: stopped" << std::endl;
  return 0;
}

}  // namespace swarmgrid::serve
