// `swarmgrid query cells|jobs --db FILE`: per-cell aggregates or raw rows, as a table, CSV or
// JSON.

#include <iostream>
#include <memory>
#include <string>

#include "analysis/best.h"
#include "analysis/cells.h"
#include "cli/commands.h"
#include "render/render.h"

namespace swarmgrid::cli {
namespace {

struct QueryOptions {
  std::string db;
  std::string format;
  bool all = false;
  int64_t top = 10;
  int64_t min_n = 1;
};

}  // namespace

Command add_query_command(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("query", "Query a search's results.");
  sub->require_subcommand(1);
  sub->footer(
      "The columns are documented in docs/schema.md. Examples:\n"
      "  swarmgrid query cells --db demo.db\n"
      "  swarmgrid query cells --db demo.db --format csv > cells.csv\n"
      "  swarmgrid query jobs --db demo.db --all --format json");
  auto cells = std::make_shared<QueryOptions>();
  auto jobs = std::make_shared<QueryOptions>();
  cells->format = "table";
  jobs->format = "table";  // every query prints a table unless asked for csv or json
  CLI::App* c = sub->add_subcommand(
      "cells",
      "One row per parameter cell: axis columns, n, mean_cost, std_cost (sample), "
      "sem_cost, min_cost, mean_pc.");
  c->add_option("--db", cells->db, "The search's SQLite file")->required()->type_name("FILE");
  c->add_option("--format", cells->format, "table (default), csv or json")->type_name("FORMAT");
  CLI::App* j = sub->add_subcommand(
      "jobs", "One row per job with a result: axis columns, seed and every metric.");
  j->add_option("--db", jobs->db, "The search's SQLite file")->required()->type_name("FILE");
  j->add_option("--format", jobs->format, "table (default), csv or json")->type_name("FORMAT");
  j->add_flag("--all", jobs->all, "Include jobs without a result (pending, running, failed)");
  auto best = std::make_shared<QueryOptions>();
  best->format = "table";
  CLI::App* b = sub->add_subcommand(
      "best",
      "The best candidates (a method search) or cells (a grid), lowest mean cost first: "
      "candidate, the searched columns, generation, phase, n, mean_cost, ln_mean_cost, "
      "sem_cost, strategy_best.");
  b->add_option("--db", best->db, "The search's SQLite file")->required()->type_name("FILE");
  b->add_option("--top", best->top, "How many rows (default 10; 0: all)")
      ->type_name("K")
      ->check(CLI::NonNegativeNumber);
  b->add_option("--min-n", best->min_n, "Only candidates with at least N results (default 1)")
      ->type_name("N")
      ->check(CLI::PositiveNumber);
  b->add_option("--format", best->format, "table (default), csv or json")->type_name("FORMAT");
  return Command{sub, [c, cells, jobs, b, best] {
                   if (b->parsed()) {
                     const Format format = parse_format(best->format);
                     Store store = Store::open_existing(best->db, false);
                     std::cout << format_table(query_best(store, best->top, best->min_n), format);
                   } else if (c->parsed()) {
                     const Format format = parse_format(cells->format);
                     Store store = Store::open_existing(cells->db, false);
                     std::cout << format_table(query_cells(store), format);
                   } else {
                     const Format format = parse_format(jobs->format);
                     Store store = Store::open_existing(jobs->db, false);
                     std::cout << format_table(query_jobs(store, jobs->all), format);
                   }
                   return 0;
                 }};
}

}  // namespace swarmgrid::cli
