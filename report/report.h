#pragma once

// `swarmgrid report` (issue 4): reads a grid-search database and/or a validation database and
// writes the paper's figures, tables and a markdown report into one directory. What each file
// holds is documented in docs/report.md.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sim/scenario.h"
#include "store/store.h"

namespace swarmgrid {

// The kinds a database can be, detected from the axes of its stored spec.
enum class ReportKind {
  grid,        // sweeps controller.vl2 and controller.vr2 (the paper's Fig. 1)
  validation,  // stores a time series (series_every > 0) and sweeps no wheel speed
};
// Throws std::invalid_argument (one sentence) when the spec is neither.
ReportKind detect_kind(const Spec& spec, const std::string& path);

// One configuration of a validation search (groups × robots per group × bollards), aggregated
// over its trials (jobs with a result).
struct ValidationRow {
  int groups = 0, robots_per_group = 0;
  bool bollards = false;
  int64_t trials = 0;
  // Mean and sample standard deviation (n − 1; 0 for one trial) over trials; nullopt when the
  // series has no row at that time.
  struct Stat {
    std::optional<double> mean, std;
  };
  Stat pc_600, pc_1200, pc_1800, pc_2400;
  Stat final_u;         // u at the end of the run (results.u)
  Stat cum_dispersion;  // area under u(t), trapezoid rule over the series rows, u·s
  Stat t_steady;        // first series time after which pc stays within 0.02 of its final value
  // Mean and std over trials at each series time (the figures).
  std::vector<double> t, u_mean, u_std, pc_mean, pc_std;
};

inline constexpr double kSteadyBand = 0.02;

// Per-trial definitions, exposed for tests. Rows are (t, value) in ascending t.
double area_under(const std::vector<double>& t, const std::vector<double>& v);
double time_to_steady(const std::vector<double>& t, const std::vector<double>& pc,
                      double band = kSteadyBand);

std::vector<ValidationRow> validation_rows(Store& store);
// validation.csv: one line per configuration (columns in docs/report.md).
std::string validation_csv(const std::vector<ValidationRow>& rows);

struct ReportOptions {
  std::vector<std::string> dbs;
  std::string out_dir;
  std::string notes_file;  // markdown appended to report.md as "Discussion" (optional)
  bool snapshots = true;
  // snapshots.png: the paper's Fig. 2 scenario (5 groups × 30, bollards, best controller).
  sim::Scenario snapshot_scenario = [] {
    sim::Scenario s;
    s.groups = 5;
    s.robots_per_group = 30;
    s.bollards = true;
    s.duration = 2400;
    return s;
  }();
  uint64_t snapshot_seed = 1;
  std::vector<double> snapshot_times = {0, 300, 600, 900, 1200, 2400};
  int snapshot_panel_px = 420;
};

// Writes every file it has data for; returns their names (relative to out_dir), in order.
// Throws std::invalid_argument with one sentence for bad input.
std::vector<std::string> write_report(const ReportOptions& options);

}  // namespace swarmgrid
