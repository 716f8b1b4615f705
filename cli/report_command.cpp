// `swarmgrid report --db FILE [--db FILE …] --out DIR`: the paper's figures, tables and a
// markdown report from a grid database, a validation database, or both (docs/report.md).

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/scenario_flags.h"
#include "report/report.h"

namespace swarmgrid::cli {
namespace {

struct ReportCliOptions {
  std::vector<std::string> dbs;
  std::string out, notes, snapshot_seed = "1";
  bool no_snapshots = false;
};

int run_report(const ReportCliOptions& o) {
  ReportOptions options;
  options.dbs = o.dbs;
  options.out_dir = o.out;
  options.notes_file = o.notes;
  options.snapshots = !o.no_snapshots;
  options.snapshot_seed = parse_seed(o.snapshot_seed);
  const std::vector<std::string> files = write_report(options);
  std::cout << "wrote " << files.size() << " files to " << o.out << ":";
  for (const std::string& f : files) std::cout << ' ' << f;
  std::cout << '\n';
  return 0;
}

}  // namespace

Command add_report_command(CLI::App& app) {
  auto o = std::make_shared<ReportCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "report",
      "Write the paper's figures, CSVs and report.md from grid, validation, method-search and "
      "controller-comparison databases.");
  sub->footer(
      "A database sweeping controller.vl2 and controller.vr2 gives heatmap.png/.svg and "
      "cells.csv; one with a time series gives validation_u.png, validation_pc.png and "
      "validation.csv; method searches give convergence.png/.svg; controllers zipped in one axis "
      "give confirmation.csv or generalisation.csv with their verdicts. snapshots.png is "
      "simulated directly. See docs/report.md.");
  sub->add_option("--db", o->dbs,
                  "A search's SQLite file (repeatable: a grid, a validation, method searches, a "
                  "confirmation, a generalisation)")
      ->required()
      ->type_name("FILE");
  sub->add_option("--out", o->out, "Directory to write into (created if needed)")
      ->required()
      ->type_name("DIR");
  sub->add_option("--notes", o->notes, "Markdown appended to report.md as its Discussion")
      ->type_name("FILE.md");
  sub->add_option("--snapshot-seed", o->snapshot_seed, "Seed of the snapshots run (default 1)")
      ->type_name("K");
  sub->add_flag("--no-snapshots", o->no_snapshots,
                "Skip snapshots.png (it simulates 5 x 30 robots for 2400 s)");
  return Command{sub, [o] { return run_report(*o); }};
}

}  // namespace swarmgrid::cli
