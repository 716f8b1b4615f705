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
  std::string preset, spec_file, db;
  int threads = 0;
  std::string progress = "auto";
  coordinator::Options coordinator;
  worker::Options worker;
};

int run_run(RunFlags& f) {
  if (f.threads < 0 || f.threads > proto::kMaxThreads) {
    throw InputError("--threads must be from 0 (every core) to " +
                     std::to_string(proto::kMaxThreads) + ".");
  }
  if (f.progress == "auto") {
    f.coordinator.progress = coordinator::ProgressMode::automatic;
  } else if (f.progress == "bar") {
    f.coordinator.progress = coordinator::ProgressMode::bar;
  } else if (f.progress == "lines") {
    f.coordinator.progress = coordinator::ProgressMode::lines;
  } else if (f.progress == "none") {
    f.coordinator.progress = coordinator::ProgressMode::none;
  } else {
    throw InputError("--progress must be auto, bar, lines or none, not \"" + f.progress + "\".");
  }
  const Spec spec = load_search_spec(f.preset, f.spec_file);
  zmq::context_t context(1);
  const std::string endpoint = "inproc://swarmgrid-run-" + std::to_string(::getpid());
  zmq::socket_t router = coordinator::listen(context, endpoint);
  Store store = open_search(f.db, spec, "swarmgrid run", std::cerr);
  install_stop_signals();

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
      "jobs done, 2 bad input, 4 some jobs failed for good, 130 interrupted (resumable).");
  sub->add_option("--preset", f->preset, "A built-in search (`swarmgrid presets`)")
      ->type_name("NAME");
  sub->add_option("--spec", f->spec_file, "A search spec file (docs/spec.md)")
      ->type_name("FILE.json");
  sub->add_option("--db", f->db, "The results database (created, resumed or extended)")
      ->type_name("FILE")
      ->required();
  sub->add_option("--threads", f->threads, "Simulation threads (default: every core)")
      ->type_name("N");
  sub->add_option("--progress", f->progress,
                  "auto (a bar on a terminal, lines otherwise), bar, lines or none")
      ->type_name("MODE")
      ->capture_default_str();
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
