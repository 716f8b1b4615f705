// The verdicts of report.md's "Paper vs swarmgrid" table, each flipped at the threshold
// docs/report.md documents, on synthetic result tables: results are written into a real store
// with chosen costs, pc values and series (not simulated), the report is written, and the
// verdict is read back from report.md. And the heatmap's per-cell values, compared with SQL
// ln(avg(cost)) on the synthetic grid and on the committed paper-grid database.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "analysis/best.h"
#include "analysis/controllers.h"
#include "analysis/heatmap.h"
#include "analysis/paper.h"
#include "process.h"
#include "report/report.h"
#include "sim/version.h"
#include "spec_texts.h"
#include "sql.h"

namespace swarmgrid {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

// What one synthetic job stores.
struct Written {
  double cost = 1;
  double pc = 1;
  std::vector<sim::SeriesRow> series;
  bool missing = false;  // no result stored for this job (a run not done yet)
};

// A store of `spec_json` in which every job's result is `result(spec, job)`.
void write_store(const std::string& path, const std::string& spec_json,
                 const std::function<Written(const Spec&, const Job&)>& result) {
  Store store = Store::open_for_spec(path, parse_spec(nlohmann::json::parse(spec_json)),
                                     current_provenance(1, "verdict_test"));
  std::vector<ResultRecord> records;
  for (const Job& job : store.jobs()) {
    const Written w = result(store.spec(), job);
    if (w.missing) continue;
    const sim::Scenario scenario = job_scenario(store.spec(), job);
    const auto groups = static_cast<size_t>(scenario.groups);
    ResultRecord r;
    r.job_id = job.index;
    r.run.cost = w.cost;
    r.run.final.d = 10;
    r.run.final.u = 1;
    r.run.final.pc = w.pc;
    r.run.final.d_groups.assign(groups, 10.0 / static_cast<double>(groups));
    r.run.final.u_groups.assign(groups, 1.0 / static_cast<double>(groups));
    r.run.final.pc_groups.assign(groups, w.pc);
    r.run.steps = scenario.steps();
    r.run.seed = job.seed;
    r.run.sim_version = sim::kSimVersion;
    r.run.series = w.series;
    r.wall_seconds = 0.01;
    r.worker = "synthetic";
    r.worker_host = "localhost";
    records.push_back(std::move(r));
  }
  store.commit_results(records);
  store.close_run();
}

// The verdict column of the report.md row whose first cell starts with `claim`.
std::string verdict(const std::string& report_md, const std::string& claim) {
  std::istringstream in(report_md);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("| " + claim, 0) != 0) continue;
    const size_t end = line.rfind(" |");
    const size_t start = line.rfind("| ", end - 1);
    return line.substr(start + 2, end - start - 2);
  }
  return "(no row " + claim + ")";
}

std::string report_of(const std::string& db, const TempDir& dir) {
  ReportOptions o;
  o.dbs = {db};
  o.out_dir = dir.file("out");
  o.snapshots = false;
  write_report(o);
  return test::read_file(dir / "out/report.md");
}

double field(const Spec& spec, const Job& job, const std::string& column) {
  const auto fields = spec.fields();
  for (size_t i = 0; i < fields.size(); ++i) {
    if (fields[i]->column == column) return job.values[i].to_double();
  }
  throw std::invalid_argument("no axis " + column);
}

// ---------------------------------------------------------------------------------- best cell

// 3 × 2 cells, 2 seeds. A cell of mean m and half-spread a stores m − a and m + a: its sample
// standard deviation is a·√2 and its sem_cost exactly a.
const char* const kBestCellSpec = R"({"name": "best-cell",
  "scenario": {"groups": 2, "robots_per_group": 3, "arena": 60.0, "duration": 10.0},
  "axes": [{"field": "controller.vl2", "values": [-1.0, -0.7, 0.5]},
           {"field": "controller.vr2", "values": [-1.0, 0.5]}],
  "seeds": 2})";

// The best cell (−1, −1) has mean 100 and sem 3; the paper's (−0.7, −1) mean 100 + lead and
// sem 4, so the standard error of the difference is 5 and the lead is 5·z; the rest cost 1000.
std::string best_cell_verdict(double lead) {
  TempDir dir;
  write_store(dir.file("grid.db"), kBestCellSpec, [&](const Spec& spec, const Job& job) {
    const double vl2 = field(spec, job, "vl2"), vr2 = field(spec, job, "vr2");
    double m = 1000, a = 1;
    if (vl2 == -1.0 && vr2 == -1.0) m = 100, a = 3;
    if (vl2 == -0.7 && vr2 == -1.0) m = 100 + lead, a = 4;
    return Written{job.seed == 1 ? m - a : m + a, 1, {}};
  });
  return verdict(report_of(dir.file("grid.db"), dir), "Best cell (vl2, vr2)");
}

TEST(Verdicts, BestCellAgreesWithinTwoStandardErrors) {
  EXPECT_EQ(best_cell_verdict(-3), "agrees");  // the paper's cell is the lowest
  EXPECT_EQ(best_cell_verdict(5 * 1.98), "agrees within noise (≤ 2 standard errors)");
  EXPECT_EQ(best_cell_verdict(5 * 2.02), "differs");
}

// ---------------------------------------------------------------------- where the cost is low

// 7 × 7 cells, 1 seed: 21 cells with vl2 > vr2 ("above"), 7 on the diagonal, 21 below. The
// lowest quarter is 49 / 4 = 12 cells; "agrees" needs ≥ 90 % of them above (11 of 12) and the
// mean ln cost above the diagonal below the mean under it.
const char* const kRegionSpec = R"({"name": "region",
  "scenario": {"groups": 2, "robots_per_group": 3, "arena": 60.0, "duration": 10.0},
  "axes": [{"field": "controller.vl2", "values": [-0.9, -0.6, -0.3, 0.0, 0.3, 0.6, 0.9]},
           {"field": "controller.vr2", "values": [-0.9, -0.6, -0.3, 0.0, 0.3, 0.6, 0.9]}],
  "seeds": 1})";

// `low_above` of the 12 lowest cells lie above the diagonal (ln cost 10), the other low ones
// below it (ln cost 10.5); the remaining above cells have ln cost `rest_above`, the remaining
// below ones 30, the diagonal 25.
std::string region_verdict(int low_above, double rest_above) {
  TempDir dir;
  int above_seen = 0, below_seen = 0;
  write_store(dir.file("grid.db"), kRegionSpec, [&](const Spec& spec, const Job& job) {
    const double vl2 = field(spec, job, "vl2"), vr2 = field(spec, job, "vr2");
    double ln = 25;
    if (vl2 > vr2) ln = above_seen++ < low_above ? 10 : rest_above;
    if (vl2 < vr2) ln = below_seen++ < 12 - low_above ? 10.5 : 30;
    return Written{std::exp(ln), 1, {}};
  });
  return verdict(report_of(dir.file("grid.db"), dir), "Where the cost is low");
}

TEST(Verdicts, LowCostRegionNeedsNinetyPercentAboveTheDiagonal) {
  EXPECT_EQ(region_verdict(12, 20), "agrees");
  EXPECT_EQ(region_verdict(11, 20), "agrees");   // 11 of 12 = 91.7 %
  EXPECT_EQ(region_verdict(10, 20), "differs");  // 10 of 12 = 83.3 %
}

TEST(Verdicts, LowCostRegionNeedsTheMeanAboveBelowTheMeanUnder) {
  // Mean ln cost above the diagonal: (12 · 10 + 9 · rest) / 21 against 30 under it.
  EXPECT_EQ(region_verdict(12, 56), "agrees");   // 29.71 < 30
  EXPECT_EQ(region_verdict(12, 57), "differs");  // 30.14 > 30
}

// ------------------------------------------------------------------------------- validation

// groups × robots per group × bollards, 2 trials, 2400 s with a series every 100 s.
const char* const kValidationSpec = R"({"name": "validation",
  "scenario": {"arena": 200.0, "duration": 2400.0},
  "axes": [{"field": "groups", "values": [3, 5]},
           {"field": "robots_per_group", "values": [10, 30]},
           {"field": "bollards", "values": [false, true]}],
  "seeds": 2, "series_every": 100})";

using Config = std::tuple<int, int, bool>;  // groups, robots per group, bollards

// The synthetic validation data: every trial's pc is 0.5 until t_steady of its configuration,
// then its final value (1.0 unless `final_pc` says otherwise for (configuration, seed)), so that
// its time to steady state is exactly t_steady (docs/report.md: the band is 0.02).
struct Validation {
  // Every verdict "agrees" with these: bollards add 100 s with 3 groups and 200 s with 5, the
  // larger groups take 100 s longer everywhere, every configuration settles by 1300 s.
  std::map<Config, double> t_steady = {
      {{3, 10, false}, 1000}, {{3, 30, false}, 1100}, {{3, 10, true}, 1100}, {{3, 30, true}, 1200},
      {{5, 10, false}, 1000}, {{5, 30, false}, 1100}, {{5, 10, true}, 1200}, {{5, 30, true}, 1300}};
  std::map<std::pair<Config, uint64_t>, double> final_pc;

  std::string report() const {
    TempDir dir;
    write_store(dir.file("validation.db"), kValidationSpec, [&](const Spec& spec, const Job& job) {
      const Config c{static_cast<int>(field(spec, job, "groups")),
                     static_cast<int>(field(spec, job, "robots_per_group")),
                     field(spec, job, "bollards") != 0};
      const auto it = final_pc.find({c, job.seed});
      Written w;
      w.pc = it == final_pc.end() ? 1.0 : it->second;
      const size_t groups = static_cast<size_t>(std::get<0>(c));
      for (int k = 0; k <= 24; ++k) {
        const double t = 100.0 * k;
        const double pc = t < t_steady.at(c) ? 0.5 : w.pc;
        w.series.push_back({t, 10, 1, pc, std::vector<double>(groups, pc)});
      }
      return w;
    });
    return report_of(dir.file("validation.db"), dir);
  }
};

const char* const kSlow = "Bollards slow convergence";
const char* const kMoreSo = "… more so with 5 groups";
const char* const kReached = "Steady state reached";
const char* const kLarger = "Larger groups take slightly longer";
const char* const kPc3 = "pc at 1800 s, 3 groups × 30, bollards";
const char* const kPc5 = "pc at 1800 s, 5 groups × 30, bollards";

TEST(Verdicts, BaselineValidationAgreesEverywhere) {
  const std::string md = Validation{}.report();
  for (const char* claim : {kSlow, kMoreSo, kReached, kLarger, kPc3, kPc5}) {
    EXPECT_EQ(verdict(md, claim), "agrees") << claim;
  }
}

TEST(Verdicts, BollardsSlowConvergenceForEveryGroupCount) {
  // Later with bollards for every group count: with 3 groups, equal times are not later.
  Validation v;
  v.t_steady[{3, 10, true}] = 1000;
  v.t_steady[{3, 30, true}] = 1100;
  EXPECT_EQ(verdict(v.report(), kSlow), "differs");
  v.t_steady[{3, 30, true}] = 1200;  // 50 s later on average
  EXPECT_EQ(verdict(v.report(), kSlow), "agrees");
}

TEST(Verdicts, BollardsDelayIsLargerWithFiveGroups) {
  Validation v;  // 3 groups: 100 s of delay
  v.t_steady[{5, 10, true}] = 1100;
  v.t_steady[{5, 30, true}] = 1200;  // 5 groups: 100 s, not larger
  EXPECT_EQ(verdict(v.report(), kMoreSo), "differs");
  v.t_steady[{5, 30, true}] = 1300;  // 150 s
  EXPECT_EQ(verdict(v.report(), kMoreSo), "agrees");
}

TEST(Verdicts, SteadyStateBeforeTheLastQuarterOfTheRun) {
  // The last quarter of a 2400 s run starts at 1800 s.
  Validation v;
  v.t_steady[{5, 30, true}] = 1800;
  EXPECT_EQ(verdict(v.report(), kReached), "agrees");
  v.t_steady[{5, 30, true}] = 1900;
  EXPECT_EQ(verdict(v.report(), kReached), "differs");
}

TEST(Verdicts, LargerGroupsLongerInMoreThanHalfTheSettings) {
  // Four (groups, bollards) settings; "agrees" needs more than half: 3 of 4.
  Validation v;
  v.t_steady[{3, 30, false}] = 1000;  // not longer
  EXPECT_EQ(verdict(v.report(), kLarger), "agrees");
  v.t_steady[{5, 30, false}] = 1000;  // 2 of 4
  EXPECT_EQ(verdict(v.report(), kLarger), "differs");
}

TEST(Verdicts, PcWithinOnePointWhenTheTrialsAgree) {
  // Both trials alike: no spread, the tolerance is 1 point around 100.00 % and 99.33 %.
  auto with_pc = [](double pc3, double pc5) {
    Validation v;
    for (uint64_t seed : {1u, 2u}) {
      v.final_pc[{{3, 30, true}, seed}] = pc3;
      v.final_pc[{{5, 30, true}, seed}] = pc5;
    }
    return v.report();
  };
  std::string md = with_pc(0.9901, 0.9834);  // 0.99 points off
  EXPECT_EQ(verdict(md, kPc3), "agrees");
  EXPECT_EQ(verdict(md, kPc5), "agrees");
  md = with_pc(0.9899, 0.9832);  // 1.01 points off
  EXPECT_EQ(verdict(md, kPc3), "differs");
  EXPECT_EQ(verdict(md, kPc5), "differs");
}

TEST(Verdicts, PcWithinTwoStandardErrorsWhenTheyAreWider) {
  // Trials at mean ± 1.5 points: sample std 1.5·√2, sem 1.5, so the tolerance is 3 points.
  auto with_mean = [](double pc3, double pc5) {
    Validation v;
    v.final_pc[{{3, 30, true}, 1}] = pc3 + 0.015;
    v.final_pc[{{3, 30, true}, 2}] = pc3 - 0.015;
    v.final_pc[{{5, 30, true}, 1}] = pc5 + 0.015;
    v.final_pc[{{5, 30, true}, 2}] = pc5 - 0.015;
    return v.report();
  };
  std::string md = with_mean(1.0 - 0.029, 0.9933 - 0.029);  // 2.9 points off
  EXPECT_EQ(verdict(md, kPc3), "agrees");
  EXPECT_EQ(verdict(md, kPc5), "agrees");
  md = with_mean(1.0 - 0.031, 0.9933 - 0.031);  // 3.1 points off
  EXPECT_EQ(verdict(md, kPc3), "differs");
  EXPECT_EQ(verdict(md, kPc5), "differs");
}

// ---------------------------------------------------------------------------------- heatmap

// Every cell of build_heatmap against SQL over the same file: ln(avg(cost)) and count(*).
void expect_heatmap_is_sql(const std::string& path, double tolerance) {
  Store store = Store::open_existing(path, false);
  const Heatmap h = build_heatmap(store, "vl2", "vr2", {});
  const test::SqlFile sql(path);
  const auto rows = sql.reals(
      "SELECT j.vl2, j.vr2, ln(avg(r.cost)), count(*) FROM results r JOIN jobs j ON j.id = "
      "r.job_id GROUP BY j.vl2, j.vr2");
  size_t cells = 0;
  for (size_t iy = 0; iy < h.y_values.size(); ++iy) {
    for (size_t ix = 0; ix < h.x_values.size(); ++ix) cells += h.ln_cost[iy][ix] ? 1 : 0;
  }
  EXPECT_EQ(cells, rows.size());
  for (const auto& row : rows) {
    int ix = -1, iy = -1;
    for (size_t i = 0; i < h.x_values.size(); ++i) {
      if (h.x_values[i].to_double() == row[0]) ix = static_cast<int>(i);
    }
    for (size_t i = 0; i < h.y_values.size(); ++i) {
      if (h.y_values[i].to_double() == row[1]) iy = static_cast<int>(i);
    }
    ASSERT_GE(ix, 0) << "vl2 " << row[0];
    ASSERT_GE(iy, 0) << "vr2 " << row[1];
    const auto& ln = h.ln_cost[static_cast<size_t>(iy)][static_cast<size_t>(ix)];
    ASSERT_TRUE(ln.has_value()) << row[0] << ", " << row[1];
    EXPECT_NEAR(*ln, row[2], tolerance * std::abs(row[2])) << row[0] << ", " << row[1];
    EXPECT_EQ(h.n[static_cast<size_t>(iy)][static_cast<size_t>(ix)], row[3]);
  }
}

TEST(HeatmapValues, SyntheticGridIsLnOfTheSqlMean) {
  TempDir dir;
  write_store(dir.file("grid.db"), kRegionSpec, [](const Spec& spec, const Job& job) {
    return Written{std::exp(20 + field(spec, job, "vl2") - 2 * field(spec, job, "vr2")), 1, {}};
  });
  // One seed per cell: the mean is the value itself, and ln agrees to the last bits.
  expect_heatmap_is_sql(dir.file("grid.db"), 1e-15);
}

TEST(HeatmapValues, PaperGridIsLnOfTheSqlMean) {
  // A copy: the committed file is never opened by the product's reader.
  TempDir dir;
  fs::copy_file(fs::path(SWARMGRID_SOURCE_DIR) / "docs/results/paper-grid.db", dir / "grid.db");
  // 30 seeds a cell, summed in another order by SQLite: agreement to 1e-13 of ln U (≈ 25).
  expect_heatmap_is_sql(dir.file("grid.db"), 1e-13);
}

// ------------------------------------------------------------ confirmation and generalisation

// A real method search (random, 4 candidates × 1 seed each in a tiny world) whose answer the
// comparison's verdicts are about; its costs do not matter here.
const std::string kTinyMethodSpec = std::string(R"({"name": "tiny-random",
  "scenario": {"groups": 2, "robots_per_group": 3, "arena": 60.0, "duration": 10.0},
  )") + test::all_wheels_space() +
                                    R"(
  "method": {"name": "random", "budget": 4, "seeds_per_candidate": 1, "seed": 1},
  "seeds": {"first": 1000001, "count": 100}})";

// The same world searched by a race, so that "beats random" has a method to judge.
const std::string kTinyRaceSpec = std::string(R"({"name": "tiny-race",
  "scenario": {"groups": 2, "robots_per_group": 3, "arena": 60.0, "duration": 10.0},
  )") + test::all_wheels_space() +
                                  R"(
  "method": {"name": "race", "budget": 40, "block": 2, "iterations": 1, "seed": 7},
  "seeds": {"first": 1000001, "count": 100}})";

// Runs the method search of `spec_text` into dir/NAME.db and returns its answer.
sim::Controller method_best(const TempDir& dir, const std::string& spec_text,
                            const std::string& name) {
  test::write_file(dir / (name + ".json"), spec_text);
  EXPECT_EQ(test::run_swarmgrid({"run", "--spec", dir.file(name + ".json"), "--db",
                                 dir.file(name + ".db"), "--threads", "1"},
                                dir / (name + ".log")),
            0);
  Store store = Store::open_existing(dir.file(name + ".db"), false);
  return method_best_controller(store).value();
}

sim::Controller tiny_method_best(const TempDir& dir) {
  return method_best(dir, kTinyMethodSpec, "method");
}

// The same random search in two batches of two candidates, so that it can be stopped between.
const std::string kTinyTwoBatchSpec = std::string(R"({"name": "tiny-random",
  "scenario": {"groups": 2, "robots_per_group": 3, "arena": 60.0, "duration": 10.0},
  )") + test::all_wheels_space() +
                                      R"(
  "method": {"name": "random", "budget": 4, "seeds_per_candidate": 1, "batch": 2, "seed": 1},
  "seeds": {"first": 1000001, "count": 100}})";

// The method search in dir/method.db as a coordinator leaves it when stopped after the last
// result but before its final step: every job done, the last stored state not finished.
void unfinish_method_search(const TempDir& dir) {
  test::SqlFile db(dir / "method.db", true);
  ASSERT_EQ(db.scalar("SELECT finished FROM strategy_states ORDER BY step DESC LIMIT 1"), 1);
  db.exec("DELETE FROM strategy_states WHERE step = (SELECT max(step) FROM strategy_states)");
  ASSERT_EQ(db.scalar("SELECT finished FROM strategy_states ORDER BY step DESC LIMIT 1"), 0);
}

// A spec listing `controllers` (zipped) × `extra_axes` × seeds 1..n.
std::string comparison_spec(const std::vector<sim::Controller>& controllers,
                            const std::string& extra_axes, int seeds, double duration) {
  nlohmann::json zip = nlohmann::json::array();
  const char* names[] = {"vl0", "vr0", "vl1", "vr1", "vl2", "vr2"};
  for (int k = 0; k < 6; ++k) {
    nlohmann::json values = nlohmann::json::array();
    for (const sim::Controller& c : controllers) {
      const double v[] = {c.vl0, c.vr0, c.vl1, c.vr1, c.vl2, c.vr2};
      values.push_back(v[k]);
    }
    zip.push_back({{"field", std::string("controller.") + names[k]}, {"values", values}});
  }
  nlohmann::json spec = {
      {"name", "comparison"},
      {"scenario",
       {{"groups", 2}, {"robots_per_group", 3}, {"arena", 60.0}, {"duration", duration}}},
      {"axes", nlohmann::json::array({{{"zip", zip}}})},
      {"seeds", seeds}};
  if (!extra_axes.empty()) {
    for (const auto& a : nlohmann::json::parse(extra_axes)) spec["axes"].push_back(a);
    spec["series_every"] = 600;
  }
  return spec.dump();
}

sim::Controller controller_of(const Spec& spec, const Job& job) {
  return job_scenario(spec, job).controller;
}

std::string comparison_report(const TempDir& dir, const std::string& spec,
                              const std::function<Written(const Spec&, const Job&)>& result,
                              const std::vector<std::string>& methods = {"method"}) {
  write_store(dir.file("comparison.db"), spec, result);
  ReportOptions o;
  for (const std::string& m : methods) o.dbs.push_back(dir.file(m + ".db"));
  o.dbs.push_back(dir.file("comparison.db"));
  o.out_dir = dir.file("out");
  o.snapshots = false;
  write_report(o);
  return test::read_file(dir / "out/report.md");
}

// P costs 100 + seed; the method's best B costs `b_cost(seed)`; B's mirror costs as B.
std::string confirmation_report(const std::function<double(double)>& b_cost) {
  TempDir dir;
  const sim::Controller b = tiny_method_best(dir);
  return comparison_report(
      dir, comparison_spec({kPaperController, b, mirrored(b)}, "", 20, 10),
      [&](const Spec& spec, const Job& job) {
        const double p = 100 + static_cast<double>(job.seed);
        return Written{controller_of(spec, job) == kPaperController ? p : b_cost(p), 1, {}};
      });
}

TEST(Verdicts, BetterThanThePaperNeedsPBelowOnePercent) {
  // Lower on all 20 seeds: exact Wilcoxon p = 2^-19.
  const std::string better = confirmation_report([](double p) { return p - 1 - 0.01 * p; });
  EXPECT_NE(better.find("best of tiny-random against P: **a better controller than the paper's**"),
            std::string::npos)
      << better;
  EXPECT_NE(better.find("Mirror of best of tiny-random: symmetric within noise"),
            std::string::npos);
  // A lower mean, but 9 of 20 seeds higher (the smallest differences): p ≈ 0.03.
  const std::string unclear = confirmation_report([](double p) {
    const int seed = static_cast<int>(p) - 100;
    return seed <= 11 ? p - (1 + 0.01 * seed) : p + 0.9 + 0.001 * seed;
  });
  EXPECT_NE(unclear.find("best of tiny-random against P: **not shown better than the paper's**"),
            std::string::npos)
      << unclear;
}

// P costs 1000; random's answer R costs 900; the race's answer A costs `a_cost(seed)`; 40
// seeds.
std::string beats_random_report(const std::function<double(uint64_t)>& a_cost) {
  TempDir dir;
  const sim::Controller r = tiny_method_best(dir);
  const sim::Controller a = method_best(dir, kTinyRaceSpec, "race");
  EXPECT_NE(r, a);
  return comparison_report(
      dir, comparison_spec({kPaperController, r, a}, "", 40, 10),
      [&](const Spec& spec, const Job& job) {
        const sim::Controller c = controller_of(spec, job);
        return Written{c == kPaperController ? 1000 : c == r ? 900 : a_cost(job.seed), 1, {}};
      },
      {"method", "race"});
}

TEST(Verdicts, BeatsRandomFollowsTheBetterRule) {
  // Lower than R on every seed: beats random.
  const std::string beats =
      beats_random_report([](uint64_t seed) { return 890 - 0.01 * static_cast<double>(seed); });
  EXPECT_NE(beats.find("- best of tiny-race against best of tiny-random: beats random (ratio 0.98"),
            std::string::npos)
      << beats;
  // Higher on 36 of 40 seeds by a little, lower on 4 by much: the mean is lower and the
  // two-sided p about 6e-4, but the signed ranks point the other way.
  const std::string mixed = beats_random_report([](uint64_t seed) {
    return seed <= 36 ? 901 + 0.01 * static_cast<double>(seed) : 800 - static_cast<double>(seed);
  });
  EXPECT_NE(mixed.find("- best of tiny-race against best of tiny-random: does not beat random"),
            std::string::npos)
      << mixed;
  // Higher on every seed: does not.
  const std::string worse =
      beats_random_report([](uint64_t seed) { return 910 + 0.01 * static_cast<double>(seed); });
  EXPECT_NE(worse.find("- best of tiny-race against best of tiny-random: does not beat random"),
            std::string::npos)
      << worse;
}

TEST(Verdicts, ConfirmationWithAMissingRunIsIncomplete) {
  TempDir dir;
  const sim::Controller b = tiny_method_best(dir);
  const std::string md = comparison_report(
      dir, comparison_spec({kPaperController, b, mirrored(b)}, "", 20, 10),
      [&](const Spec& spec, const Job& job) {
        const double p = 100 + static_cast<double>(job.seed);
        Written w{controller_of(spec, job) == kPaperController ? p : p - 5, 1, {}};
        w.missing = controller_of(spec, job) == b && job.seed == 7;
        return w;
      });
  EXPECT_NE(md.find("- best of tiny-random against P: **incomplete**: best of tiny-random has 19 "
                    "of 20 runs;"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("- Mirror of best of tiny-random: **incomplete**: best of tiny-random has 19 "
                    "of 20 runs;"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("a better controller than the paper's**"), std::string::npos) << md;
}

TEST(Verdicts, AnUnfinishedSearchHasNoAnswerYet) {
  TempDir dir;
  method_best(dir, kTinyTwoBatchSpec, "method");
  unfinish_method_search(dir);
  // Its incumbent after the first batch, the controller the comparison ran.
  const sim::Controller b = [&] {
    Store store = Store::open_existing(dir.file("method.db"), false);
    return method_best_controller(store).value();
  }();
  const std::string md = comparison_report(
      dir, comparison_spec({kPaperController, b, mirrored(b)}, "", 20, 10),
      [&](const Spec& spec, const Job& job) {
        const double p = 100 + static_cast<double>(job.seed);
        return Written{controller_of(spec, job) == kPaperController ? p : p - 5, 1, {}};
      });
  EXPECT_EQ(md.find("best of tiny-random"), std::string::npos) << md;
  EXPECT_NE(md.find("- best so far of tiny-random against P: **incomplete**: the search random "
                    "has not finished;"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| best so far of tiny-random |"), std::string::npos) << md;
}

TEST(Verdicts, GeneralisationWithAMissingRunIsIncomplete) {
  TempDir dir;
  const sim::Controller b = tiny_method_best(dir);
  const std::string md = comparison_report(
      dir,
      comparison_spec({kPaperController, b}, R"([{"field": "groups", "values": [2, 3]}])", 4, 1800),
      [&](const Spec& spec, const Job& job) {
        const int groups = job_scenario(spec, job).groups;
        Written w;
        w.pc = 0.99;
        for (int k = 0; k <= 3; ++k) {
          w.series.push_back({600.0 * k, 10, 1, 0.99, std::vector<double>(groups, 0.99)});
        }
        // P's runs with 3 groups: none stored yet.
        w.missing = controller_of(spec, job) == kPaperController && groups == 3;
        return w;
      });
  EXPECT_NE(md.find("- best of tiny-random: **incomplete**: P in groups=3 has 0 of 4 runs; 1 of "
                    "2 configurations lack it or P with a row at 1800 s (the rule needs every "
                    "configuration); none of the 1 checked fails.\n"),
            std::string::npos)
      << md;
}

TEST(Verdicts, ReportWithAComparisonIsTitledBeyondThePaper) {
  const std::string md = confirmation_report([](double p) { return p; });
  EXPECT_EQ(
      md.rfind("# swarmgrid report: controller searches and comparisons beyond the paper\n", 0), 0u)
      << md.substr(0, 120);
}

TEST(Verdicts, MirrorThatScoresDifferentlyIsAsymmetric) {
  TempDir dir;
  const sim::Controller b = tiny_method_best(dir);
  const std::string md = comparison_report(
      dir, comparison_spec({kPaperController, b, mirrored(b)}, "", 20, 10),
      [&](const Spec& spec, const Job& job) {
        const double cost = 100 + static_cast<double>(job.seed % 5);
        return Written{controller_of(spec, job) == mirrored(b) ? 1.2 * cost : cost, 1, {}};
      });
  EXPECT_NE(md.find("Mirror of best of tiny-random: **asymmetric**"), std::string::npos) << md;
}

TEST(Verdicts, GeneralisationHoldsWithinOnePointAtEighteenHundredSeconds) {
  // pc at 1800 s: P 99 % everywhere; B `b_pc` with 2 groups and `b_pc_3` with 3.
  auto report = [](double b_pc_3) {
    TempDir dir;
    const sim::Controller b = tiny_method_best(dir);
    return comparison_report(
        dir,
        comparison_spec({kPaperController, b}, R"([{"field": "groups", "values": [2, 3]}])", 4,
                        1800),
        [&](const Spec& spec, const Job& job) {
          const int groups = job_scenario(spec, job).groups;
          const double pc = controller_of(spec, job) == kPaperController ? 0.99
                            : groups == 2                                ? 0.985
                                                                         : b_pc_3;
          Written w;
          w.pc = pc;
          for (int k = 0; k <= 3; ++k) {
            w.series.push_back({600.0 * k, 10, 1, pc, std::vector<double>(groups, pc)});
          }
          return w;
        });
  };
  EXPECT_NE(report(0.9801).find("best of tiny-random: **holds** in all 2 configurations"),
            std::string::npos);
  const std::string fails = report(0.9799);
  EXPECT_NE(fails.find("best of tiny-random: **does not hold** in 1 of 2: groups=3"),
            std::string::npos)
      << fails;
}

TEST(Verdicts, GeneralisationWithoutAMethodsAnswerSaysSo) {
  // The database holds P and another controller, not the method's answer.
  TempDir dir;
  tiny_method_best(dir);
  const sim::Controller other{-0.7, -1, 1, -1, -0.6, -1};
  const std::string md = comparison_report(
      dir,
      comparison_spec({kPaperController, other}, R"([{"field": "groups", "values": [2, 3]}])", 4,
                      1800),
      [&](const Spec& spec, const Job& job) {
        Written w;
        w.pc = 0.99;
        for (int k = 0; k <= 3; ++k) {
          w.series.push_back(
              {600.0 * k, 10, 1, 0.99, std::vector<double>(job_scenario(spec, job).groups, 0.99)});
        }
        return w;
      });
  EXPECT_NE(md.find("- best of tiny-random: not in this database.\n"), std::string::npos) << md;
}

}  // namespace
}  // namespace swarmgrid
