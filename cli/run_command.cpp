// `swarmgrid run`: the one-machine way: a coordinator and a local worker in one process,
// talking over inproc://, with a progress bar and resume on the same --db.

#include <unistd.h>

#include <atomic>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <zmq.hpp>

#include "cli/commands.h"
#include "cli/service_support.h"
#include "coordinator/coordinator.h"
#include "worker/worker.h"

namespace swarmgrid::cli {
namespace {

struct RunFlags {
  SearchFlags search;
  int threads = 0;
  coordinator::Options coordinator;
  worker::Options worker;
};

int run_run(RunFlags& f) {
  check_threads(f.threads);
  f.coordinator.progress = parse_progress(f.search.progress);
  const Spec spec = load_search_spec(f.search.preset, f.search.spec_file);
  zmq::context_t context(1);
  const std::string endpoint = "inproc://swarmgrid-run-" + std::to_string(::getpid());
  zmq::socket_t router = coordinator::listen(context, endpoint);
  install_stop_signals();
  Store store = open_search(f.search.db, spec, "swarmgrid run", endpoint, std::cerr);

  f.coordinator.bind = endpoint;
  f.worker.endpoint = endpoint;
  f.worker.threads = f.threads;
  f.worker.name = "local";
  f.worker.heartbeat_ms = f.coordinator.heartbeat_ms;
  // The local worker lives exactly as long as the coordinator: it never gives up on it.
  f.worker.patience = std::chrono::hours(24 * 365);

  std::atomic<int> worker_stop{0};
  // The worker's own log lines are noise here: only its failures matter, and those reach the
  // coordinator's log as job errors.
  std::ostream null_log(nullptr);
  std::thread local([&] {
    try {
      worker::run(f.worker, context, worker_stop, null_log);
    } catch (const std::exception& e) {
      std::cerr << "swarmgrid: the local worker stopped: " << e.what() << std::endl;
    }
  });
  coordinator::Summary summary;
  try {
    summary = coordinator::run(std::move(store), std::move(router), f.coordinator, stop_requests(),
                               std::cerr);
  } catch (...) {
    worker_stop = 2;
    local.join();
    throw;
  }
  // Finished: the worker got DONE. Interrupted: it finishes its running jobs and leaves.
  worker_stop = std::max(1, stop_requests().load());
  local.join();
  return summary.exit_code;
}

}  // namespace

Command add_run_command(CLI::App& app) {
  auto f = std::make_shared<RunFlags>();
  CLI::App* sub = app.add_subcommand(
      "run", "Run a whole search on this machine: a coordinator and a local worker.");
  sub->footer(
      "Interrupt it (Ctrl-C) and run the same command again to resume. Exit status: 0 all "
      "jobs done, 2 bad input, 4 some jobs failed for good, 130 interrupted (resumable). "
      "Examples:\n"
      "  swarmgrid run --preset demo --db demo.db\n"
      "  swarmgrid run --spec my-search.json --db my.db --threads 4");
  add_search_flags(sub, f->search);
  sub->add_option("--threads", f->threads, "Simulation threads (default: every core)")
      ->type_name("N");
  // Test knobs, hidden from --help: they make fault tests fast and observable (the Options
  // structs in coordinator/coordinator.h and worker/worker.h say what each does).
  sub->add_option("--progress-every-ms", f->coordinator.progress_every_ms, "Progress line period")
      ->group("");
  sub->add_option("--test-job-delay-ms", f->worker.job_delay_ms, "Sleep before each job")
      ->group("");
  sub->add_option("--test-job-log", f->worker.job_log, "Append 'job seed' per simulation")
      ->group("");
  return Command{sub, [f] { return run_run(*f); }};
}

}  // namespace swarmgrid::cli
