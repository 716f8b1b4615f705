#include "analysis/cells.h"
#include "analysis/heatmap.h"
#include "render/render.h"

#include <cairo.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "sql.h"
#include "test_util.h"

namespace swarmgrid {
namespace {

using test::TempDir;

// A store of test-small (5 × 5 cells × 4 seeds) with results for all but one cell's jobs.
struct Filled {
  TempDir dir;
  std::string path = dir.file("s.db");
  Store store = Store::open_for_spec(path, load_preset("test-small"), test::test_provenance());
  Filled() {
    std::vector<ResultRecord> results;
    for (const Job& job : store.jobs()) {
      // Leave cell (vl2 = 1, vr2 = 1) empty and give cell (-1, -1) a single seed.
      if (job.values[0].str() == "1" && job.values[1].str() == "1") continue;
      if (job.values[0].str() == "-1" && job.values[1].str() == "-1" && job.seed != 1) continue;
      results.push_back(test::run_job(store, job.index));
    }
    store.commit_results(results);
  }
};

TEST(QueryCells, AgreesWithAHandWrittenSqlAggregate) {
  Filled f;
  const Table cells = query_cells(f.store);
  ASSERT_EQ(cells.columns, (std::vector<std::string>{"vl2", "vr2", "n", "mean_cost", "std_cost",
                                                     "sem_cost", "min_cost", "mean_pc"}));
  ASSERT_EQ(cells.rows.size(), 24u);
  // The reference: plain SQL over the documented tables (sample variance by hand).
  test::SqlFile sql(f.path);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(sql.get(), R"(
      SELECT j.vl2, j.vr2, COUNT(*), AVG(r.cost), MIN(r.cost), AVG(r.pc),
             (SUM(r.cost * r.cost) - SUM(r.cost) * SUM(r.cost) / COUNT(*)) / (COUNT(*) - 1)
      FROM jobs j JOIN results r ON r.job_id = j.id
      GROUP BY j.vl2, j.vr2 ORDER BY j.vl2, j.vr2)",
                               -1, &st, nullptr),
            SQLITE_OK);
  size_t i = 0;
  while (sqlite3_step(st) == SQLITE_ROW) {
    ASSERT_LT(i, cells.rows.size());
    const auto& row = cells.rows[i++];
    EXPECT_EQ(row[0].get<double>(), sqlite3_column_double(st, 0));
    EXPECT_EQ(row[1].get<double>(), sqlite3_column_double(st, 1));
    const int64_t n = sqlite3_column_int64(st, 2);
    EXPECT_EQ(row[2].get<int64_t>(), n);
    const double mean = sqlite3_column_double(st, 3);
    EXPECT_NEAR(row[3].get<double>(), mean, 1e-9 * mean);
    EXPECT_EQ(row[6].get<double>(), sqlite3_column_double(st, 4));
    EXPECT_NEAR(row[7].get<double>(), sqlite3_column_double(st, 5), 1e-12);
    if (n == 1) {
      EXPECT_TRUE(row[4].is_null());
      EXPECT_TRUE(row[5].is_null());
    } else {
      const double var = sqlite3_column_double(st, 6);
      const double sd = std::sqrt(std::max(0.0, var));
      EXPECT_NEAR(row[4].get<double>(), sd, 1e-6 * mean);
      EXPECT_NEAR(row[5].get<double>(), sd / std::sqrt(static_cast<double>(n)), 1e-6 * mean);
    }
  }
  sqlite3_finalize(st);
  EXPECT_EQ(i, cells.rows.size());
  EXPECT_EQ(cells.rows[0][2], 1);  // the single-seed cell
}

TEST(QueryCells, FormatsAsCsvJsonAndTable) {
  Filled f;
  const Table cells = query_cells(f.store);
  const std::string csv = format_table(cells, Format::csv);
  EXPECT_EQ(csv.rfind("vl2,vr2,n,mean_cost,std_cost,sem_cost,min_cost,mean_pc\n", 0), 0u);
  EXPECT_NE(csv.find("\n-1,-0.5,4,"), std::string::npos) << csv.substr(0, 300);
  const auto json = nlohmann::json::parse(format_table(cells, Format::json));
  ASSERT_EQ(json.size(), 24u);
  EXPECT_EQ(json[1]["vl2"], -1.0);
  EXPECT_EQ(json[1]["vr2"], -0.5);
  EXPECT_EQ(json[1]["n"], 4);
  const std::string table = format_table(cells, Format::table);
  EXPECT_NE(table.find("mean_cost"), std::string::npos);
  EXPECT_THROW(parse_format("xml"), std::invalid_argument);
}

TEST(QueryJobs, RawRowsWithEveryMetric) {
  Filled f;
  const Table jobs = query_jobs(f.store);
  EXPECT_EQ(jobs.rows.size(), 24u * 4u - 3u);
  const std::vector<std::string> want = {
      "id", "vl2", "vr2",    "seed",         "state",       "cost",       "d",
      "u",  "pc",  "groups", "wall_seconds", "worker_host", "sim_version"};
  for (const std::string& c : want) {
    EXPECT_NE(std::find(jobs.columns.begin(), jobs.columns.end(), c), jobs.columns.end()) << c;
  }
  const auto json = nlohmann::json::parse(format_table(jobs, Format::json));
  EXPECT_TRUE(json[0]["groups"]["pc"].is_array());
  EXPECT_EQ(json[0]["state"], "done");
  EXPECT_EQ(query_jobs(f.store, true).rows.size(), 100u);
}

TEST(Heatmap, GridBestCellAndErrors) {
  Filled f;
  const Heatmap h = build_heatmap(f.store, "", "", {});
  EXPECT_EQ(h.x_label, "vl2");
  EXPECT_EQ(h.y_label, "vr2");
  ASSERT_EQ(h.x_values.size(), 5u);
  ASSERT_EQ(h.ln_cost.size(), 5u);
  EXPECT_FALSE(h.ln_cost[4][4].has_value());  // the empty cell
  EXPECT_EQ(h.n[0][0], 1);
  EXPECT_EQ(h.n[0][1], 4);
  // The best cell has the smallest ln(mean cost).
  ASSERT_GE(h.best_x, 0);
  const double best = *h.ln_cost[static_cast<size_t>(h.best_y)][static_cast<size_t>(h.best_x)];
  for (const auto& row : h.ln_cost) {
    for (const auto& v : row) {
      if (v) {
        EXPECT_LE(best, *v);
      }
    }
  }
  // Swapped axes by field name.
  const Heatmap t = build_heatmap(f.store, "controller.vr2", "vl2", {});
  EXPECT_EQ(t.x_label, "vr2");
  EXPECT_EQ(t.best_x, h.best_y);
  EXPECT_THROW(build_heatmap(f.store, "groups", "vl2", {}), std::invalid_argument);
  EXPECT_THROW(build_heatmap(f.store, "vl2", "vl2", {}), std::invalid_argument);
  EXPECT_NE(heatmap_ansi(h, true).find("\x1b[48;5;"), std::string::npos);
  EXPECT_EQ(heatmap_ansi(h, false).find('\x1b'), std::string::npos);
  EXPECT_NE(heatmap_caption(h).find("; dashed: vl2 = vr2"), std::string::npos)
      << heatmap_caption(h);
}

TEST(Heatmap, ThirdAxisMustBePinned) {
  TempDir dir;
  Store store =
      Store::open_for_spec(dir.file("z.db"), load_preset("test-zip"), test::test_provenance());
  test::fill(store);
  // Axes: (robots_per_group zipped with arena) and bollards: two axes, no pin needed.
  const Heatmap h = build_heatmap(store, "robots_per_group", "bollards", {});
  EXPECT_EQ(h.x_values.size(), 3u);
  EXPECT_EQ(h.y_values.size(), 2u);
  // 3..9 robots against bollards 0/1: no diagonal is drawn, so the caption names none.
  EXPECT_EQ(heatmap_caption(h).find("dashed"), std::string::npos) << heatmap_caption(h);
  EXPECT_THROW(build_heatmap(store, "robots_per_group", "arena", {}), std::invalid_argument);

  Store v =
      Store::open_for_spec(dir.file("v.db"), load_preset("test-tiny"), test::test_provenance());
  nlohmann::json j = spec_to_json(load_preset("test-tiny"));
  j["name"] = "three";
  j["axes"].push_back({{"field", "groups"}, {"values", {2, 3}}});
  Store three = Store::open_for_spec(dir.file("three.db"), parse_spec(j), test::test_provenance());
  test::fill(three);
  try {
    (void)build_heatmap(three, "vl2", "vr2", {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pin it with --fix groups="), std::string::npos);
  }
  const Heatmap pinned = build_heatmap(three, "vl2", "vr2", {{"groups", "3"}});
  EXPECT_EQ(pinned.n[0][0], 2);
  EXPECT_NE(pinned.title.find("groups = 3"), std::string::npos);
  EXPECT_THROW(build_heatmap(three, "vl2", "vr2", {{"groups", "4"}}), std::invalid_argument);
  EXPECT_THROW(build_heatmap(three, "vl2", "vr2", {{"groups", "x"}}), std::invalid_argument);
  EXPECT_THROW(build_heatmap(v, "vl2", "vr2", {}), std::invalid_argument);  // no results yet
}

TEST(Heatmap, WritesAPngOfTheExpectedSize) {
  Filled f;
  const Heatmap h = build_heatmap(f.store, "vl2", "vr2", {});
  const std::string png = f.dir.file("fig1.png");
  write_heatmap_figure(h, png, 640, 520);
  cairo_surface_t* s = cairo_image_surface_create_from_png(png.c_str());
  ASSERT_EQ(cairo_surface_status(s), CAIRO_STATUS_SUCCESS);
  EXPECT_EQ(cairo_image_surface_get_width(s), 640);
  EXPECT_EQ(cairo_image_surface_get_height(s), 520);
  // Not blank: more than a handful of distinct colours.
  cairo_surface_flush(s);
  const unsigned char* data = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  std::map<uint32_t, int> colours;
  for (int y = 0; y < 520; y += 4) {
    for (int x = 0; x < 640; x += 4) {
      colours[*reinterpret_cast<const uint32_t*>(data + y * stride + x * 4)]++;
    }
  }
  EXPECT_GT(colours.size(), 20u);
  cairo_surface_destroy(s);
  // A missing folder is made; a path through a file is refused with the OS's reason, and a
  // failed figure leaves nothing behind.
  write_heatmap_figure(h, f.dir.file("new/dir/fig.png"));
  EXPECT_TRUE(std::filesystem::exists(f.dir.file("new/dir/fig.png")));
  std::ofstream(f.dir.file("plain")) << "x";
  try {
    write_heatmap_figure(h, f.dir.file("plain/fig.svg"));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(": Not a directory."), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace swarmgrid
