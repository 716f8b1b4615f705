// `swarmgrid simulate`: one job (scenario, seed) run to its end, printed as one JSON object.

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "cli/commands.h"
#include "cli/scenario_flags.h"
#include "common/text.h"
#include "search/scenario_json.h"
#include "sim/run.h"

namespace swarmgrid::cli {
namespace {

struct SimulateOptions {
  ScenarioFlags scenario;
  std::string series_file;
  double every = 0;
  bool print_scenario = false;

  CLI::Option* series_opt = nullptr;
  CLI::Option* every_opt = nullptr;
};

void write_series(const std::string& path, const sim::Scenario& scenario,
                  const std::vector<sim::SeriesRow>& rows) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "w"), std::fclose);
  if (!file) throw InputError("cannot write " + path + ": " + std::strerror(errno) + ".");
  std::FILE* f = file.get();
  std::fputs("t,d,u,pc", f);
  for (int k = 0; k < scenario.groups; ++k) std::fprintf(f, ",pc_g%d", k);
  std::fputc('\n', f);
  // Shortest form that reads back to the same bits (as in the JSON): 0.1, not 0.10000000000000001.
  auto put = [f](double v, bool comma) {
    if (comma) std::fputc(',', f);
    std::fputs(shortest_text(v).c_str(), f);
  };
  for (const sim::SeriesRow& row : rows) {
    // Rows fall on whole control periods; print t as the nearest double to k·0.1 s, so that
    // 30 periods read "3" rather than the product 30 * 0.1 = 3.0000000000000004.
    put(static_cast<double>(std::llround(row.t / sim::epuck::kControlPeriod)) / 10.0, false);
    for (double v : {row.d, row.u, row.pc}) put(v, true);
    for (double pc : row.pc_groups) put(pc, true);
    std::fputc('\n', f);
  }
  if (std::fflush(f) != 0 || std::ferror(f)) {
    throw InputError("cannot write " + path + ": " + std::strerror(errno) + ".");
  }
}

int run_simulate(const SimulateOptions& o) {
  const bool has_series = o.series_opt->count() > 0;
  const bool has_every = o.every_opt->count() > 0;
  if (has_series != has_every) {
    throw std::invalid_argument(
        "--series and --every go together: give both, e.g. --series out.csv --every 10.");
  }
  if (has_every && !(std::isfinite(o.every) && o.every > 0)) {
    throw std::invalid_argument("--every must be a positive number of simulated seconds.");
  }
  const sim::Scenario scenario = build_scenario(o.scenario);
  const uint64_t seed = parse_seed(o.scenario.seed);
  if (o.print_scenario) {
    std::cout << scenario_to_ordered_json(scenario).dump(2) << '\n';
    return 0;
  }

  sim::RunOptions options;
  options.series_every = has_every ? o.every : 0;
  const auto start = std::chrono::steady_clock::now();
  const sim::RunResult r = sim::run(scenario, seed, options);
  const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - start;
  if (has_series) write_series(o.series_file, scenario, r.series);

  nlohmann::ordered_json out;
  out["cost"] = r.cost;
  out["d"] = r.final.d;
  out["u"] = r.final.u;
  out["pc"] = r.final.pc;
  out["pc_groups"] = r.final.pc_groups;
  out["u_groups"] = r.final.u_groups;
  out["d_groups"] = r.final.d_groups;
  out["steps"] = r.steps;
  out["sim_version"] = r.sim_version;
  out["seed"] = r.seed;
  out["scenario"] = scenario_to_ordered_json(scenario);
  out["wall_seconds"] = wall.count();
  std::cout << out.dump(2) << '\n';
  return 0;
}

}  // namespace

Command add_simulate_command(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "Run one simulation (scenario, seed) and print its metrics as one JSON object.");
  sub->footer(
      "Defaults are the paper's scenario and best controller (see --print-scenario); flags "
      "override the scenario file's keys, documented in docs/scenario.md. Examples:\n"
      "  swarmgrid simulate --seed 7\n"
      "  swarmgrid simulate --groups 5 --robots-per-group 10 --arena 200 --bollards "
      "--duration 600\n"
      "  swarmgrid simulate --scenario my.json --series out.csv --every 10");
  add_scenario_flags(sub, o->scenario);
  o->series_opt = sub->add_option("--series", o->series_file,
                                  "Write a CSV time series t,d,u,pc,pc_g0,... (needs --every)")
                      ->type_name("FILE.csv");
  o->every_opt =
      sub->add_option("--every", o->every, "Simulated seconds between series rows")->type_name("S");
  sub->add_flag("--print-scenario", o->print_scenario,
                "Print the full scenario as run (defaults, file and flags merged) and exit");
  return Command{sub, [o] { return run_simulate(*o); }};
}

}  // namespace swarmgrid::cli
