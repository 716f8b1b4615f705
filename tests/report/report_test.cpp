// `swarmgrid report` and `swarmgrid render`: every file is produced, cells.csv equals an SQL
// aggregate (and `query cells --format csv`), validation.csv equals values recomputed with SQL
// from the series table, and render puts robot-coloured pixels where the simulation put robots.

#include <cairo.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "analysis/cells.h"
#include "analysis/heatmap.h"
#include "analysis/validation.h"
#include "process.h"
#include "render/render.h"
#include "report/report.h"
#include "sim/epuck.h"
#include "sim/world.h"
#include "sql.h"

namespace swarmgrid {
namespace {

namespace fs = std::filesystem;

using test::TempDir;

std::string slurp(const std::string& path) {
  return test::read_file(path);
}

// Runs every job of `spec` into a fresh store at `path`, as a worker would.
void build_db(const std::string& path, const nlohmann::json& spec_json) {
  Store store = Store::open_for_spec(path, parse_spec(spec_json), current_provenance(1, "test"));
  std::vector<ResultRecord> results;
  for (const Job& job : store.jobs()) {
    sim::RunOptions options;
    options.series_every = store.spec().series_every;
    ResultRecord r;
    r.job_id = job.index;
    r.run = sim::run(job_scenario(store.spec(), job), job.seed, options);
    r.wall_seconds = 0.01;
    r.worker = "w1";
    r.worker_host = "localhost";
    results.push_back(std::move(r));
  }
  store.commit_results(results);
  store.close_run();
}

// 3 × 3 cells of (vl2, vr2) × 2 seeds, 2 groups × 3 robots in 60 cm for 20 s.
nlohmann::json grid_spec() {
  return nlohmann::json::parse(R"({
    "name": "report-grid",
    "scenario": {"groups": 2, "robots_per_group": 3, "arena": 60.0, "duration": 20.0},
    "axes": [{"field": "controller.vl2", "values": [-1.0, 0.0, 1.0]},
             {"field": "controller.vr2", "values": [-1.0, 0.0, 1.0]}],
    "seeds": 2})");
}

// Validation-shaped: groups × robots per group × bollards, 2 trials, 2400 s with a series
// every 10 s, in a small arena so that it is quick.
nlohmann::json validation_spec() {
  return nlohmann::json::parse(R"({
    "name": "report-validation",
    "scenario": {"arena": 70.0, "duration": 2400.0},
    "axes": [{"field": "groups", "values": [3, 5]},
             {"field": "robots_per_group", "values": [2, 3]},
             {"field": "bollards", "values": [false, true]}],
    "seeds": 2,
    "series_every": 10})");
}

// Both databases, built once for the whole test program.
struct Dbs {
  TempDir dir;
  std::string grid = dir.file("grid.db"), validation = dir.file("validation.db");
  Dbs() {
    build_db(grid, grid_spec());
    build_db(validation, validation_spec());
  }
};
const Dbs& dbs() {
  static const Dbs* d = new Dbs();
  return *d;
}

ReportOptions quick_options(std::vector<std::string> db, const std::string& out) {
  ReportOptions o;
  o.dbs = std::move(db);
  o.out_dir = out;
  o.snapshot_scenario.groups = 2;
  o.snapshot_scenario.robots_per_group = 4;
  o.snapshot_scenario.arena = 80;
  o.snapshot_scenario.duration = 30;
  o.snapshot_times = {0, 10, 30};
  o.snapshot_panel_px = 200;
  return o;
}

std::vector<std::vector<std::string>> read_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> row;
    std::stringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(cell);
    if (!line.empty() && line.back() == ',') row.emplace_back();
    rows.push_back(row);
  }
  return rows;
}

struct Png {
  int width = 0, height = 0;
  bool ok = false;
};
Png png_size(const std::string& path) {
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  Png p;
  p.ok = cairo_surface_status(s) == CAIRO_STATUS_SUCCESS;
  if (p.ok) {
    p.width = cairo_image_surface_get_width(s);
    p.height = cairo_image_surface_get_height(s);
  }
  cairo_surface_destroy(s);
  return p;
}

// A column of one SQL row set: rows of doubles (NULL → NaN).
std::vector<std::vector<double>> sql_rows(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  std::vector<std::vector<double>> out;
  while (sqlite3_step(st) == SQLITE_ROW) {
    std::vector<double> row;
    for (int i = 0; i < sqlite3_column_count(st); ++i) {
      row.push_back(sqlite3_column_type(st, i) == SQLITE_NULL ? NAN : sqlite3_column_double(st, i));
    }
    out.push_back(row);
  }
  sqlite3_finalize(st);
  return out;
}

void expect_close(const std::string& text, double want, const std::string& what) {
  ASSERT_FALSE(text.empty()) << what;
  const double got = std::stod(text);
  EXPECT_NEAR(got, want, 1e-9 * std::max(1.0, std::abs(want))) << what;
}

TEST(Report, BothDatabasesProduceEveryFile) {
  TempDir out;
  const auto files = write_report(quick_options({dbs().grid, dbs().validation}, out.file("r")));
  const std::vector<std::string> expected = {
      "heatmap.png",       "heatmap.svg",    "cells.csv",     "validation_u.png",
      "validation_pc.png", "validation.csv", "snapshots.png", "report.md"};
  EXPECT_EQ(files, expected);
  for (const std::string& f : expected) {
    const std::string path = out.file("r/" + f);
    ASSERT_TRUE(fs::exists(path)) << f;
    EXPECT_GT(fs::file_size(path), 100u) << f;
    if (f.ends_with(".png")) {
      EXPECT_TRUE(png_size(path).ok) << f;
    }
  }
  EXPECT_NE(slurp(out.file("r/heatmap.svg")).find("<svg"), std::string::npos);
  // Snapshots: 3 panels of 200 px in one row, under a title band.
  const Png snap = png_size(out.file("r/snapshots.png"));
  EXPECT_EQ(snap.width, 600);
  EXPECT_GT(snap.height, 200);
  const std::string md = slurp(out.file("r/report.md"));
  for (const char* needle :
       {"report-grid", "report-validation", "![heatmap](heatmap.png)",
        "![snapshots](snapshots.png)", "![pc](validation_pc.png)", "Paper vs swarmgrid",
        "(−0.7, −1.0)", "100.00 %", "99.33 %", "40.22 %"}) {
    EXPECT_NE(md.find(needle), std::string::npos) << needle;
  }
  // Both kinds given: nothing is missing but the configurations these tiny runs lack.
  EXPECT_EQ(md.find("Not in these databases"), std::string::npos);
  EXPECT_EQ(md.find("| Best cell (vl2, vr2) | (−0.7, −1.0) | not in"), std::string::npos);
  EXPECT_NE(md.find("| Bollards slow convergence | yes | mean time to steady state"),
            std::string::npos);
  // SWARMGRID_REPORT_KEEP=DIR keeps a copy to look at.
  if (const char* keep = std::getenv("SWARMGRID_REPORT_KEEP")) {
    fs::copy(out.file("r"), keep,
             fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  }
}

TEST(Report, CellsCsvEqualsAnSqlAggregate) {
  TempDir out;
  ReportOptions o = quick_options({dbs().grid}, out.file("r"));
  o.snapshots = false;
  write_report(o);
  const auto csv = read_csv(slurp(out.file("r/cells.csv")));
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv[0], (std::vector<std::string>{"vl2", "vr2", "n", "mean_cost", "std_cost",
                                              "sem_cost", "min_cost", "mean_pc"}));
  Store store = Store::open_existing(dbs().grid, false);
  const auto sql = sql_rows(test::SqlFile(store.path()).get(), R"(
      SELECT j.vl2, j.vr2, COUNT(*), AVG(r.cost),
             SQRT((SUM(r.cost * r.cost) - SUM(r.cost) * SUM(r.cost) / COUNT(*)) / (COUNT(*) - 1)),
             MIN(r.cost), AVG(r.pc)
      FROM jobs j JOIN results r ON r.job_id = j.id
      GROUP BY j.vl2, j.vr2 ORDER BY j.vl2, j.vr2)");
  ASSERT_EQ(csv.size(), sql.size() + 1);
  ASSERT_EQ(sql.size(), 9u);
  for (size_t i = 0; i < sql.size(); ++i) {
    const auto& row = csv[i + 1];
    ASSERT_EQ(row.size(), 8u);
    expect_close(row[0], sql[i][0], "vl2");
    expect_close(row[1], sql[i][1], "vr2");
    EXPECT_EQ(std::stoll(row[2]), static_cast<long long>(sql[i][2]));
    expect_close(row[3], sql[i][3], "mean_cost");
    // The sum-of-squares formula loses digits; the store's two-pass value is the accurate one.
    EXPECT_NEAR(std::stod(row[4]), sql[i][4], 1e-6 * sql[i][3]);
    expect_close(row[6], sql[i][5], "min_cost");
    expect_close(row[7], sql[i][6], "mean_pc");
  }
  // And byte for byte what `query cells --format csv` prints (the same code path).
  EXPECT_EQ(slurp(out.file("r/cells.csv")), format_table(query_cells(store), Format::csv));
  // Only a grid: the validation parts say so.
  EXPECT_FALSE(fs::exists(out.file("r/validation.csv")));
  EXPECT_FALSE(fs::exists(out.file("r/snapshots.png")));
  EXPECT_NE(slurp(out.file("r/report.md")).find("not in these databases"), std::string::npos);
}

// The header's command regenerates the same files: an option that changes what is written
// (here --no-snapshots, without which the report would add snapshots.png) is repeated.
TEST(Report, RegenerateCommandRepeatsTheSnapshotsOption) {
  TempDir out;
  ReportOptions o = quick_options({dbs().grid}, out.file("r"));
  o.snapshots = false;
  write_report(o);
  const std::string md = slurp(out.file("r/report.md"));
  EXPECT_EQ(md.rfind("# swarmgrid reproduction of the paper\n", 0), 0u);  // a grid only
  const std::string command = md.substr(md.find("swarmgrid report --db"));
  EXPECT_NE(command.substr(0, command.find('\n')).find(" --no-snapshots"), std::string::npos)
      << command.substr(0, command.find('\n'));
  EXPECT_FALSE(fs::exists(out.file("r/snapshots.png")));
}

// The best-cell row weighs the paper's cell against the best one with the cells' standard
// errors: recomputed here with SQL on a grid that holds (−0.7, −1.0) and a neighbour.
TEST(Report, BestCellRowWeighsThePaperCellByItsStandardError) {
  TempDir out;
  const std::string db = out.file("near.db");
  build_db(db, nlohmann::json::parse(R"({
    "name": "report-near-best",
    "scenario": {"groups": 2, "robots_per_group": 3, "arena": 60.0, "duration": 50.0},
    "axes": [{"field": "controller.vl2", "values": [-0.8, -0.7]},
             {"field": "controller.vr2", "values": [-1.0]}],
    "seeds": 3})"));
  ReportOptions o = quick_options({db}, out.file("r"));
  o.snapshots = false;
  write_report(o);
  Store store = Store::open_existing(db, false);
  // Per cell: mean and standard error of the mean (sample std / √n), two-pass.
  const auto stats = sql_rows(test::SqlFile(store.path()).get(), R"(
      WITH c AS (SELECT j.vl2 AS x, r.cost AS cost FROM jobs j JOIN results r ON r.job_id = j.id),
           m AS (SELECT x, AVG(cost) AS mean, COUNT(*) AS n FROM c GROUP BY x)
      SELECT m.x, m.mean, SQRT(SUM((c.cost - m.mean) * (c.cost - m.mean)) / (m.n - 1) / m.n)
      FROM c JOIN m ON m.x = c.x GROUP BY m.x ORDER BY m.x)");
  ASSERT_EQ(stats.size(), 2u);
  const auto& other = stats[0];  // vl2 = −0.8
  const auto& paper = stats[1];  // vl2 = −0.7
  const std::string md = slurp(out.file("r/report.md"));
  const auto at = md.find("| Best cell (vl2, vr2) | (−0.7, −1.0) | ");
  ASSERT_NE(at, std::string::npos) << md;
  const std::string row = md.substr(at, md.find('\n', at) - at);
  // Chosen so that the neighbour wins by a little: the row must weigh the paper's cell.
  ASSERT_GT(paper[1], other[1]) << row;
  EXPECT_NE(row.find("| (-0.8, -1), ln(mean cost) "), std::string::npos) << row;
  const double excess = (paper[1] / other[1] - 1) * 100;
  const double z = (paper[1] - other[1]) / std::hypot(other[2], paper[2]);
  char expected[160];
  std::snprintf(expected, sizeof expected,
                "ranks 2 of 2, its mean cost %.1f %% higher (%.1f standard errors of the "
                "difference)",
                excess, z);
  EXPECT_NE(row.find(expected), std::string::npos) << row << "\nexpected: " << expected;
  EXPECT_NE(row.find(z <= 2 ? "| agrees within noise" : "| differs |"), std::string::npos) << row;
}

TEST(Report, ValidationCsvEqualsValuesRecomputedFromTheSeries) {
  TempDir out;
  ReportOptions o = quick_options({dbs().validation}, out.file("r"));
  o.snapshots = false;
  write_report(o);
  EXPECT_FALSE(fs::exists(out.file("r/heatmap.png")));
  EXPECT_TRUE(fs::exists(out.file("r/validation_u.png")));
  const auto csv = read_csv(slurp(out.file("r/validation.csv")));
  ASSERT_EQ(csv.size(), 9u);  // header + 2 × 2 × 2 configurations
  const std::vector<std::string> header = csv[0];
  auto col = [&header](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<size_t>(it - header.begin());
  };

  Store store = Store::open_existing(dbs().validation, false);
  // Per-trial values in SQL, independent of the C++ aggregation: pc at fixed times, final u,
  // the trapezoid area under u(t) (LAG over the series), and the steady time (the series time
  // after the last one outside ±0.02 of the final pc; the first time when none is outside).
  const std::string per_trial = R"(
      WITH last AS (SELECT job_id, MAX(t) AS t FROM series GROUP BY job_id),
           fin AS (SELECT s.job_id, s.pc FROM series s JOIN last l ON l.job_id = s.job_id AND l.t = s.t),
           bad AS (SELECT s.job_id, MAX(s.t) AS t FROM series s JOIN fin f ON f.job_id = s.job_id
                   WHERE ABS(s.pc - f.pc) > 0.02 GROUP BY s.job_id),
           steady AS (SELECT s.job_id, MIN(s.t) AS t FROM series s LEFT JOIN bad b ON b.job_id = s.job_id
                      WHERE b.t IS NULL OR s.t > b.t GROUP BY s.job_id),
           area AS (SELECT job_id, SUM((u + pu) / 2 * (t - pt)) AS a FROM
                      (SELECT job_id, t, u, LAG(u) OVER w AS pu, LAG(t) OVER w AS pt FROM series
                       WINDOW w AS (PARTITION BY job_id ORDER BY t))
                    WHERE pt IS NOT NULL GROUP BY job_id),
           trial AS (SELECT j.groups, j.robots_per_group, j.bollards, r.u AS final_u,
                       (SELECT pc FROM series WHERE job_id = j.id AND t = 600) AS pc600,
                       (SELECT pc FROM series WHERE job_id = j.id AND t = 1800) AS pc1800,
                       (SELECT pc FROM series WHERE job_id = j.id AND t = 2400) AS pc2400,
                       area.a AS area, steady.t AS steady
                     FROM jobs j JOIN results r ON r.job_id = j.id
                     JOIN area ON area.job_id = j.id JOIN steady ON steady.job_id = j.id)
      SELECT groups, robots_per_group, bollards, COUNT(*), AVG(pc600), AVG(pc1800), AVG(pc2400),
             AVG(final_u), AVG(area), AVG(steady),
             SQRT(SUM((steady - (SELECT AVG(t2.steady) FROM trial t2 WHERE t2.groups = trial.groups
                     AND t2.robots_per_group = trial.robots_per_group AND t2.bollards = trial.bollards))
                     * (steady - (SELECT AVG(t2.steady) FROM trial t2 WHERE t2.groups = trial.groups
                     AND t2.robots_per_group = trial.robots_per_group AND t2.bollards = trial.bollards)))
                  / (COUNT(*) - 1))
      FROM trial GROUP BY groups, robots_per_group, bollards
      ORDER BY groups, robots_per_group, bollards)";
  const auto sql = sql_rows(test::SqlFile(store.path()).get(), per_trial);
  ASSERT_EQ(sql.size(), 8u);
  for (size_t i = 0; i < sql.size(); ++i) {
    const auto& row = csv[i + 1];
    const std::string where = "configuration " + std::to_string(i);
    EXPECT_EQ(std::stod(row[col("groups")]), sql[i][0]) << where;
    EXPECT_EQ(std::stod(row[col("robots_per_group")]), sql[i][1]) << where;
    EXPECT_EQ(std::stod(row[col("bollards")]), sql[i][2]) << where;
    EXPECT_EQ(std::stod(row[col("trials")]), sql[i][3]) << where;
    expect_close(row[col("pc_600_mean")], sql[i][4], where + " pc_600");
    expect_close(row[col("pc_1800_mean")], sql[i][5], where + " pc_1800");
    expect_close(row[col("pc_2400_mean")], sql[i][6], where + " pc_2400");
    expect_close(row[col("final_u_mean")], sql[i][7], where + " final_u");
    expect_close(row[col("cum_dispersion_mean")], sql[i][8], where + " cum_dispersion");
    expect_close(row[col("t_steady_mean")], sql[i][9], where + " t_steady");
    EXPECT_NEAR(std::stod(row[col("t_steady_std")]), sql[i][10], 1e-6) << where;
  }
  // With only a validation database the grid rows say so.
  const std::string md = slurp(out.file("r/report.md"));
  EXPECT_NE(md.find("| Best cell (vl2, vr2) | (−0.7, −1.0) | not in these databases"),
            std::string::npos);
}

TEST(Report, SteadyStateAndAreaDefinitions) {
  const std::vector<double> t = {0, 10, 20, 30, 40, 50};
  EXPECT_DOUBLE_EQ(time_to_steady(t, {0.1, 0.5, 0.99, 0.9, 0.985, 1.0}), 40);
  EXPECT_DOUBLE_EQ(time_to_steady(t, {1, 1, 1, 1, 1, 1}), 0);
  EXPECT_DOUBLE_EQ(time_to_steady(t, {1, 1, 1, 1, 1, 0.5}), 50);
  EXPECT_DOUBLE_EQ(area_under(t, {0, 1, 1, 1, 1, 0}), 40);
}

TEST(Report, RefusesDatabasesItCannotUse) {
  TempDir d;
  EXPECT_THROW(write_report(quick_options({dbs().grid, dbs().grid}, d.file("o"))),
               std::invalid_argument);
  EXPECT_THROW(write_report(quick_options({d.file("missing.db")}, d.file("o"))),
               std::invalid_argument);
  // A search that is neither a controller grid nor a time-series validation.
  auto spec = nlohmann::json::parse(R"({"name": "plain",
      "scenario": {"groups": 2, "robots_per_group": 2, "arena": 50.0, "duration": 5.0},
      "axes": [{"field": "groups", "values": [2, 3]}], "seeds": 1})");
  build_db(d.file("plain.db"), spec);
  try {
    write_report(quick_options({d.file("plain.db")}, d.file("o")));
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("neither a controller grid"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(d.file("o")));  // refused before anything was written
}

// ------------------------------------------------------------------------------------------
// The commands as processes.

using Outcome = test::Captured;

Outcome run(const TempDir& dir, const std::vector<std::string>& args) {
  return test::run_captured(args, dir.path());
}

void expect_refused(const TempDir& dir, const std::vector<std::string>& args,
                    const std::string& needle) {
  const Outcome o = run(dir, args);
  std::string cmd;
  for (const auto& a : args) cmd += " " + a;
  EXPECT_EQ(o.exit_code, 2) << cmd;
  ASSERT_FALSE(o.err.empty()) << cmd;
  EXPECT_EQ(o.err.find('\n'), o.err.size() - 1) << cmd << ": " << o.err;
  EXPECT_NE(o.err.find(needle), std::string::npos) << cmd << ": " << o.err;
}

TEST(ReportCommand, CellsCsvIsWhatQueryCellsPrints) {
  TempDir d;
  const Outcome r =
      run(d, {"report", "--db", dbs().grid, "--out", d.file("out"), "--no-snapshots"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Outcome q = run(d, {"query", "cells", "--db", dbs().grid, "--format", "csv"});
  ASSERT_EQ(q.exit_code, 0) << q.err;
  EXPECT_EQ(slurp(d.file("out/cells.csv")), q.out);
  EXPECT_TRUE(fs::exists(d.file("out/heatmap.svg")));
  EXPECT_TRUE(fs::exists(d.file("out/report.md")));
}

TEST(ReportCommand, BadInputIsOneSentenceAndExit2) {
  TempDir d;
  expect_refused(d, {"report", "--db", d.file("nope.db"), "--out", d.file("o")}, "nope.db");
  expect_refused(d, {"report", "--out", d.file("o")}, "--db");
  expect_refused(d, {"report", "--db", dbs().grid, "--db", dbs().grid, "--out", d.file("o")},
                 "two grid databases");
  expect_refused(d, {"report", "--db", dbs().grid, "--out", d.file("o"), "--notes", d.file("x")},
                 "notes");
}

// The scenario the render tests draw, as the CLI flags below build it.
sim::Scenario tiny_scenario() {
  sim::Scenario s;
  s.groups = 2;
  s.robots_per_group = 3;
  s.arena = 100;
  s.duration = 5;
  return s;
}
const std::vector<std::string> kTinyFlags = {
    "--groups", "2", "--robots-per-group", "3", "--arena", "100", "--duration", "5", "--seed", "7"};

std::vector<std::string> with_tiny(std::vector<std::string> args) {
  std::vector<std::string> all = {"render"};
  all.insert(all.end(), kTinyFlags.begin(), kTinyFlags.end());
  all.insert(all.end(), args.begin(), args.end());
  return all;
}

TEST(RenderCommand, RobotsAreWhereTheSimulationPutThem) {
  TempDir d;
  const int size = 320;
  const Outcome o =
      run(d, with_tiny({"--at", "5", "--out", d.file("a.png"), "--size", std::to_string(size)}));
  ASSERT_EQ(o.exit_code, 0) << o.err;
  cairo_surface_t* img = cairo_image_surface_create_from_png(d.file("a.png").c_str());
  ASSERT_EQ(cairo_surface_status(img), CAIRO_STATUS_SUCCESS);
  ASSERT_EQ(cairo_image_surface_get_width(img), size);
  ASSERT_EQ(cairo_image_surface_get_height(img), size);
  cairo_surface_flush(img);
  const unsigned char* data = cairo_image_surface_get_data(img);
  const int stride = cairo_image_surface_get_stride(img);
  auto pixel = [&](double px, double py) {
    const int x = static_cast<int>(std::floor(px)), y = static_cast<int>(std::floor(py));
    const auto* p = reinterpret_cast<const uint32_t*>(data + y * stride) + x;
    return Rgb{((*p >> 16) & 0xff) / 255.0, ((*p >> 8) & 0xff) / 255.0, (*p & 0xff) / 255.0};
  };
  auto near = [](Rgb a, Rgb b) {
    return std::abs(a.r - b.r) < 0.06 && std::abs(a.g - b.g) < 0.06 && std::abs(a.b - b.b) < 0.06;
  };

  // The same world, stepped to t = 5 s.
  const sim::Scenario s = tiny_scenario();
  sim::World world(s, 7);
  while (world.step_index() < 50) world.step();
  const PanelGeometry g = panel_geometry(size, s.arena);
  const double r0 = sim::epuck::kRadius;
  int checked = 0;
  for (int i = 0; i < world.robots(); ++i) {
    const auto k = static_cast<size_t>(i);
    bool alone = true;
    for (int j = 0; j < world.robots(); ++j) {
      if (j != i && std::hypot(world.x()[k] - world.x()[static_cast<size_t>(j)],
                               world.y()[k] - world.y()[static_cast<size_t>(j)]) < 3 * r0)
        alone = false;
    }
    if (!alone) continue;
    // Half a radius behind the centre: inside the disc, off the heading tick.
    const double bx = world.x()[k] - 0.5 * r0 * world.heading_cos()[k];
    const double by = world.y()[k] - 0.5 * r0 * world.heading_sin()[k];
    const auto [px, py] = g.to_pixel(bx, by, s.arena);
    const Rgb want = group_colour(world.group_of(i));
    EXPECT_TRUE(near(pixel(px, py), want))
        << "robot " << i << " at pixel (" << px << ", " << py << ")";
    ++checked;
  }
  EXPECT_GE(checked, 3);
  // The arena floor away from every robot is not a robot colour.
  const auto [fx, fy] = g.to_pixel(1.0, 1.0, s.arena);
  EXPECT_FALSE(near(pixel(fx + 1, fy - 1), group_colour(0)));
  EXPECT_FALSE(near(pixel(fx + 1, fy - 1), group_colour(1)));
  cairo_surface_destroy(img);
}

TEST(RenderCommand, PanelsSvgAndFrames) {
  TempDir d;
  Outcome o = run(d, with_tiny({"--at", "0,2,5", "--out", d.file("p.png"), "--size", "200"}));
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const Png p = png_size(d.file("p.png"));
  EXPECT_EQ(p.width, 600);
  EXPECT_EQ(p.height, 200);
  o = run(d, with_tiny({"--at", "1", "--out", d.file("p.svg")}));
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(slurp(d.file("p.svg")).find("<svg"), std::string::npos);
  o = run(d, with_tiny({"--frames", d.file("frames"), "--every", "2.5", "--size", "100"}));
  ASSERT_EQ(o.exit_code, 0) << o.err;
  for (const char* f : {"frame_00000.png", "frame_00001.png", "frame_00002.png"}) {
    const Png fp = png_size(d.file(std::string("frames/") + f));
    EXPECT_TRUE(fp.ok) << f;
    EXPECT_EQ(fp.width, 100) << f;
  }
  EXPECT_FALSE(fs::exists(d.file("frames/frame_00003.png")));
}

TEST(RenderCommand, VideoWithoutFfmpegIsAClearError) {
  TempDir d;
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  setenv("PATH", d.file("empty-path").c_str(), 1);  // no ffmpeg anywhere on it
  expect_refused(d, with_tiny({"--out", d.file("v.mp4"), "--every", "1"}), "ffmpeg");
  setenv("PATH", saved.c_str(), 1);
  EXPECT_FALSE(fs::exists(d.file("v.mp4")));
}

// What ffprobe says of a video's first stream: "codec_type,width,height,r_frame_rate,frames".
std::string ffprobe_stream(const std::string& video) {
  const std::string cmd =
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=codec_type,width,height,r_frame_rate,nb_read_frames -of csv=p=0 '" +
      video + "' 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return "cannot start ffprobe";
  std::string out;
  char buffer[256];
  while (fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
  const int status = pclose(pipe);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return status == 0 ? out
                     : "ffprobe failed (is it installed? deploy/setup.sh installs ffmpeg): " + out;
}

TEST(RenderCommand, VideoHasOneFramePerStepAtThePanelSize) {
  TempDir d;
  // 5 simulated seconds, a frame every 0.5 s from t = 0: 11 frames, 10 per second of video,
  // each one 100 x 100 panel.
  const Outcome o =
      run(d, with_tiny({"--out", d.file("v.mp4"), "--every", "0.5", "--size", "100"}));
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_EQ(ffprobe_stream(d.file("v.mp4")), "video,100,100,10/1,11");
}

TEST(RenderCommand, BadInputIsOneSentenceAndExit2) {
  TempDir d;
  expect_refused(d, with_tiny({"--at", "abc", "--out", d.file("a.png")}), "--at");
  expect_refused(d, with_tiny({"--at", "9", "--out", d.file("a.png")}), "after the end");
  expect_refused(d, with_tiny({"--at", "0.05", "--out", d.file("a.png")}), "0.1");
  expect_refused(d, with_tiny({"--at", "1", "--out", d.file("a.gif")}), ".png");
  expect_refused(d, with_tiny({"--at", "1"}), "--out");
  expect_refused(d, with_tiny({"--at", "1", "--out", d.file("a.png"), "--size", "10"}), "--size");
  expect_refused(d, with_tiny({"--frames", d.file("f")}), "--every");
  expect_refused(d, with_tiny({}), "--at");
  expect_refused(d, {"render", "--groups", "0", "--at", "0", "--out", d.file("a.png")}, "groups");
  // A missing folder is made (as for every figure); a path through a file is refused.
  test::write_file(d.file("plain"), "x");
  expect_refused(d, with_tiny({"--at", "1", "--out", d.file("plain/a.png")}), "Not a directory");
}

}  // namespace
}  // namespace swarmgrid
