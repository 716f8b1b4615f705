// Controllers compared on the same seeds: grouping of a comparison's jobs by configuration and
// controller, pairing by seed, and each verdict rule flipped at its documented threshold, on
// rows made up in the test (no store, no simulation).

#include "analysis/controllers.h"

#include <gtest/gtest.h>

#include "analysis/paper.h"

#include <cmath>
#include <map>

namespace swarmgrid {
namespace {

// Two controllers (the paper's and one other) × groups 2, 3 × seeds 1..4.
const char* const kComparison = R"({"name": "cmp",
  "scenario": {"groups": 2, "robots_per_group": 3, "arena": 60.0, "duration": 10.0},
  "axes": [{"zip": [{"field": "controller.vl0", "values": [-0.7, 0.1]},
                    {"field": "controller.vr0", "values": [-1.0, 0.2]},
                    {"field": "controller.vl1", "values": [1.0, 0.3]},
                    {"field": "controller.vr1", "values": [-1.0, 0.4]},
                    {"field": "controller.vl2", "values": [-0.7, 0.5]},
                    {"field": "controller.vr2", "values": [-1.0, 0.6]}]},
           {"field": "groups", "values": [2, 3]}],
  "seeds": 4})";

const sim::Controller kOther{0.1, 0.2, 0.3, 0.4, 0.5, 0.6};

ControllerRuns runs_of(const std::vector<double>& costs, uint64_t first_seed = 1) {
  ControllerRuns r;
  for (size_t i = 0; i < costs.size(); ++i) {
    r.runs.push_back({first_seed + i, costs[i], 0.5, 1.0, std::nullopt});
  }
  return r;
}

ControllerRuns pc_runs(const std::vector<double>& pc_1800) {
  ControllerRuns r;
  for (size_t i = 0; i < pc_1800.size(); ++i) r.runs.push_back({i + 1, 1, 0, 0, pc_1800[i]});
  return r;
}

TEST(Controllers, ComparisonIsAZipOfTheWheelSpeeds) {
  EXPECT_TRUE(is_controller_comparison(parse_spec(nlohmann::json::parse(kComparison))));
  EXPECT_FALSE(is_controller_comparison(load_preset("paper-grid")));  // crossed, not zipped
  EXPECT_FALSE(is_controller_comparison(load_preset("paper-validation")));
  EXPECT_FALSE(is_controller_comparison(load_preset("test-zip")));  // a zip without wheels
}

TEST(Controllers, RunsAreGroupedByConfigurationAndControllerInSeedOrder) {
  const Spec spec = parse_spec(nlohmann::json::parse(kComparison));
  const std::vector<Job> jobs = enumerate_jobs(spec);
  ASSERT_EQ(jobs.size(), 16U);
  // Results in reverse job order, one job (the other controller, groups 3, seed 2) missing;
  // the series has a row at 1800 s for job 0 only, and one at 1799.9 s that must not count.
  std::vector<ResultMetrics> results;
  for (auto it = jobs.rbegin(); it != jobs.rend(); ++it) {
    if (it->index == 13) continue;
    results.push_back({it->index, 100.0 + static_cast<double>(it->index), 1, 2, 0.25});
  }
  const std::vector<SeriesPoint> series = {{0, 1800, 1, 2, 0.75}, {1, 1799.9, 1, 2, 0.5}};
  const std::vector<ControllerRuns> runs = controller_runs(spec, jobs, results, series);
  ASSERT_EQ(runs.size(), 4U);
  EXPECT_EQ(runs[0].controller, kPaperController);
  EXPECT_EQ(runs[0].configuration, "groups=2");
  EXPECT_EQ(runs[1].configuration, "groups=3");
  EXPECT_EQ(runs[2].controller, kOther);
  EXPECT_EQ(runs[3].runs.size(), 3U);
  for (const ControllerRuns& r : runs) {
    for (size_t i = 1; i < r.runs.size(); ++i) EXPECT_LT(r.runs[i - 1].seed, r.runs[i].seed);
  }
  EXPECT_EQ(runs[0].runs[0].cost, 100.0);
  EXPECT_EQ(runs[0].runs[0].pc_1800, 0.75);
  EXPECT_FALSE(runs[0].runs[1].pc_1800.has_value());
  EXPECT_EQ(runs[3].runs[1].seed, 3U);  // seed 2 is the missing job
  // Each slot knows how many jobs the spec gives it: the one with the missing job is not
  // complete.
  for (const ControllerRuns& r : runs) EXPECT_EQ(r.jobs, 4);
  EXPECT_TRUE(runs[0].complete());
  EXPECT_FALSE(runs[3].complete());
}

TEST(Controllers, AControllerWithoutResultsInAConfigurationStillHasItsSlot) {
  // No result yet for the other controller with 3 groups: its slot is there, empty, so that a
  // verdict can tell "not run yet" from "not in this database".
  const Spec spec = parse_spec(nlohmann::json::parse(kComparison));
  const std::vector<Job> jobs = enumerate_jobs(spec);
  std::vector<ResultMetrics> results;
  for (const Job& job : jobs) {
    if (job.index < 12) results.push_back({job.index, 100, 1, 2, 0.25});
  }
  const std::vector<ControllerRuns> runs = controller_runs(spec, jobs, results, {});
  ASSERT_EQ(runs.size(), 4U);
  EXPECT_EQ(runs[3].controller, kOther);
  EXPECT_EQ(runs[3].configuration, "groups=3");
  EXPECT_TRUE(runs[3].runs.empty());
  EXPECT_EQ(runs[3].jobs, 4);
  EXPECT_FALSE(runs[3].complete());
  EXPECT_TRUE(runs[2].complete());
}

TEST(Controllers, MirrorSwapsLeftAndRightInEachPair) {
  const sim::Controller m = mirrored(kOther);
  EXPECT_EQ(m, (sim::Controller{0.2, 0.1, 0.4, 0.3, 0.6, 0.5}));
  EXPECT_EQ(mirrored(m), kOther);
  EXPECT_EQ(controller_text(kPaperController), "(-0.7, -1, 1, -1, -0.7, -1)");
}

TEST(Controllers, ComparisonPairsOnlyTheSeedsBothHave) {
  // x has seeds 1..5, ref 3..7: the common seeds are 3, 4, 5 with x = 3, 4, 5 and ref = 6, 8, 10.
  const ControllerRuns x = runs_of({1, 2, 3, 4, 5});
  const ControllerRuns ref = runs_of({6, 8, 10, 12, 14}, 3);
  const PairedComparison c = compare_costs(x, ref);
  EXPECT_EQ(c.n, 3);
  EXPECT_DOUBLE_EQ(c.x_cost.mean, 4);
  EXPECT_DOUBLE_EQ(c.ref_cost.mean, 8);
  EXPECT_DOUBLE_EQ(c.ratio.ratio, 0.5);
  EXPECT_DOUBLE_EQ(c.x_cost.sem, 1 / std::sqrt(3.0));  // sample std 1 over √3
}

TEST(Controllers, BetterNeedsALowerMeanAndPBelowOnePercent) {
  // 20 seeds, x below ref on every one: exact Wilcoxon p = 2 / 2^20, far below 0.01.
  std::vector<double> ref, x, x_mixed;
  for (int i = 0; i < 20; ++i) {
    ref.push_back(100 + i);
    x.push_back(99 + i - 0.01 * i);
    // Below on 11 seeds by more than it is above on 9: a lower mean, but the 9 positive
    // differences take ranks 1..9, W+ = 45, and the exact two-sided p is about 0.03.
    x_mixed.push_back(i < 11 ? 100 + i - (1 + 0.01 * i) : 100 + i + (0.9 + 0.001 * i));
  }
  const PairedComparison clear = compare_costs(runs_of(x), runs_of(ref));
  EXPECT_LT(clear.wilcoxon.p_value, kBetterAlpha);
  EXPECT_TRUE(is_better(clear));
  // The same seeds the other way round: p as small, but the mean is higher.
  EXPECT_FALSE(is_better(compare_costs(runs_of(ref), runs_of(x))));
  const PairedComparison mixed = compare_costs(runs_of(x_mixed), runs_of(ref));
  EXPECT_LT(mixed.x_cost.mean, mixed.ref_cost.mean);
  EXPECT_GT(mixed.wilcoxon.p_value, kBetterAlpha);
  EXPECT_FALSE(is_better(mixed));
}

TEST(Controllers, BetterNeedsTheSignedRanksToPointTheWayOfTheMean) {
  // x costs more than ref on 180 of 200 seeds (by 1.00 .. 2.79, ranks 1..180) and 50 .. 69
  // less on the other 20 (ranks 181..200): W+ = 16290, W- = 3810, p about 2.7e-14, and the
  // mean is lower only because of the 20 cheap seeds. Not better.
  std::vector<double> ref, x;
  for (int i = 0; i < 200; ++i) {
    ref.push_back(1000);
    x.push_back(i < 180 ? 1000 + 1 + 0.01 * i : 1000 - 50 - (i - 180));
  }
  const PairedComparison c = compare_costs(runs_of(x), runs_of(ref));
  EXPECT_LT(c.x_cost.mean, c.ref_cost.mean);
  EXPECT_EQ(c.wilcoxon.w_plus, 16290);
  EXPECT_EQ(c.wilcoxon.w_minus, 3810);
  EXPECT_LT(c.wilcoxon.p_value, 1e-13);
  EXPECT_GT(c.wilcoxon.p_value, 1e-15);
  EXPECT_FALSE(is_better(c));
  // The mirror case: cheaper on 180 seeds, dearer by much on 20 (a higher mean): not better
  // either, the mean points the other way.
  std::vector<double> y;
  for (int i = 0; i < 200; ++i) y.push_back(i < 180 ? 1000 - 1 - 0.01 * i : 1000 + 50 + (i - 180));
  const PairedComparison d = compare_costs(runs_of(y), runs_of(ref));
  EXPECT_GT(d.x_cost.mean, d.ref_cost.mean);
  EXPECT_GT(d.wilcoxon.w_minus, d.wilcoxon.w_plus);
  EXPECT_FALSE(is_better(d));
  // Cheaper on 180 seeds and by little dearer on 20: the mean and the ranks agree, better.
  std::vector<double> z;
  for (int i = 0; i < 200; ++i) z.push_back(i < 180 ? 1000 - 2 - 0.01 * i : 1000 + 1 + 0.01 * i);
  const PairedComparison e = compare_costs(runs_of(z), runs_of(ref));
  EXPECT_LT(e.x_cost.mean, e.ref_cost.mean);
  EXPECT_GT(e.wilcoxon.w_minus, e.wilcoxon.w_plus);
  EXPECT_TRUE(is_better(e));
}

TEST(Controllers, SymmetryMeansTheRatioIntervalHoldsOne) {
  std::vector<double> base, same, higher;
  for (int i = 0; i < 50; ++i) {
    base.push_back(100 + (i % 7));
    same.push_back(100 + ((i + 3) % 7));  // the same values, shuffled across seeds
    higher.push_back(110 + (i % 7));
  }
  const PairedComparison s = compare_costs(runs_of(same), runs_of(base));
  EXPECT_LE(s.ratio.lo, 1);
  EXPECT_GE(s.ratio.hi, 1);
  EXPECT_TRUE(symmetric_within_noise(s));
  EXPECT_FALSE(symmetric_within_noise(compare_costs(runs_of(higher), runs_of(base))));
}

TEST(Controllers, PcCheckAllowsOnePointOrTwoStandardErrors) {
  // Identical trials: no spread, so the allowed drop is the 1-point floor.
  const ControllerRuns ref = pc_runs({0.99, 0.99, 0.99, 0.99});
  const std::optional<PcCheck> within =
      pc_1800_check(pc_runs({0.9801, 0.9801, 0.9801, 0.9801}), ref);
  ASSERT_TRUE(within.has_value());
  EXPECT_DOUBLE_EQ(within->allowed_drop, kPcSlackPoints);
  EXPECT_TRUE(within->holds);  // 98.01 % against 99 %: 0.99 points below
  EXPECT_FALSE(pc_1800_check(pc_runs({0.9799, 0.9799, 0.9799, 0.9799}), ref)->holds);
  // Spread trials: 2 standard errors of the difference exceed a point and set the limit.
  const ControllerRuns wide = pc_runs({0.90, 1.00, 0.90, 1.00});  // mean 95 %, sem 2.89 points
  const std::optional<PcCheck> c = pc_1800_check(wide, pc_runs({0.99, 1.0, 0.99, 1.0}));
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->se_difference, std::hypot(5 / std::sqrt(3.0), 0.5 / std::sqrt(3.0)), 1e-9);
  EXPECT_DOUBLE_EQ(c->allowed_drop, kPcSlackErrors * c->se_difference);
  EXPECT_TRUE(c->holds);  // 95 % against 99.5 %: 4.5 points below, allowed 5.8
  EXPECT_FALSE(pc_1800_check(pc_runs({0.85, 0.95, 0.85, 0.95}), pc_runs({0.99, 1, 0.99, 1}))
                   ->holds);                                      // 90 %: 9.5 below
  EXPECT_FALSE(pc_1800_check(runs_of({1, 2}), ref).has_value());  // no row at 1800 s
}

}  // namespace
}  // namespace swarmgrid
