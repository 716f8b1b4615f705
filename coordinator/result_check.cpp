#include "coordinator/result_check.h"

#include <charconv>
#include <cmath>
#include <tuple>
#include <vector>

#include "common/text.h"
#include "sim/epuck.h"
#include "sim/version.h"

namespace swarmgrid::coordinator {
namespace {

// Shortest text that reads back as the same double: the value as the worker sent it.
std::string number(double v) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, v).ptr;
  return std::string(buffer, end);
}

std::string plural(size_t n, const char* one, const char* many) {
  return count_text(static_cast<long long>(n), one, many);
}

// `where` is e.g. "RESULT field 'pc'" or "RESULT series row 3 field 'pc'".
std::string check_value(const std::string& where, double v, bool fraction) {
  if (!std::isfinite(v)) return where + " is not finite.";
  if (fraction && !(v >= 0 && v <= 1)) return where + " is " + number(v) + ", not in [0, 1].";
  if (!fraction && !(v >= 0)) return where + " is " + number(v) + ", not a number >= 0.";
  return {};
}

std::string check_groups(const std::string& where, const std::vector<double>& values, size_t groups,
                         bool fraction) {
  if (values.size() != groups) {
    return where + " has " + plural(values.size(), "value", "values") + ", not one per group (" +
           plural(groups, "group", "groups") + ").";
  }
  for (size_t k = 0; k < values.size(); ++k) {
    std::string problem = check_value(where + " value " + std::to_string(k), values[k], fraction);
    if (!problem.empty()) return problem;
  }
  return {};
}

}  // namespace

std::string check_result(const Spec& spec, const Job& job, const proto::Result& r) {
  const std::string field = "RESULT field '";
  if (r.seed != job.seed) {
    return field + "seed' is " + std::to_string(r.seed) + ", not the job's seed " +
           std::to_string(job.seed) + ".";
  }
  if (r.sim_version != sim::kSimVersion) {
    return field + "sim_version' is " + std::to_string(r.sim_version) + ", not " +
           std::to_string(sim::kSimVersion) + ".";
  }
  const sim::Scenario scenario = job_scenario(spec, job);
  if (r.steps != scenario.steps()) {
    return field + "steps' is " + std::to_string(r.steps) + ", not the " +
           std::to_string(scenario.steps()) + " steps of the job's duration.";
  }
  const auto groups = static_cast<size_t>(scenario.groups);
  for (const auto& [name, value, fraction] :
       {std::tuple{"cost", r.cost, false}, std::tuple{"d", r.d, false}, std::tuple{"u", r.u, false},
        std::tuple{"pc", r.pc, true}}) {
    std::string problem = check_value(field + name + "'", value, fraction);
    if (!problem.empty()) return problem;
  }
  for (const auto& [name, values, fraction] :
       {std::tuple{"d_groups", &r.d_groups, false}, std::tuple{"u_groups", &r.u_groups, false},
        std::tuple{"pc_groups", &r.pc_groups, true}}) {
    std::string problem = check_groups(field + name + "'", *values, groups, fraction);
    if (!problem.empty()) return problem;
  }

  // Rows where sim::run takes them: t = k·every exactly as the simulator's clock reads it
  // (whole control steps divided by the steps per second), from t = 0 to the last one due.
  const int64_t every =
      spec.series_every > 0 ? std::llround(spec.series_every / sim::epuck::kControlPeriod) : 0;
  const size_t due = every > 0 ? static_cast<size_t>(r.steps / every + 1) : 0;
  if (r.series.size() != due) {
    if (due == 0) {
      return field + "series' has " + plural(r.series.size(), "row", "rows") +
             ", but the search records no time series.";
    }
    return field + "series' has " + plural(r.series.size(), "row", "rows") + ", not the " +
           std::to_string(due) + " due (t = 0 to " +
           number(static_cast<double>(static_cast<int64_t>(due - 1) * every) /
                  sim::epuck::kControlStepsPerSecond) +
           " s every " + number(spec.series_every) + " s).";
  }
  for (size_t k = 0; k < r.series.size(); ++k) {
    const proto::SeriesRow& row = r.series[k];
    const std::string where = "RESULT series row " + std::to_string(k) + " field '";
    const double t =
        static_cast<double>(static_cast<int64_t>(k) * every) / sim::epuck::kControlStepsPerSecond;
    if (row.t != t) return where + "t' is " + number(row.t) + ", not " + number(t) + ".";
    for (const auto& [name, value, fraction] :
         {std::tuple{"d", row.d, false}, std::tuple{"u", row.u, false},
          std::tuple{"pc", row.pc, true}}) {
      std::string problem = check_value(where + name + "'", value, fraction);
      if (!problem.empty()) return problem;
    }
    std::string problem = check_groups(where + "pc_groups'", row.pc_groups, groups, true);
    if (!problem.empty()) return problem;
  }
  return check_value(field + "wall_seconds'", r.wall_seconds, false);
}

}  // namespace swarmgrid::coordinator
