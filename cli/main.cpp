// The single `swarmgrid` executable: parses arguments and dispatches to one command.

#include <CLI/CLI.hpp>
#include <cctype>
#include <exception>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "common/version.h"
#include "proto/messages.h"
#include "sim/version.h"
#include "sim/world.h"

namespace {

std::string version_text() {
  const swarmgrid::BuildInfo& info = swarmgrid::build_info();
  std::ostringstream out;
  out << "swarmgrid " << info.release << '\n'
      << "sim_version: " << swarmgrid::sim::kSimVersion << '\n'
      << "protocol_version: " << swarmgrid::proto::kProtocolVersion << '\n'
      << "compiler: " << info.compiler << '\n'
      << "flags: " << info.cxx_flags;
  return out.str();
}

// One line, whatever the message holds.
std::string one_line(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

// CLI11's messages ("The following argument was not expected: --x") as one sentence that says
// where to look next.
std::string parse_error_sentence(const CLI::ParseError& e, const std::string& command) {
  std::string text = one_line(e.what());
  // "Could not convert: --groups = 2.5" -> "invalid value 2.5 for --groups".
  const std::string convert = "Could not convert: ";
  if (text.rfind(convert, 0) == 0) {
    const std::string rest = text.substr(convert.size());
    if (auto eq = rest.find(" = "); eq != std::string::npos) {
      text = "invalid value " + rest.substr(eq + 3) + " for " + rest.substr(0, eq);
    }
  }
  // "--groups: 1 required G missing" -> "--groups needs a value".
  if (auto colon = text.find(": 1 required "); colon != std::string::npos && text.size() > 8 &&
                                               text.compare(text.size() - 8, 8, " missing") == 0) {
    text = text.substr(0, colon) + " needs a value";
  }
  if (text.size() > 1 && std::isupper(static_cast<unsigned char>(text[0])) &&
      std::islower(static_cast<unsigned char>(text[1]))) {
    text[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(text[0])));
  }
  while (!text.empty() && text.back() == '.') text.pop_back();
  return text + " (see '" + command + " --help').";
}

int fail(const std::string& message, int code) {
  std::cerr << "swarmgrid: " << one_line(message) << '\n';
  return code;
}

// A command line CLI11 refused, as one sentence and exit code 2 (0 for --help and --version,
// which CLI11 reports the same way).
int refuse_command_line(CLI::App& app, const CLI::ParseError& e,
                        const std::vector<swarmgrid::cli::Command>& commands, int argc,
                        char** argv) {
  if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) {
    return app.exit(e);  // --help, --version: printed on stdout, exit 0
  }
  std::string command = "swarmgrid";
  std::string names;
  for (const auto& c : commands) {
    if (c.app->parsed()) command += " " + c.app->get_name();
    names += (names.empty() ? "" : ", ") + c.app->get_name();
  }
  if (command == "swarmgrid" && dynamic_cast<const CLI::RequiredError*>(&e) != nullptr) {
    // No command chosen: an unknown option, no command at all, or a word that is not one.
    const std::vector<std::string> extras = app.remaining();
    if (!extras.empty() && !extras.front().empty() && extras.front()[0] == '-') {
      return fail("unknown argument " + extras.front() + " (see 'swarmgrid --help').", 2);
    }
    const bool typo = argc > 1 && argv[1][0] != '-';
    return fail((typo ? "unknown command \"" + std::string(argv[1]) + "\"; the commands are "
                      : "a command is required: ") +
                    names + " (see 'swarmgrid --help').",
                2);
  }
  if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) {
    // CLI11 lists extras in reverse; say them in the order the user typed them.
    std::vector<std::string> extras = app.remaining();
    for (const auto& c : commands) {
      if (c.app->parsed()) extras = c.app->remaining();
    }
    if (!extras.empty()) {
      std::string words;
      for (const std::string& w : extras) words += (words.empty() ? "" : " ") + w;
      return fail("unknown argument" + std::string(extras.size() > 1 ? "s " : " ") + words +
                      " (see '" + command + " --help').",
                  2);
    }
  }
  return fail(parse_error_sentence(e, command), 2);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "swarmgrid: grid searches over a simulated e-puck swarm (multitask "
      "self-aggregation)."};
  app.name("swarmgrid");
  app.set_version_flag("--version", version_text, "Print release, sim_version, compiler, flags");
  app.require_subcommand(1);

  // One line per command (see cli/commands.h).
  // clang-format off
  const std::vector<swarmgrid::cli::Command> commands = {
      swarmgrid::cli::add_simulate_command(app),
      swarmgrid::cli::add_presets_command(app),
      swarmgrid::cli::add_spec_command(app),
      swarmgrid::cli::add_status_command(app),
      swarmgrid::cli::add_query_command(app),
      swarmgrid::cli::add_heatmap_command(app),
      swarmgrid::cli::add_retry_command(app),
      swarmgrid::cli::add_run_command(app),
      swarmgrid::cli::add_coordinator_command(app),
      swarmgrid::cli::add_worker_command(app),
      swarmgrid::cli::add_keygen_command(app),
      swarmgrid::cli::add_render_command(app),
      swarmgrid::cli::add_report_command(app),
      swarmgrid::cli::add_serve_command(app),
  };
  // clang-format on

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return refuse_command_line(app, e, commands, argc, argv);
  }

  try {
    for (const auto& c : commands) {
      if (c.app->parsed()) return c.run();
    }
    return fail("no command given (see 'swarmgrid --help').", 2);
  } catch (const std::invalid_argument& e) {
    return fail(e.what(), 2);
  } catch (const swarmgrid::sim::ScenarioError& e) {
    return fail(e.what(), 2);
  } catch (const swarmgrid::cli::InputError& e) {
    return fail(e.what(), 2);
  } catch (const std::exception& e) {
    return fail(std::string("internal error: ") + e.what(), 1);
  }
}
