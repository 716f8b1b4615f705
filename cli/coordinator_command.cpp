// `swarmgrid coordinator`: serves a search's jobs to workers over ZeroMQ and stores results.

#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <zmq.hpp>

#include "cli/commands.h"
#include "cli/service_support.h"
#include "coordinator/coordinator.h"
#include "coordinator/zap.h"
#include "proto/endpoint.h"

namespace swarmgrid::cli {
namespace {

struct CoordinatorFlags {
  SearchFlags search;
  coordinator::Options options;
  std::string curve_secret, allow;
  bool insecure = false;
};

int run_coordinator(CoordinatorFlags& f) {
  f.options.progress = parse_progress(f.search.progress);
  const Spec spec = load_search_spec(f.search.preset, f.search.spec_file);
  if (f.curve_secret.empty() != f.allow.empty()) {
    throw InputError("give both --curve-secret and --allow, or neither.");
  }
  const bool curve = !f.curve_secret.empty();
  const std::string malformed = proto::endpoint_problem(f.options.bind, proto::EndpointUse::bind);
  if (!malformed.empty()) throw InputError(malformed);
  if (f.options.bind.rfind("inproc://", 0) == 0) {
    throw InputError("a coordinator cannot serve " + f.options.bind +
                     ": inproc:// reaches only threads of the same process (`swarmgrid run` "
                     "uses it); bind ipc://PATH or tcp://HOST:PORT.");
  }
  const std::string refusal =
      coordinator::plaintext_bind_refusal(f.options.bind, curve, f.insecure);
  if (!refusal.empty()) throw InputError(refusal);
  std::optional<proto::CurvePair> keys;
  std::set<std::string> allowed;
  if (curve) {
    if (!proto::curve_available()) {
      throw InputError("this libzmq was built without CURVE, so --curve-secret cannot be used.");
    }
    keys = proto::read_curve_secret(f.curve_secret);
    allowed = proto::read_allow_list(f.allow);
  }
  zmq::context_t context(1);
  // Before the socket binds, so that every handshake is checked.
  std::optional<coordinator::ZapHandler> zap;
  if (curve) zap.emplace(context, allowed, std::cerr);
  zmq::socket_t router = coordinator::listen(context, f.options.bind, keys ? &*keys : nullptr);
  install_stop_signals();
  // The bound endpoint, with the port libzmq chose when the bind asked for any (`*`): logged,
  // and kept in the run's provenance row for `swarmgrid status`.
  const std::string bound = coordinator::bound_endpoint(router);
  Store store = open_search(f.search.db, spec, "swarmgrid coordinator", bound, std::cerr);
  std::cerr << "coordinator: listening on " << bound
            << (curve ? " with CURVE, " + std::to_string(allowed.size()) + " allowed key(s)"
                      : std::string())
            << std::endl;
  const coordinator::Summary summary =
      coordinator::run(std::move(store), std::move(router), f.options, stop_requests(), std::cerr);
  return summary.exit_code;
}

}  // namespace

Command add_coordinator_command(CLI::App& app) {
  auto f = std::make_shared<CoordinatorFlags>();
  CLI::App* sub = app.add_subcommand(
      "coordinator", "Serve a search's jobs to workers over ZeroMQ and store their results.");
  sub->footer(
      "Start workers with `swarmgrid worker --connect ENDPOINT`. Restarting the coordinator on "
      "the same --db resumes the search; a spec that only adds axis values or seeds extends it. "
      "Exit status: 0 all jobs done, 2 bad input, 4 some jobs failed for good, 130 stopped by "
      "a signal (resumable). Examples:\n"
      "  swarmgrid coordinator --preset demo --db demo.db --bind ipc:///tmp/demo.sock\n"
      "  swarmgrid coordinator --spec my.json --db my.db --bind tcp://*:5555 --curve-secret "
      "keys/coordinator.key_secret --allow worker-keys/");
  add_search_flags(sub, f->search);
  sub->add_option("--bind", f->options.bind,
                  "Endpoint workers connect to: tcp://HOST:PORT (HOST an address, localhost, "
                  "[IPv6] or *; PORT or * for any free one) or ipc://PATH")
      ->type_name("ENDPOINT")
      ->capture_default_str();
  sub->add_option("--curve-secret", f->curve_secret,
                  "The coordinator's CURVE secret key file (swarmgrid keygen): encrypt and "
                  "authenticate")
      ->type_name("FILE");
  sub->add_option("--allow", f->allow,
                  "Workers' public keys: a directory of *.key files or a file of z85 keys, one "
                  "a line")
      ->type_name("DIR_OR_FILE");
  sub->add_flag("--insecure", f->insecure,
                "Serve a non-loopback endpoint without CURVE (anyone reaching it can join)");
  // Test knobs, hidden from --help: they make fault tests fast and observable (the Options
  // structs in coordinator/coordinator.h and worker/worker.h say what each does).
  sub->add_option("--heartbeat-ms", f->options.heartbeat_ms, "Heartbeat interval")->group("");
  sub->add_option("--progress-every-ms", f->options.progress_every_ms, "Progress line period")
      ->group("");
  sub->add_flag("--verbose", f->options.verbose, "One line per lease")->group("");
  return Command{sub, [f] { return run_coordinator(*f); }};
}

}  // namespace swarmgrid::cli
