#include "analysis/validation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

namespace swarmgrid {
namespace {

struct Trial {
  std::vector<double> t, u, pc;
  double final_u = 0;
};

// Every trial with a series, by configuration.
using ConfigKey = std::tuple<int, int, bool>;
std::map<ConfigKey, std::vector<const Trial*>> trials_by_config(
    const Spec& spec, const std::vector<Job>& jobs, const std::map<int64_t, Trial>& trials) {
  std::map<ConfigKey, std::vector<const Trial*>> configs;
  for (const auto& [id, trial] : trials) {
    if (trial.t.empty()) continue;
    const sim::Scenario s = job_scenario(spec, jobs.at(static_cast<size_t>(id)));
    configs[ConfigKey{s.groups, s.robots_per_group, s.bollards}].push_back(&trial);
  }
  return configs;
}

// pc at `when` over the trials, only when every trial has a row at that time.
ValidationRow::Stat pc_at(const std::vector<const Trial*>& list, double when) {
  std::vector<double> v;
  for (const Trial* tr : list) {
    for (size_t i = 0; i < tr->t.size(); ++i) {
      if (std::abs(tr->t[i] - when) < 1e-6) v.push_back(tr->pc[i]);
    }
  }
  return v.size() == list.size() ? stat_of(v) : ValidationRow::Stat{};
}

// Mean and std of u and pc at each series time the trials share.
void mean_curves(const std::vector<const Trial*>& list, ValidationRow& r) {
  size_t n = std::numeric_limits<size_t>::max();
  for (const Trial* tr : list) n = std::min(n, tr->t.size());
  for (size_t i = 0; i < n; ++i) {
    std::vector<double> u, pc;
    for (const Trial* tr : list) {
      u.push_back(tr->u[i]);
      pc.push_back(tr->pc[i]);
    }
    const auto su = stat_of(u), sp = stat_of(pc);
    r.t.push_back(list.front()->t[i]);
    r.u_mean.push_back(*su.mean);
    r.u_std.push_back(*su.std);
    r.pc_mean.push_back(*sp.mean);
    r.pc_std.push_back(*sp.std);
  }
}

ValidationRow config_row(const ConfigKey& key, const std::vector<const Trial*>& list) {
  ValidationRow r;
  std::tie(r.groups, r.robots_per_group, r.bollards) = key;
  r.trials = static_cast<int64_t>(list.size());
  r.pc_600 = pc_at(list, 600);
  r.pc_1200 = pc_at(list, 1200);
  r.pc_1800 = pc_at(list, 1800);
  r.pc_2400 = pc_at(list, 2400);
  std::vector<double> fu, cd, ts;
  for (const Trial* tr : list) {
    fu.push_back(tr->final_u);
    cd.push_back(area_under(tr->t, tr->u));
    ts.push_back(time_to_steady(tr->t, tr->pc));
  }
  r.final_u = stat_of(fu);
  r.cum_dispersion = stat_of(cd);
  r.t_steady = stat_of(ts);
  mean_curves(list, r);
  return r;
}

}  // namespace

ValidationRow::Stat stat_of(const std::vector<double>& v) {
  ValidationRow::Stat s;
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  const double mean = sum / static_cast<double>(v.size());
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  s.mean = mean;
  s.std = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
  return s;
}

double area_under(const std::vector<double>& t, const std::vector<double>& v) {
  double a = 0;
  for (size_t i = 1; i < t.size() && i < v.size(); ++i) {
    a += 0.5 * (v[i] + v[i - 1]) * (t[i] - t[i - 1]);
  }
  return a;
}

double time_to_steady(const std::vector<double>& t, const std::vector<double>& pc, double band) {
  if (t.empty() || pc.empty()) return 0;
  const size_t n = std::min(t.size(), pc.size());
  const double final_pc = pc[n - 1];
  // Walk back from the end while pc stays inside the band: the first time of that tail.
  size_t k = n - 1;
  while (k > 0 && std::abs(pc[k - 1] - final_pc) <= band) --k;
  return t[k];
}

std::vector<ValidationRow> validation_rows(Store& store) {
  return validation_rows(store.spec(), store.jobs(), store.result_metrics(), store.series_points());
}

std::vector<ValidationRow> validation_rows(const Spec& spec, const std::vector<Job>& jobs,
                                           const std::vector<ResultMetrics>& results,
                                           const std::vector<SeriesPoint>& series) {
  std::map<int64_t, Trial> trials;
  for (const ResultMetrics& r : results) trials[r.job_id].final_u = r.u;
  for (const SeriesPoint& p : series) {
    auto it = trials.find(p.job_id);
    if (it == trials.end()) continue;  // a series without a result cannot happen; skip it
    it->second.t.push_back(p.t);
    it->second.u.push_back(p.u);
    it->second.pc.push_back(p.pc);
  }
  std::vector<ValidationRow> rows;
  for (const auto& [key, list] : trials_by_config(spec, jobs, trials)) {
    rows.push_back(config_row(key, list));
  }
  return rows;
}

}  // namespace swarmgrid
