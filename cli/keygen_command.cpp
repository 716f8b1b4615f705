// `swarmgrid keygen`: a CURVE key pair for the coordinator or a worker (docs/service.md).

#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "cli/commands.h"
#include "proto/curve.h"

namespace swarmgrid::cli {
namespace {

struct KeygenFlags {
  std::string out, name = "swarmgrid";
};

int run_keygen(const KeygenFlags& f) {
  if (f.name.empty() || f.name.find('/') != std::string::npos) {
    throw InputError("--name must be a file name without '/', not \"" + f.name + "\".");
  }
  if (!proto::curve_available()) {
    throw InputError("this libzmq was built without CURVE, so no keys can be made.");
  }
  const proto::CurvePair pair = proto::generate_curve_pair();
  proto::write_curve_pair(f.out, f.name, pair);
  std::cout << "wrote " << f.out << "/" << f.name << ".key (public: " << pair.public_key << ") and "
            << f.out << "/" << f.name << ".key_secret (secret, mode 0600)" << std::endl;
  return 0;
}

}  // namespace

Command add_keygen_command(CLI::App& app) {
  auto f = std::make_shared<KeygenFlags>();
  CLI::App* sub =
      app.add_subcommand("keygen", "Write a CURVE key pair for the coordinator or a worker.");
  sub->footer(
      "Writes DIR/NAME.key (the public key, one z85 line; give it to the other side) and "
      "DIR/NAME.key_secret (the secret key, mode 0600; keep it). The coordinator takes "
      "--curve-secret coordinator.key_secret --allow DIR_OF_WORKER_KEYS; a worker takes "
      "--curve-secret worker.key_secret --coordinator-key coordinator.key.");
  sub->add_option("--out", f->out, "Directory for the key files (created if missing)")
      ->type_name("DIR")
      ->required();
  sub->add_option("--name", f->name, "Base name of the key files")
      ->type_name("NAME")
      ->capture_default_str();
  return Command{sub, [f] { return run_keygen(*f); }};
}

}  // namespace swarmgrid::cli
