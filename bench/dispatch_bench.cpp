// Dispatch cost of the coordinator: a whole search over loopback TCP with the SQLite store
// enabled, served to in-process workers whose job runner does nothing (it returns a well-formed
// result at once). items_per_second is the coordinator's jobs/s: leases granted, results
// validated and committed in batches. The target is >= 5,000 jobs/s: real jobs take under a
// second each, so dispatch then stays below 1 % of a search's time.
//
//   build/dispatch_bench --benchmark_counters_tabular=true

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <thread>
#include <vector>

#include "bench/no_op_job.h"
#include "coordinator/coordinator.h"
#include "proto/messages.h"
#include "search/spec.h"
#include "sim/version.h"
#include "store/store.h"
#include "worker/worker.h"

namespace {

using namespace swarmgrid;
using bench::free_port;
using bench::no_op;

void BM_Dispatch(benchmark::State& state) {
  const int workers = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  // 101 cells x 200 seeds = 20,200 jobs.
  const Spec spec = bench::no_op_spec("dispatch-bench", 200);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("swarmgrid-dispatch-bench-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  int64_t jobs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const auto db = dir / "bench.db";
    std::filesystem::remove(db);
    std::filesystem::remove(dir / "bench.db-wal");
    std::filesystem::remove(dir / "bench.db-shm");
    zmq::context_t context(1);
    const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(free_port());
    zmq::socket_t router = coordinator::listen(context, endpoint);
    Store store = Store::open_for_spec(
        db, spec, current_provenance(proto::kProtocolVersion, "dispatch_bench"));
    std::atomic<int> stop{0};
    std::ostringstream quiet;
    std::vector<std::thread> pool;
    for (int w = 0; w < workers; ++w) {
      pool.emplace_back([&, w] {
        worker::Options o;
        o.endpoint = endpoint;
        o.threads = threads;
        o.name = "bench" + std::to_string(w);
        std::ostringstream log;
        worker::run(o, context, stop, log, no_op);
      });
    }
    coordinator::Options options;
    options.bind = endpoint;
    options.progress = coordinator::ProgressMode::none;
    state.ResumeTiming();
    const coordinator::Summary summary =
        coordinator::run(std::move(store), std::move(router), options, stop, quiet);
    state.PauseTiming();
    stop = 1;
    for (std::thread& t : pool) t.join();
    if (summary.done != summary.total) state.SkipWithError("the search did not finish");
    jobs += summary.total;
    state.ResumeTiming();
  }
  std::filesystem::remove_all(dir);
  state.SetItemsProcessed(jobs);
  state.counters["jobs"] = static_cast<double>(jobs) / static_cast<double>(state.iterations());
}

// {workers, threads per worker}
BENCHMARK(BM_Dispatch)
    ->Args({1, 8})
    ->Args({4, 4})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
