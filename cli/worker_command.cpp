// `swarmgrid worker`: a stateless worker that runs a coordinator's jobs on N threads.

#include <iostream>
#include <memory>
#include <string>
#include <zmq.hpp>

#include "cli/commands.h"
#include "cli/service_support.h"
#include "proto/endpoint.h"
#include "worker/worker.h"

namespace swarmgrid::cli {
namespace {

struct WorkerFlags {
  worker::Options options;
  std::string patience = "10m";
  std::string curve_secret, coordinator_key;
  CLI::Option* name_option = nullptr;
};

int run_worker(WorkerFlags& f) {
  f.options.patience = parse_duration(f.patience, "--patience");
  if (f.options.patience.count() <= 0) {
    throw InputError("--patience must be longer than 0, e.g. 500ms or 30s.");
  }
  if (f.name_option->count() > 0 && f.options.name.empty()) {
    throw InputError("--name must not be empty: it is the worker's identity in the results.");
  }
  if (f.options.endpoint.rfind("inproc://", 0) == 0) {
    throw InputError("a worker cannot connect to " + f.options.endpoint +
                     ": inproc:// reaches only threads of the same process; connect to the "
                     "coordinator's ipc://PATH or tcp://HOST:PORT.");
  }
  check_threads(f.options.threads);
  if (f.options.heartbeat_ms <= 0) throw InputError("--heartbeat-ms must be positive.");
  const std::string malformed =
      proto::endpoint_problem(f.options.endpoint, proto::EndpointUse::connect);
  if (!malformed.empty()) throw InputError(malformed);
  if (f.curve_secret.empty() != f.coordinator_key.empty()) {
    throw InputError("give both --curve-secret and --coordinator-key, or neither.");
  }
  if (!f.curve_secret.empty()) {
    if (!proto::curve_available()) {
      throw InputError("this libzmq was built without CURVE, so --curve-secret cannot be used.");
    }
    f.options.curve = proto::read_curve_secret(f.curve_secret);
    f.options.coordinator_key = proto::read_curve_public(f.coordinator_key);
  }
  install_stop_signals();
  zmq::context_t context(1);
  const int code = worker::run(f.options, context, stop_requests(), std::cerr);
  if (stop_requests().load() >= 2) {
    // Handed back: the abandoned simulation threads need not finish. But the BYE saying so
    // must leave first: closing the context waits for it (the socket's linger, 1 s at most);
    // _Exit alone would drop it, and the coordinator would count the jobs as failed attempts.
    context.close();
    std::cerr.flush();
    std::_Exit(code);
  }
  return code;
}

}  // namespace

Command add_worker_command(CLI::App& app) {
  auto f = std::make_shared<WorkerFlags>();
  CLI::App* sub =
      app.add_subcommand("worker", "Run a coordinator's simulation jobs on this machine's cores.");
  sub->footer(
      "The worker keeps exactly --threads jobs in flight. If the coordinator goes silent it "
      "reconnects with backoff (1 s to 32 s) and gives up after --patience. SIGTERM: finish "
      "the running jobs, report them, exit (a second SIGTERM hands them back at once). Exit "
      "status: 0 search finished or stopped, 2 bad input, 3 no coordinator within --patience, "
      "4 refused by the coordinator. Examples:\n"
      "  swarmgrid worker --connect ipc:///tmp/demo.sock\n"
      "  swarmgrid worker --connect tcp://head:5555 --threads 8 --curve-secret "
      "keys/node1.key_secret --coordinator-key keys/coordinator.key");
  sub->add_option("--connect", f->options.endpoint,
                  "The coordinator's endpoint, e.g. tcp://HOST:5555 or ipc://PATH")
      ->type_name("ENDPOINT")
      ->required();
  sub->add_option("--threads", f->options.threads, "Simulation threads (default: every core)")
      ->type_name("N");
  sub->add_option("--patience", f->patience,
                  "How long to keep retrying without a coordinator (e.g. 30s, 10m, 2h)")
      ->type_name("DURATION")
      ->capture_default_str();
  f->name_option =
      sub->add_option("--name", f->options.name,
                      "The worker's identity: in the coordinator's log, the workers table, "
                      "results.worker and jobs.lease_holder; unique among live workers "
                      "(default host/pid)")
          ->type_name("NAME");
  sub->add_option("--curve-secret", f->curve_secret,
                  "This worker's CURVE secret key file (swarmgrid keygen)")
      ->type_name("FILE");
  sub->add_option("--coordinator-key", f->coordinator_key,
                  "The coordinator's CURVE public key file (its NAME.key)")
      ->type_name("FILE");
  // Test knobs, hidden from --help: they make fault tests fast and observable (the Options
  // structs in coordinator/coordinator.h and worker/worker.h say what each does).
  sub->add_option("--heartbeat-ms", f->options.heartbeat_ms, "Heartbeat before WELCOME")->group("");
  sub->add_option("--backoff-initial-ms", f->options.backoff_initial_ms, "First retry delay")
      ->group("");
  sub->add_option("--fake-protocol-version", f->options.protocol_version, "Claim a protocol")
      ->group("");
  sub->add_option("--fake-sim-version", f->options.sim_version, "Claim a sim_version")->group("");
  sub->add_option("--test-job-delay-ms", f->options.job_delay_ms, "Sleep before each job")
      ->group("");
  sub->add_option("--test-job-log", f->options.job_log, "Append 'job seed' per simulation")
      ->group("");
  sub->add_flag("--verbose", f->options.verbose, "One line per job")->group("");
  return Command{sub, [f] { return run_worker(*f); }};
}

}  // namespace swarmgrid::cli
