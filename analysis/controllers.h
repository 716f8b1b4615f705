#pragma once

// Controllers compared on the same seeds: a confirmation (several controllers, one
// configuration, seeds no search used) or a generalisation (the same controllers over several
// configurations). Paired statistics against a reference controller and the rules that turn
// them into verdicts, fixed before the data (docs/results/controller-6d/rules.md).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "numeric/stats.h"
#include "search/spec.h"
#include "sim/scenario.h"
#include "store/store.h"

namespace swarmgrid {

// The rules' numbers: a 95 % percentile bootstrap of 10,000 paired resamples from a generator
// seeded with 20261215; "better" needs a two-sided Wilcoxon p below 0.01 in the direction of
// the lower mean; a controller keeps
// the paper's clustering when its pc at 1800 s is at most max(1 point, 2 standard errors of
// the difference) below the reference's.
inline constexpr int kBootstrapResamples = 10000;
inline constexpr uint64_t kBootstrapSeed = 20261215;
inline constexpr double kBetterAlpha = 0.01;
inline constexpr double kPcSlackPoints = 1.0;  // percentage points
inline constexpr double kPcSlackErrors = 2.0;

// One finished run.
struct PairedRun {
  uint64_t seed = 0;
  double cost = 0, pc = 0, u = 0;  // at the end of the run
  std::optional<double> pc_1800;   // the series row at t = 1800 s, when there is one
};

// One controller in one configuration, its runs in seed order.
struct ControllerRuns {
  sim::Controller controller;
  std::string configuration;  // the other swept fields, "groups=3, bollards=true"; "" if none
  std::vector<PairedRun> runs;
  int64_t jobs = 0;  // the spec's jobs of this controller here, with or without a result
  bool complete() const { return static_cast<int64_t>(runs.size()) == jobs; }
};

// A grid (no method) with a zipped axis that holds controller.vl2 and controller.vr2: the
// controllers are listed, not crossed (a controller grid sweeps them on separate axes).
bool is_controller_comparison(const Spec& spec);

// Every (configuration, controller) of the spec's jobs, with the runs that have a result (none
// yet, perhaps); configurations and controllers in job order. `results` and `series` in any
// order.
std::vector<ControllerRuns> controller_runs(const Spec& spec, const std::vector<Job>& jobs,
                                            const std::vector<ResultMetrics>& results,
                                            const std::vector<SeriesPoint>& series);
std::vector<ControllerRuns> controller_runs(Store& store);

// Left and right swapped in each pair: (vr0, vl0, vr1, vl1, vr2, vl2).
sim::Controller mirrored(const sim::Controller& c);
// "(−0.7, −1, 1, −1, −0.7, −1)" in the order vl0, vr0, vl1, vr1, vl2, vr2.
std::string controller_text(const sim::Controller& c);

// Mean and standard error of the mean (validation's stat_of: sample std / √n; 0 for one value).
struct MeanSem {
  int64_t n = 0;
  double mean = 0, sem = 0;
};
MeanSem mean_sem(const std::vector<double>& values);

// x against ref on the seeds both have, paired by seed.
struct PairedComparison {
  int64_t n = 0;  // common seeds
  MeanSem x_cost, ref_cost;
  numeric::RatioInterval ratio;      // mean(x cost) / mean(ref cost), bootstrap interval
  numeric::WilcoxonResult wilcoxon;  // x's costs against ref's
};
PairedComparison compare_costs(const ControllerRuns& x, const ControllerRuns& ref);

// "Better": a lower mean cost, and the signed ranks point the same way (more rank on the seeds
// where x costs less, W- > W+) with a two-sided Wilcoxon p < kBetterAlpha. A mean pulled down
// by a few cheap seeds while x costs more on most seeds is not better, however small the p.
bool is_better(const PairedComparison& x_vs_ref);
// The interval of mean(mirror) / mean(x) contains 1.
bool symmetric_within_noise(const PairedComparison& mirror_vs_x);

// pc at 1800 s of x against ref in one configuration, in percent.
struct PcCheck {
  MeanSem x, ref;
  double se_difference = 0;  // √(sem_x² + sem_ref²)
  double allowed_drop = 0;   // max(kPcSlackPoints, kPcSlackErrors · se_difference)
  bool holds = false;        // x.mean ≥ ref.mean − allowed_drop
};
// Unset when either has no run with a row at 1800 s.
std::optional<PcCheck> pc_1800_check(const ControllerRuns& x, const ControllerRuns& ref);

}  // namespace swarmgrid
