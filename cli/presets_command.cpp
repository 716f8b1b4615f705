// `swarmgrid presets`: the built-in search presets with their job counts.

#include <algorithm>
#include <iostream>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "search/spec.h"

namespace swarmgrid::cli {

Command add_presets_command(CLI::App& app) {
  CLI::App* sub =
      app.add_subcommand("presets", "List the built-in search presets (name, jobs, description).");
  sub->footer("Print one in full with 'swarmgrid spec show NAME'; spec files: docs/spec.md.");
  return Command{sub, [] {
                   size_t width = 4;
                   for (const PresetInfo& p : presets()) width = std::max(width, p.name.size());
                   std::cout << "NAME" << std::string(width - 4, ' ') << "  "
                             << "     JOBS"
                             << "  DESCRIPTION\n";
                   for (const PresetInfo& p : presets()) {
                     const Spec spec = load_preset(p.name);
                     const std::string jobs = std::to_string(spec.jobs());
                     std::cout << p.name << std::string(width - p.name.size(), ' ') << "  "
                               << std::string(9 - std::min<size_t>(9, jobs.size()), ' ') << jobs
                               << "  " << p.description << '\n';
                   }
                   return 0;
                 }};
}

}  // namespace swarmgrid::cli
