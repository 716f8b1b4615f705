#include "coordinator/result_check.h"

#include <charconv>
#include <cmath>
#include <tuple>
#include <vector>

#include "common/text.h"
#include "proto/sim_result.h"
#include "sim/epuck.h"
#include "sim/run.h"
#include "sim/version.h"

namespace swarmgrid::coordinator {
namespace {

const std::string kField = "RESULT field '";

// Shortest text that reads back as the same double: the value as the worker sent it.
std::string number(double v) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, v).ptr;
  return std::string(buffer, end);
}

std::string plural(size_t n, const char* one, const char* many) {
  return count_text(static_cast<long long>(n), one, many);
}

// Series rows sit where sim::run takes them: t = k·every exactly as the simulator's clock reads
// it (whole control steps divided by the steps per second), from t = 0 to the last one due.
int64_t series_every_steps(const Spec& spec) {
  return spec.series_every > 0 ? std::llround(spec.series_every / sim::epuck::kControlPeriod) : 0;
}

double series_time(size_t row, int64_t every) {
  return static_cast<double>(static_cast<int64_t>(row) * every) /
         sim::epuck::kControlStepsPerSecond;
}

// The job's identity: its seed, this build's simulator, the steps of its duration.
std::string check_identity(const Job& job, const sim::Scenario& scenario, const proto::Result& r) {
  if (r.seed != job.seed) {
    return kField + "seed' is " + std::to_string(r.seed) + ", not the job's seed " +
           std::to_string(job.seed) + ".";
  }
  if (r.sim_version != sim::kSimVersion) {
    return kField + "sim_version' is " + std::to_string(r.sim_version) + ", not " +
           std::to_string(sim::kSimVersion) + ".";
  }
  const int64_t steps = scenario.steps();
  if (r.steps != steps) {
    return kField + "steps' is " + std::to_string(r.steps) + ", not the " + std::to_string(steps) +
           " steps of the job's duration.";
  }
  return {};
}

std::string check_group_count(const std::string& where, const std::vector<double>& values,
                              size_t groups) {
  if (values.size() == groups) return {};
  return where + " has " + plural(values.size(), "value", "values") + ", not one per group (" +
         plural(groups, "group", "groups") + ").";
}

// The result's shape: one per-group value per group, and the series rows due at their times.
std::string check_shape(const Spec& spec, const sim::Scenario& scenario, const proto::Result& r) {
  const auto groups = static_cast<size_t>(scenario.groups);
  for (const auto& [name, values] :
       {std::pair{"d_groups", &r.d_groups}, std::pair{"u_groups", &r.u_groups},
        std::pair{"pc_groups", &r.pc_groups}}) {
    std::string problem = check_group_count(kField + name + "'", *values, groups);
    if (!problem.empty()) return problem;
  }
  const int64_t every = series_every_steps(spec);
  const size_t due = every > 0 ? static_cast<size_t>(r.steps / every + 1) : 0;
  if (r.series.size() != due) {
    if (due == 0) {
      return kField + "series' has " + plural(r.series.size(), "row", "rows") +
             ", but the search records no time series.";
    }
    return kField + "series' has " + plural(r.series.size(), "row", "rows") + ", not the " +
           std::to_string(due) + " due (t = 0 to " + number(series_time(due - 1, every)) +
           " s every " + number(spec.series_every) + " s).";
  }
  for (size_t k = 0; k < r.series.size(); ++k) {
    const proto::SeriesRow& row = r.series[k];
    const std::string where = "RESULT series row " + std::to_string(k) + " field '";
    const double t = series_time(k, every);
    if (row.t != t) return where + "t' is " + number(row.t) + ", not " + number(t) + ".";
    std::string problem = check_group_count(where + "pc_groups'", row.pc_groups, groups);
    if (!problem.empty()) return problem;
  }
  return {};
}

// Every metric finite (the simulator's own rule), and the worker's clock too.
std::string check_finite(const proto::Result& r) {
  const std::string where = sim::non_finite_metric(proto::from_wire(r));
  if (!where.empty()) return "RESULT " + where + " is not finite.";
  if (!std::isfinite(r.wall_seconds)) return kField + "wall_seconds' is not finite.";
  return {};
}

// `where` is e.g. "RESULT field 'pc'" or "RESULT series row 3 field 'pc'"; `v` is finite.
std::string check_range(const std::string& where, double v, bool fraction) {
  if (fraction && !(v >= 0 && v <= 1)) return where + " is " + number(v) + ", not in [0, 1].";
  if (!fraction && !(v >= 0)) return where + " is " + number(v) + ", not a number >= 0.";
  return {};
}

std::string check_ranges(const std::string& where, const std::vector<double>& values,
                         bool fraction) {
  for (size_t k = 0; k < values.size(); ++k) {
    std::string problem = check_range(where + " value " + std::to_string(k), values[k], fraction);
    if (!problem.empty()) return problem;
  }
  return {};
}

// pc and every per-group pc in [0, 1]; cost, d, u and their per-group values >= 0.
std::string check_ranges(const proto::Result& r) {
  for (const auto& [name, value, fraction] :
       {std::tuple{"cost", r.cost, false}, std::tuple{"d", r.d, false}, std::tuple{"u", r.u, false},
        std::tuple{"pc", r.pc, true}}) {
    std::string problem = check_range(kField + name + "'", value, fraction);
    if (!problem.empty()) return problem;
  }
  for (const auto& [name, values, fraction] :
       {std::tuple{"d_groups", &r.d_groups, false}, std::tuple{"u_groups", &r.u_groups, false},
        std::tuple{"pc_groups", &r.pc_groups, true}}) {
    std::string problem = check_ranges(kField + name + "'", *values, fraction);
    if (!problem.empty()) return problem;
  }
  for (size_t k = 0; k < r.series.size(); ++k) {
    const proto::SeriesRow& row = r.series[k];
    const std::string where = "RESULT series row " + std::to_string(k) + " field '";
    for (const auto& [name, value, fraction] :
         {std::tuple{"d", row.d, false}, std::tuple{"u", row.u, false},
          std::tuple{"pc", row.pc, true}}) {
      std::string problem = check_range(where + name + "'", value, fraction);
      if (!problem.empty()) return problem;
    }
    std::string problem = check_ranges(where + "pc_groups'", row.pc_groups, true);
    if (!problem.empty()) return problem;
  }
  return check_range(kField + "wall_seconds'", r.wall_seconds, false);
}

}  // namespace

std::string check_result(const Spec& spec, const Job& job, const proto::Result& r) {
  const sim::Scenario scenario = job_scenario(spec, job);
  std::string problem = check_identity(job, scenario, r);
  if (problem.empty()) problem = check_shape(spec, scenario, r);
  if (problem.empty()) problem = check_finite(r);
  if (problem.empty()) problem = check_ranges(r);
  return problem;
}

}  // namespace swarmgrid::coordinator
