#pragma once

// report.md, section by section, from what write_report gathered (internal to report/).

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "analysis/controllers.h"
#include "analysis/convergence.h"
#include "analysis/paper.h"
#include "analysis/table.h"
#include "analysis/validation.h"
#include "report/options.h"
#include "store/store.h"

namespace swarmgrid {

// What report.md says about one database.
struct DbSummary {
  std::string path, name, description, release;
  int sim_version = 0, protocol_version = 0;
  Counts counts;
  int runs = 0;
  double created_at = 0, finished_at = 0;
  double wall = 0;         // sum over coordinator runs of their durations, s
  double sim_seconds = 0;  // sum of results.wall_seconds
  std::string compiler, flags, command_line;
  std::vector<WorkerRow> workers;
  nlohmann::json spec_json;
};
DbSummary summarize(Store& store);

// What report.md says about one method search (report/method_section.cpp).
struct MethodFindings {
  DbSummary summary;
  Table top;                       // query_best's ten best candidates
  std::optional<size_t> best_row;  // the strategy's answer in `all` (strategy_best = 1)
  Table all;                       // every candidate (query_best, top 0)
  std::vector<ConvergencePoint> curve;
};
// The "Method searches" section; empty when there are none.
std::string method_section(const std::vector<MethodFindings>& methods,
                           const std::vector<ConvergenceReference>& references);

// "- Database: …", the method, space, seeds and scenario of one database, as a list.
void what_was_run(std::ostream& md, const DbSummary& s);

// A controller the report knows by name: P, the grid's best cell, a method's answer, a mirror.
struct NamedController {
  std::string label;
  sim::Controller controller;
};
// What report.md says about one database of controllers compared on the same seeds
// (report/comparison_section.cpp).
struct ComparisonFindings {
  DbSummary summary;
  std::vector<ControllerRuns> runs;
  std::vector<NamedController> names;
  // The method searches' answers (strategy_best), the controllers the verdicts are about.
  struct Best {
    std::string label, method;
    sim::Controller controller;
    bool finished = true;  // the search's last strategy state is finished: its answer is final
  };
  std::vector<Best> bests;
};
// One "Confirmation" (one configuration) or "Generalisation" (several) section per database.
std::string comparison_section(const std::vector<ComparisonFindings>& comparisons);
// The table of that section as CSV (columns in docs/report.md).
std::string comparison_csv(const ComparisonFindings& comparison);

// Everything the report found; unset parts were not in the databases.
struct ReportFindings {
  std::optional<DbSummary> grid, validation;
  std::optional<GridFacts> grid_facts;
  std::vector<ValidationRow> validation_rows;
  std::vector<MethodFindings> methods;
  std::vector<ConvergenceReference> references;  // from the grid, for the convergence figure
  std::vector<ComparisonFindings> comparisons;
};

std::string report_markdown(const ReportOptions& options, const ReportFindings& findings,
                            const std::string& notes);

}  // namespace swarmgrid
