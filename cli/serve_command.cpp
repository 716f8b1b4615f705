// `swarmgrid serve --db FILE [--db FILE…] [--bind HOST:PORT]`: the live dashboard, read-only.

#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "serve/serve.h"

namespace swarmgrid::cli {

Command add_serve_command(CLI::App& app) {
  auto o = std::make_shared<serve::ServeOptions>();
  CLI::App* sub = app.add_subcommand(
      "serve",
      "Serve a live dashboard of searches (overview, heatmap, cells, snapshots) and its JSON "
      "API; read-only.");
  sub->add_option("--db", o->dbs, "A search's SQLite file (repeatable), opened read-only")
      ->required()
      ->type_name("FILE");
  sub->add_option("--bind", o->bind,
                  "Address to listen on (default 127.0.0.1:8080; port 0 picks a free one)")
      ->type_name("HOST:PORT");
  sub->add_option("--token", o->token,
                  "Require this secret on /api/ requests (Authorization: Bearer, or ?token=); "
                  "needed to bind a non-loopback address")
      ->type_name("SECRET");
  sub->add_flag("--insecure", o->insecure,
                "Allow a non-loopback address without a token (anyone who reaches it reads the "
                "results)");
  sub->add_option("--threads", o->threads, "HTTP threads (default 16)")->type_name("N");
  return Command{sub, [o] { return serve::serve(*o); }};
}

}  // namespace swarmgrid::cli
