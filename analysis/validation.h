#pragma once

// Validation statistics: per configuration (groups × robots per group × bollards) of a search
// that stores time series, the paper's measures averaged over its trials.

#include <cstdint>
#include <optional>
#include <vector>

#include "search/spec.h"
#include "store/store.h"

namespace swarmgrid {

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

// How close pc must stay to its final value to count as steady.
inline constexpr double kSteadyBand = 0.02;

// Per-trial definitions. Rows are (t, value) in ascending t.
double area_under(const std::vector<double>& t, const std::vector<double>& v);
double time_to_steady(const std::vector<double>& t, const std::vector<double>& pc,
                      double band = kSteadyBand);

// One row per configuration with at least one trial that has a series, in (groups, robots per
// group, bollards) order.
std::vector<ValidationRow> validation_rows(Store& store);
// The same from rows already read: `results` by job id, `series` by job id then time.
std::vector<ValidationRow> validation_rows(const Spec& spec, const std::vector<Job>& jobs,
                                           const std::vector<ResultMetrics>& results,
                                           const std::vector<SeriesPoint>& series);

// Mean and sample standard deviation of `values` (unset when empty).
ValidationRow::Stat stat_of(const std::vector<double>& values);

}  // namespace swarmgrid
