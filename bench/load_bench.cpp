// Load on one coordinator: N concurrent worker connections (threads, each a
// DEALER speaking the real protocol through proto/) with no-op jobs, against a coordinator with
// the SQLite store enabled, in this process. Prints jobs/s, the p50/p99 lease latency (REQUEST
// sent -> JOB received), the process's peak RSS (VmHWM: coordinator, writer and the client
// threads together) and checks with SQL that no job was lost or stored twice. A benchmark: it
// prints figures and asserts nothing about speed.
//
//   build/load_bench [--workers 200] [--seeds 100]

#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/no_op_job.h"
#include "coordinator/coordinator.h"
#include "proto/messages.h"
#include "proto/wire.h"
#include "search/spec.h"
#include "sim/version.h"
#include "store/store.h"

namespace {

using namespace swarmgrid;
using bench::free_port;
using bench::no_op;
using Clock = std::chrono::steady_clock;

int64_t vm_hwm_kib() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stoll(line.substr(6));
  }
  return -1;
}

// One fake worker connection: one thread, one job at a time, heartbeats every second.
void client(zmq::context_t& context, const std::string& endpoint, int index,
            std::vector<double>& latencies_us, std::atomic<int64_t>& jobs_run) {
  zmq::socket_t s(context, zmq::socket_type::dealer);
  s.set(zmq::sockopt::linger, 0);
  s.connect(endpoint);
  proto::Ready ready;
  ready.sim_version = sim::kSimVersion;
  ready.host = "load";
  ready.worker = "load" + std::to_string(index);
  ready.threads = 1;
  proto::send(s, ready);
  auto requested = Clock::now();
  auto last_sent = requested;
  bool waiting = false;
  while (true) {
    zmq_pollitem_t items[] = {{s.handle(), 0, ZMQ_POLLIN, 0}};
    zmq_poll(items, 1, 200);
    const auto now = Clock::now();
    if (now - last_sent > std::chrono::milliseconds(500)) {
      proto::send(s, proto::Heartbeat{});
      last_sent = now;
    }
    if (!(items[0].revents & ZMQ_POLLIN)) continue;
    proto::Envelope envelope;
    while (proto::receive(s, false, envelope)) {
      const proto::Message m = proto::decode(envelope.frames);
      if (std::holds_alternative<proto::Welcome>(m) && !waiting) {
        requested = Clock::now();
        proto::send(s, proto::Request{1});
        waiting = true;
      } else if (const auto* job = std::get_if<proto::Job>(&m)) {
        latencies_us.push_back(
            std::chrono::duration<double, std::micro>(Clock::now() - requested).count());
        proto::send(s, no_op(*job));
        ++jobs_run;
        requested = last_sent = Clock::now();
        proto::send(s, proto::Request{1});
      } else if (std::holds_alternative<proto::Done>(m) ||
                 std::holds_alternative<proto::Refuse>(m)) {
        return;
      }
    }
  }
}

int64_t scalar(sqlite3* db, const char* sql) {
  sqlite3_stmt* st = nullptr;
  int64_t n = -1;
  if (sqlite3_prepare_v2(db, sql, -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW)
    n = sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  int workers = 200, seeds = 100;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--workers") workers = std::stoi(argv[i + 1]);
    if (flag == "--seeds") seeds = std::stoi(argv[i + 1]);
  }
  const Spec spec = bench::no_op_spec("load-bench", seeds);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("swarmgrid-load-bench-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto db = dir / "load.db";

  zmq::context_t context(2);
  const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(free_port());
  zmq::socket_t router = coordinator::listen(context, endpoint);
  Store store =
      Store::open_for_spec(db, spec, current_provenance(proto::kProtocolVersion, "load_bench"));
  std::atomic<int> stop{0};
  std::atomic<int64_t> jobs_run{0};
  std::vector<std::vector<double>> latencies(static_cast<size_t>(workers));
  std::vector<std::thread> clients;
  for (int w = 0; w < workers; ++w) {
    clients.emplace_back(client, std::ref(context), endpoint, w,
                         std::ref(latencies[static_cast<size_t>(w)]), std::ref(jobs_run));
  }
  coordinator::Options options;
  options.bind = endpoint;
  options.progress = coordinator::ProgressMode::none;
  std::ostringstream log;
  const auto start = Clock::now();
  const coordinator::Summary summary =
      coordinator::run(std::move(store), std::move(router), options, stop, log);
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  for (std::thread& t : clients) t.join();

  std::vector<double> all;
  for (const auto& l : latencies) all.insert(all.end(), l.begin(), l.end());
  std::sort(all.begin(), all.end());
  const auto pct = [&](double p) {
    return all.empty() ? 0.0 : all[static_cast<size_t>(p * static_cast<double>(all.size() - 1))];
  };

  sqlite3* h = nullptr;
  sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr);
  const int64_t jobs = scalar(h, "SELECT count(*) FROM jobs");
  const int64_t results = scalar(h, "SELECT count(*) FROM results");
  const int64_t distinct = scalar(h, "SELECT count(DISTINCT job_id) FROM results");
  const int64_t missing = scalar(h,
                                 "SELECT count(*) FROM jobs j LEFT JOIN results r ON r.job_id = "
                                 "j.id WHERE r.id IS NULL");
  const int64_t by_workers = scalar(h, "SELECT count(DISTINCT worker) FROM results");
  sqlite3_close(h);
  std::filesystem::remove_all(dir);

  std::printf("load_bench: %d worker connections, %lld jobs, store enabled, loopback TCP\n",
              workers, static_cast<long long>(summary.total));
  std::printf("  wall %.2f s, %.0f jobs/s (coordinator run; %lld results sent by clients)\n",
              seconds, static_cast<double>(summary.total) / seconds,
              static_cast<long long>(jobs_run.load()));
  std::printf("  lease latency REQUEST->JOB: p50 %.0f us, p99 %.0f us, max %.0f us (%zu leases)\n",
              pct(0.5), pct(0.99), all.empty() ? 0.0 : all.back(), all.size());
  std::printf("  peak RSS (VmHWM, whole process): %.1f MiB\n",
              static_cast<double>(vm_hwm_kib()) / 1024.0);
  std::printf("  SQL: %lld jobs, %lld results, %lld distinct, %lld missing, %lld workers stored\n",
              static_cast<long long>(jobs), static_cast<long long>(results),
              static_cast<long long>(distinct), static_cast<long long>(missing),
              static_cast<long long>(by_workers));
  const bool ok = results == jobs && distinct == jobs && missing == 0 && summary.done == jobs;
  std::printf("  %s\n", ok ? "nothing lost or doubled" : "MISMATCH: jobs lost or doubled");
  return ok ? 0 : 1;
}
