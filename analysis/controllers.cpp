#include "analysis/controllers.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string_view>

#include "analysis/validation.h"
#include "common/text.h"

namespace swarmgrid {
namespace {

bool is_controller_field(std::string_view field) {
  return field.starts_with("controller.");
}

// The swept fields that are not the controller's, as "column=value" joined by ", ".
std::string configuration_text(const Spec& spec, const Job& job) {
  const std::vector<const AxisField*> fields = spec.fields();
  std::string text;
  for (size_t i = 0; i < fields.size(); ++i) {
    if (is_controller_field(fields[i]->field)) continue;
    if (!text.empty()) text += ", ";
    text += fields[i]->column + "=" + job.values[i].str();
  }
  return text;
}

// The time series holds no row at exactly 1800 s unless series_every divides it; a row is
// taken within a microsecond, far below any series interval.
constexpr double kPcTime = 1800, kTimeTolerance = 1e-6;

}  // namespace

bool is_controller_comparison(const Spec& spec) {
  const GridSearch* grid = spec.grid();
  if (grid == nullptr) return false;
  for (const Axis& axis : grid->axes) {
    bool vl2 = false, vr2 = false;
    for (const AxisField& f : axis.fields) {
      vl2 = vl2 || f.field == "controller.vl2";
      vr2 = vr2 || f.field == "controller.vr2";
    }
    if (axis.zipped() && vl2 && vr2) return true;
  }
  return false;
}

std::vector<ControllerRuns> controller_runs(const Spec& spec, const std::vector<Job>& jobs,
                                            const std::vector<ResultMetrics>& results,
                                            const std::vector<SeriesPoint>& series) {
  std::map<int64_t, const ResultMetrics*> result_of;
  for (const ResultMetrics& r : results) result_of[r.job_id] = &r;
  std::map<int64_t, double> pc_1800_of;
  for (const SeriesPoint& p : series) {
    if (std::abs(p.t - kPcTime) <= kTimeTolerance) pc_1800_of[p.job_id] = p.pc;
  }
  std::vector<ControllerRuns> out;
  for (const Job& job : jobs) {
    const sim::Controller controller = job_scenario(spec, job).controller;
    const std::string configuration = configuration_text(spec, job);
    auto slot = std::find_if(out.begin(), out.end(), [&](const ControllerRuns& c) {
      return c.controller == controller && c.configuration == configuration;
    });
    if (slot == out.end()) slot = out.insert(out.end(), {controller, configuration, {}, 0});
    ++slot->jobs;
    const auto r = result_of.find(job.index);
    if (r == result_of.end()) continue;
    PairedRun run{job.seed, r->second->cost, r->second->pc, r->second->u, std::nullopt};
    if (const auto p = pc_1800_of.find(job.index); p != pc_1800_of.end()) run.pc_1800 = p->second;
    slot->runs.push_back(run);
  }
  for (ControllerRuns& c : out) {
    std::sort(c.runs.begin(), c.runs.end(),
              [](const PairedRun& a, const PairedRun& b) { return a.seed < b.seed; });
  }
  return out;
}

std::vector<ControllerRuns> controller_runs(Store& store) {
  return controller_runs(store.spec(), store.jobs(), store.result_metrics(), store.series_points());
}

sim::Controller mirrored(const sim::Controller& c) {
  return sim::Controller{c.vr0, c.vl0, c.vr1, c.vl1, c.vr2, c.vl2};
}

std::string controller_text(const sim::Controller& c) {
  std::string text = "(";
  for (double v : {c.vl0, c.vr0, c.vl1, c.vr1, c.vl2, c.vr2}) {
    if (text.size() > 1) text += ", ";
    text += shortest_text(v);
  }
  return text + ")";
}

MeanSem mean_sem(const std::vector<double>& values) {
  const ValidationRow::Stat s = stat_of(values);
  MeanSem m;
  m.n = static_cast<int64_t>(values.size());
  if (m.n == 0) return m;
  m.mean = *s.mean;
  m.sem = *s.std / std::sqrt(static_cast<double>(m.n));
  return m;
}

PairedComparison compare_costs(const ControllerRuns& x, const ControllerRuns& ref) {
  // Both are in seed order: one merge finds the common seeds.
  std::vector<double> xs, refs;
  for (size_t i = 0, j = 0; i < x.runs.size() && j < ref.runs.size();) {
    if (x.runs[i].seed < ref.runs[j].seed) {
      ++i;
    } else if (ref.runs[j].seed < x.runs[i].seed) {
      ++j;
    } else {
      xs.push_back(x.runs[i++].cost);
      refs.push_back(ref.runs[j++].cost);
    }
  }
  PairedComparison c;
  c.n = static_cast<int64_t>(xs.size());
  c.x_cost = mean_sem(xs);
  c.ref_cost = mean_sem(refs);
  if (xs.empty()) return c;
  c.ratio = numeric::bootstrap_ratio_of_means(xs, refs, kBootstrapResamples, kBootstrapSeed);
  c.wilcoxon = numeric::wilcoxon_signed_rank(xs, refs);
  return c;
}

bool is_better(const PairedComparison& c) {
  return c.n > 0 && c.x_cost.mean < c.ref_cost.mean && c.wilcoxon.w_minus > c.wilcoxon.w_plus &&
         c.wilcoxon.p_value < kBetterAlpha;
}

bool symmetric_within_noise(const PairedComparison& c) {
  return c.n > 0 && c.ratio.lo <= 1 && 1 <= c.ratio.hi;
}

std::optional<PcCheck> pc_1800_check(const ControllerRuns& x, const ControllerRuns& ref) {
  auto percents = [](const ControllerRuns& c) {
    std::vector<double> v;
    for (const PairedRun& r : c.runs) {
      if (r.pc_1800) v.push_back(100 * *r.pc_1800);
    }
    return v;
  };
  PcCheck check;
  check.x = mean_sem(percents(x));
  check.ref = mean_sem(percents(ref));
  if (check.x.n == 0 || check.ref.n == 0) return std::nullopt;
  check.se_difference = std::hypot(check.x.sem, check.ref.sem);
  check.allowed_drop = std::max(kPcSlackPoints, kPcSlackErrors * check.se_difference);
  check.holds = check.x.mean >= check.ref.mean - check.allowed_drop;
  return check;
}

}  // namespace swarmgrid
