// Does a dashboard slow the coordinator? The coordinator's dispatch rate (a whole search of
// no-op jobs over loopback TCP with the SQLite store, as dispatch_bench) while a real
// `swarmgrid serve` process on the same file answers N polling clients, each asking for the
// overview and the heatmap as the page does (every `interval` ms; 0 = as fast as it answers).
// Prints jobs/s and the requests served; asserts nothing about speed.
//
//   build/bench/serve_load_bench [--clients 50] [--interval-ms 2000] [--repeat 3]

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/no_op_job.h"
#include "coordinator/coordinator.h"
#include "proto/messages.h"
#include "search/spec.h"
#include "store/store.h"
#include "worker/worker.h"

// Last: httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen's headers (which
// the project's headers may include).
#include <httplib.h>

namespace {

using namespace swarmgrid;
using Clock = std::chrono::steady_clock;

// 21 x 21 cells x 200 seeds = 88,200 no-op jobs on two axes, so the heatmap has a grid.
Spec grid_spec() {
  return parse_spec(nlohmann::json::parse(R"({"name": "serve-load-bench",
    "scenario": {"groups": 3, "robots_per_group": 4, "arena": 100.0, "duration": 20.0},
    "axes": [{"field": "controller.vl2", "from": -1.0, "to": 1.0, "step": 0.1},
             {"field": "controller.vr2", "from": -1.0, "to": 1.0, "step": 0.1}],
    "seeds": 200})"));
}

struct Serve {
  pid_t pid = -1;
  int port = 0;
};

// `swarmgrid serve --db DB --bind 127.0.0.1:0`, its port read from the line it prints.
Serve start_serve(const std::string& db, const std::filesystem::path& log) {
  Serve s;
  s.pid = fork();
  if (s.pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execl(SWARMGRID_EXE, SWARMGRID_EXE, "serve", "--db", db.c_str(), "--bind", "127.0.0.1:0",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 600 && s.port == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    const auto at = text.str().find("http://127.0.0.1:");
    if (at != std::string::npos) s.port = std::stoi(text.str().substr(at + 17));
  }
  return s;
}

struct Round {
  double jobs_per_second = 0;
  int64_t requests = 0, failed_requests = 0;
};

Round run_round(int clients, int interval_ms, const std::filesystem::path& dir) {
  const auto db = dir / "bench.db";
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(db.string() + ext);
  zmq::context_t context(1);
  const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(bench::free_port());
  zmq::socket_t router = coordinator::listen(context, endpoint);
  Store store = Store::open_for_spec(
      db, grid_spec(), current_provenance(proto::kProtocolVersion, "serve_load_bench"));
  Serve serve;
  if (clients > 0) {
    serve = start_serve(db.string(), dir / "serve.log");
    if (serve.port == 0) {
      std::cerr << "serve did not start\n";
      std::exit(1);
    }
  }
  std::atomic<bool> stop_polling{false};
  std::atomic<int64_t> requests{0}, failed{0};
  std::vector<std::thread> pollers;
  for (int c = 0; c < clients; ++c) {
    pollers.emplace_back([&, c] {
      httplib::Client http("127.0.0.1", serve.port);
      http.set_keep_alive(true);
      // Clients start spread over one interval, as pages opened at different times.
      if (interval_ms > 0)
        std::this_thread::sleep_for(std::chrono::milliseconds(interval_ms * c / clients));
      while (!stop_polling) {
        for (const char* path : {"/api/db/0/overview", "/api/db/0/heatmap"}) {
          auto r = http.Get(path);
          ++requests;
          if (!r || r->status != 200) ++failed;
        }
        if (interval_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(interval_ms));
      }
    });
  }
  std::atomic<int> stop{0};
  std::vector<std::thread> workers;
  for (int w = 0; w < 4; ++w) {
    workers.emplace_back([&, w] {
      worker::Options o;
      o.endpoint = endpoint;
      o.threads = 4;
      o.name = "bench" + std::to_string(w);
      std::ostringstream log;
      worker::run(o, context, stop, log, bench::no_op);
    });
  }
  coordinator::Options options;
  options.bind = endpoint;
  options.progress = coordinator::ProgressMode::none;
  std::ostringstream quiet;
  const auto t0 = Clock::now();
  const coordinator::Summary summary =
      coordinator::run(std::move(store), std::move(router), options, stop, quiet);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  stop = 1;
  for (std::thread& t : workers) t.join();
  stop_polling = true;
  for (std::thread& t : pollers) t.join();
  if (serve.pid > 0) {
    kill(serve.pid, SIGTERM);
    waitpid(serve.pid, nullptr, 0);
  }
  if (summary.done != summary.total) std::cerr << "the search did not finish\n";
  return {static_cast<double>(summary.total) / seconds, requests, failed};
}

}  // namespace

int main(int argc, char** argv) {
  int clients = 50, interval_ms = 2000, repeat = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    const int v = std::stoi(argv[i + 1]);
    if (flag == "--clients")
      clients = v;
    else if (flag == "--interval-ms")
      interval_ms = v;
    else if (flag == "--repeat")
      repeat = v;
  }
  const auto dir = std::filesystem::temp_directory_path() /
                   ("swarmgrid-serve-load-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  // Alternate with and without the dashboard so that machine load falls on both alike.
  for (int r = 0; r < repeat; ++r) {
    for (int with : {0, 1}) {
      const Round round = run_round(with ? clients : 0, interval_ms, dir);
      std::printf(
          "round %d, %2d polling clients (every %d ms): %8.0f jobs/s, %lld requests "
          "served (%lld failed)\n",
          r + 1, with ? clients : 0, interval_ms, round.jobs_per_second,
          static_cast<long long>(round.requests), static_cast<long long>(round.failed_requests));
      std::fflush(stdout);
    }
  }
  std::filesystem::remove_all(dir);
  return 0;
}
