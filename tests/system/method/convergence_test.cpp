// A method search's convergence on a real (tiny) search run through the binary: the store's
// typed read and the analysis curve against independent SQL, the figure read back with cairo,
// and the report's method section with the numbers SQL gives.

#include <cairo.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/convergence.h"
#include "process.h"
#include "render/convergence.h"
#include "report/report.h"
#include "spec_texts.h"
#include "sql.h"
#include "store/store.h"

namespace swarmgrid::test {
namespace {

// The harness's small world (12 robots, 20 simulated seconds): a search takes about a second.
const std::string kMethodSpec = std::string(R"({"name": "converge-e2e",
  "scenario": {"groups": 3, "robots_per_group": 4, "arena": 100.0, "duration": 20.0},
  )") + all_wheels_space() +
                                R"(
  "method": {"name": "cmaes", "budget": 300, "seed": 3, "seeds_min": 2, "seeds_max": 4,
             "final_race_block": 2},
  "seeds": {"first": 1000001, "count": 100000}})";

// A grid with the paper's cell (−0.7, −1.0) in the same world, 3 seeds per cell.
const char* const kGridSpec = R"({"name": "converge-grid",
  "scenario": {"groups": 3, "robots_per_group": 4, "arena": 100.0, "duration": 20.0},
  "axes": [{"field": "controller.vl2", "values": [-0.7, 0.0, 1.0]},
           {"field": "controller.vr2", "values": [-1.0, 0.0]}],
  "seeds": 3})";

// The data rows of the first markdown table after the first `intro` at or after `from`, each
// as column name -> cell text.
std::vector<std::map<std::string, std::string>> markdown_table_after(const std::string& md,
                                                                     const std::string& intro,
                                                                     size_t from) {
  const auto cells = [](const std::string& line) {
    std::vector<std::string> out;
    std::istringstream in(line.substr(1));  // past the leading '|'
    for (std::string cell; std::getline(in, cell, '|');) {
      const size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
      out.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
    }
    return out;
  };
  std::vector<std::map<std::string, std::string>> rows;
  const size_t at = md.find(intro, from);
  if (at == std::string::npos) return rows;
  std::istringstream in(md.substr(md.find("\n|", at) + 1));
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = cells(line);
  std::getline(in, line);  // |---|---|
  while (std::getline(in, line) && line.rfind("|", 0) == 0) {
    const std::vector<std::string> values = cells(line);
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < header.size() && i < values.size(); ++i) row[header[i]] = values[i];
    rows.push_back(row);
  }
  return rows;
}

std::string fixed4(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.4f", v);
  return b;
}

void run_spec(const TempDir& dir, const std::string& spec, const std::string& name) {
  write_file(dir.file(name + ".json"), spec);
  ASSERT_EQ(run_swarmgrid({"run", "--spec", dir.file(name + ".json"), "--db",
                           dir.file(name + ".db"), "--threads", "2", "--progress", "none"},
                          dir / (name + ".log")),
            0)
      << read_file(dir / (name + ".log"));
}

TEST(Convergence, TypedReadAndCurveEqualSql) {
  TempDir dir;
  run_spec(dir, kMethodSpec, "m");
  // Independently: per completed step, the incumbent's results from the batches before it.
  SqlFile sql(dir / "m.db");
  const auto expected = sql.reals(
      "SELECT s.step, s.simulations_used, s.best_candidate, "
      "(SELECT COUNT(*) FROM jobs j JOIN results r ON r.job_id = j.id "
      " WHERE j.candidate = s.best_candidate AND j.batch < s.step), "
      "(SELECT AVG(r.cost) FROM jobs j JOIN results r ON r.job_id = j.id "
      " WHERE j.candidate = s.best_candidate AND j.batch < s.step) "
      "FROM strategy_states s WHERE s.step > 0 AND s.best_candidate IS NOT NULL ORDER BY s.step");
  ASSERT_GE(expected.size(), 5u);  // 300 simulations make several CMA-ES generations

  Store store = Store::open_existing(dir.file("m.db"), false);
  const std::vector<ConvergenceStep> steps = store.convergence_steps();
  ASSERT_EQ(steps.size(), expected.size());
  for (size_t i = 0; i < steps.size(); ++i) {
    EXPECT_EQ(steps[i].step, static_cast<int64_t>(expected[i][0]));
    EXPECT_EQ(steps[i].simulations_used, static_cast<int64_t>(expected[i][1]));
    EXPECT_EQ(steps[i].best_candidate, static_cast<int64_t>(expected[i][2]));
    EXPECT_EQ(steps[i].costs.size(), static_cast<size_t>(expected[i][3]));
  }
  const std::vector<ConvergencePoint> curve = convergence_curve(steps);
  ASSERT_EQ(curve.size(), expected.size());  // every incumbent had results when it was named
  for (size_t i = 0; i < curve.size(); ++i) {
    EXPECT_EQ(curve[i].simulations, static_cast<int64_t>(expected[i][1]));
    EXPECT_EQ(curve[i].n, static_cast<int64_t>(expected[i][3]));
    // SQLite's AVG sums in its own order: equal to rounding.
    EXPECT_NEAR(curve[i].ln_mean_cost, std::log(expected[i][4]), 1e-12);
    if (i > 0) {
      EXPECT_GT(curve[i].simulations, curve[i - 1].simulations);
    }
  }
  // The last step's incumbent is the strategy's answer that query best marks.
  EXPECT_EQ(curve.back().candidate,
            sql.scalar("SELECT best_candidate FROM strategy_states WHERE best_candidate IS NOT "
                       "NULL ORDER BY step DESC LIMIT 1"));

  // The figure, as PNG (read back) and SVG.
  write_convergence_figure({{"cmaes", curve}}, {{"reference", curve.front().ln_mean_cost}},
                           dir.file("c.png"));
  write_convergence_figure({{"cmaes", curve}}, {}, dir.file("c.svg"));
  cairo_surface_t* png = cairo_image_surface_create_from_png(dir.file("c.png").c_str());
  ASSERT_EQ(cairo_surface_status(png), CAIRO_STATUS_SUCCESS);
  EXPECT_EQ(cairo_image_surface_get_width(png), 900);
  EXPECT_EQ(cairo_image_surface_get_height(png), 600);
  cairo_surface_destroy(png);
  EXPECT_NE(read_file(dir / "c.svg").find("<svg"), std::string::npos);
  // No line with a point: one sentence, no file.
  EXPECT_THROW(write_convergence_figure({{"empty", {}}}, {}, dir.file("e.png")),
               std::invalid_argument);
}

TEST(Convergence, ReportHasAMethodSectionWithTheGridsReferences) {
  TempDir dir;
  run_spec(dir, kMethodSpec, "m");
  run_spec(dir, kGridSpec, "g");
  ReportOptions o;
  o.dbs = {dir.file("g.db"), dir.file("m.db")};
  o.out_dir = dir.file("out");
  o.snapshots = false;
  const auto written = write_report(o);
  for (const char* f : {"heatmap.png", "convergence.png", "convergence.svg", "report.md"})
    EXPECT_NE(std::find(written.begin(), written.end(), f), written.end()) << f;
  const std::string md = read_file(dir / "out" / "report.md");
  const auto section = md.find("## Method searches");
  ASSERT_NE(section, std::string::npos) << md;

  SqlFile m(dir / "m.db"), g(dir / "g.db");
  // The strategy's answer, its n and mean as query best computes them (job order sum; SQL
  // AVG only to 10 digits here).
  const int64_t best = m.scalar(
      "SELECT best_candidate FROM strategy_states WHERE best_candidate IS NOT NULL ORDER BY "
      "step DESC LIMIT 1");
  const auto best_stats = m.reals(
      "SELECT COUNT(*), AVG(r.cost) FROM jobs j JOIN results r ON r.job_id = j.id WHERE "
      "j.candidate = " +
      std::to_string(best));
  // Two passes for the standard error: the sum-of-squares formula loses digits.
  const std::string of_best =
      " FROM jobs j JOIN results r ON r.job_id = j.id WHERE j.candidate = " + std::to_string(best);
  const auto best_sum_sq =
      m.reals("SELECT SUM((r.cost - (SELECT AVG(r.cost)" + of_best +
              ")) * (r.cost - (SELECT AVG(r.cost)" + of_best + ")))" + of_best);
  const auto best_row =
      m.rows("SELECT generation, phase FROM candidates WHERE id = " + std::to_string(best));
  ASSERT_EQ(best_row.size(), 1u);
  const auto best_values =
      m.reals("SELECT vl2, vr2 FROM candidates WHERE id = " + std::to_string(best))[0];
  // The answer's table: one row, its columns parsed and compared one by one.
  const auto answer = markdown_table_after(md, "The strategy's answer", section);
  ASSERT_EQ(answer.size(), 1u) << md.substr(section);
  const auto& row = answer[0];
  EXPECT_EQ(row.at("candidate"), std::to_string(best));
  EXPECT_EQ(std::stod(row.at("vl2")), best_values[0]);
  EXPECT_EQ(std::stod(row.at("vr2")), best_values[1]);
  EXPECT_EQ(row.at("generation"), best_row[0][0]);
  EXPECT_EQ(row.at("phase"), best_row[0][1]);
  const double n = best_stats[0][0], mean = best_stats[0][1];
  EXPECT_EQ(row.at("n"), std::to_string(static_cast<int64_t>(n)));
  // SQLite's AVG sums in its own order: equal to rounding.
  EXPECT_NEAR(std::stod(row.at("mean_cost")), mean, 1e-12 * mean);
  EXPECT_NEAR(std::stod(row.at("ln_mean_cost")), std::log(mean), 1e-12);
  const double sem = std::sqrt(best_sum_sq[0][0] / (n - 1)) / std::sqrt(n);
  EXPECT_NEAR(std::stod(row.at("sem_cost")), sem, 1e-6 * sem);
  EXPECT_EQ(row.at("strategy_best"), "1");
  // The top-10 table has ten rows (the search ran more than ten candidates).
  const auto top = md.find("The ten candidates", section);
  ASSERT_NE(top, std::string::npos);
  const auto table_end = md.find("\n\n", md.find("|---", top));
  const std::string table = md.substr(top, table_end - top);
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 2 + 1 + 10);  // intro+blank, head, rule
  // The references: the paper's cell and the grid's best, ln(mean cost) from SQL.
  const auto paper =
      g.reals("SELECT LN(AVG(cost)) FROM job_results WHERE vl2 = -0.7 AND vr2 = -1.0");
  const auto grid_best =
      g.reals("SELECT LN(AVG(cost)) AS l FROM job_results GROUP BY vl2, vr2 ORDER BY l LIMIT 1");
  EXPECT_NE(
      md.find("paper's controller, grid cell (-0.7, -1), ln(mean cost) " + fixed4(paper[0][0]),
              section),
      std::string::npos)
      << md.substr(section);
  EXPECT_NE(md.find("ln(mean cost) " + fixed4(grid_best[0][0]) + " (from the grid", section),
            std::string::npos)
      << md.substr(section);
}

TEST(Convergence, AGridOnlyReportHasNoMethodSection) {
  TempDir dir;
  run_spec(dir, kGridSpec, "g");
  ReportOptions o;
  o.dbs = {dir.file("g.db")};
  o.out_dir = dir.file("out");
  o.snapshots = false;
  const auto written = write_report(o);
  EXPECT_EQ(std::find(written.begin(), written.end(), "convergence.png"), written.end());
  EXPECT_EQ(read_file(dir / "out" / "report.md").find("Method searches"), std::string::npos);
}

}  // namespace
}  // namespace swarmgrid::test
