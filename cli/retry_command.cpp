// `swarmgrid retry --db FILE`: failed jobs back to pending, so the next coordinator run redoes
// them.

#include <iostream>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "store/store.h"

namespace swarmgrid::cli {

Command add_retry_command(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "retry", "Put a search's failed jobs back to pending (attempts reset to 0).");
  auto db = std::make_shared<std::string>();
  sub->add_option("--db", *db, "The search's SQLite file")->required()->type_name("FILE");
  sub->footer("Refused while a coordinator holds the file; run the coordinator again afterwards.");
  return Command{sub, [db] {
                   Store store = Store::open_existing(*db, true);
                   const int64_t n = store.retry_failed();
                   std::cout << n << " failed job" << (n == 1 ? "" : "s") << " put back to pending";
                   if (n > 0) {
                     std::cout << "; start the coordinator (or 'swarmgrid run') on " << *db
                               << " to run them";
                   }
                   std::cout << ".\n";
                   return 0;
                 }};
}

}  // namespace swarmgrid::cli
