#pragma once

// The `swarmgrid` subcommands. Adding one = a new cli/<name>_command.cpp defining its add_*
// function, one declaration here, one line in main.cpp's command list, one line in
// cli/CMakeLists.txt.

#include <CLI/CLI.hpp>
#include <functional>
#include <stdexcept>

namespace swarmgrid::cli {

// A registered subcommand: the CLI11 sub-app (its options bound to state the action owns) and
// the action main() runs when that subcommand was chosen and parsing succeeded. The action
// returns the process exit code.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

// A mistake the user can fix (unreadable file, inconsistent flags). main() prints
// "swarmgrid: <sentence>" and exits 2, as it does for std::invalid_argument and
// sim::ScenarioError; any other exception exits 1.
class InputError : public std::runtime_error {
  using std::runtime_error::runtime_error;
};

Command add_simulate_command(CLI::App& app);
Command add_presets_command(CLI::App& app);
Command add_spec_command(CLI::App& app);
Command add_status_command(CLI::App& app);
Command add_query_command(CLI::App& app);
Command add_heatmap_command(CLI::App& app);
Command add_retry_command(CLI::App& app);
Command add_run_command(CLI::App& app);
Command add_coordinator_command(CLI::App& app);
Command add_worker_command(CLI::App& app);
Command add_keygen_command(CLI::App& app);
Command add_render_command(CLI::App& app);
Command add_report_command(CLI::App& app);
Command add_serve_command(CLI::App& app);

}  // namespace swarmgrid::cli
