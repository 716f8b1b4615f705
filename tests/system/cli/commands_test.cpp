// The presets / spec / status / query / heatmap / retry commands, run as the real `swarmgrid`
// process: what a user sees on stdout, stderr and in the exit code.

#include <cairo.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/cells.h"
#include "process.h"
#include "render/render.h"
#include "test_util.h"

namespace swarmgrid {
namespace {

using nlohmann::json;

using Outcome = test::Captured;

class Commands : public ::testing::Test {
 protected:
  test::TempDir dir;

  Outcome run(const std::vector<std::string>& args) { return test::run_captured(args, dir.path()); }

  // A user error: exit 2 and exactly one line on stderr that contains `phrase`.
  void expect_refusal(const Outcome& o, const std::string& phrase) {
    EXPECT_EQ(o.exit_code, 2) << o.err;
    EXPECT_NE(o.err.find(phrase), std::string::npos) << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  }

  // test-small with every job done except two failed ones.
  std::string filled_store() {
    const std::string path = dir.file("s.db");
    Store store = Store::open_for_spec(path, load_preset("test-small"), test::test_provenance());
    store.record_workers({{"vm:1", "vm", 2, 1, 1, 0}});
    std::vector<ResultRecord> results;
    for (const Job& job : store.jobs()) {
      if (job.index >= 2) results.push_back(test::run_job(store, job.index));
    }
    store.commit_results(results);
    for (int attempt = 0; attempt < 3; ++attempt) {
      store.report_error(0, "boom");
      store.report_error(1, "boom");
    }
    return path;
  }
};

TEST_F(Commands, PresetsListsNamesAndJobCounts) {
  const Outcome o = run({"presets"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.out.find("paper-grid            13230"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("paper-validation        200"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("demo"), std::string::npos);
  EXPECT_NE(o.out.find("test-tiny"), std::string::npos);
}

TEST_F(Commands, SpecShowPrintsAFullSpecThatParsesBack) {
  const Outcome o = run({"spec", "show", "paper-grid"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const json j = json::parse(o.out);
  EXPECT_EQ(j["seeds"], 30);
  EXPECT_EQ(j["jobs"], 13230);
  EXPECT_EQ(j["scenario"]["arena"], 450.0);
  EXPECT_EQ(j["axes"][0]["values"].size(), 21u);
  EXPECT_NE(o.out.find("-0.9, -0.8"), std::string::npos);
  const Spec back = parse_spec(j);
  EXPECT_EQ(back.jobs(), 13230);
  // A file works the same way, and its output parses back.
  const std::string file = dir.file("spec.json");
  std::ofstream(file) << o.out;
  const Outcome again = run({"spec", "show", file});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(json::parse(again.out), j);
}

TEST_F(Commands, SpecShowRefusesBadSpecsWithASentence) {
  expect_refusal(run({"spec", "show", "no-such-preset"}), "neither a preset");
  const std::string bad = dir.file("bad.json");
  std::ofstream(bad) << R"({"name": "x", "axes": [{"field": "controller.vl2", "from": -1,
                            "to": 1, "step": 0}], "seeds": 3})";
  expect_refusal(run({"spec", "show", bad}), "spec key axes[0].step must not be zero");
  const std::string broken = dir.file("broken.json");
  std::ofstream(broken) << "{\"name\": ";
  expect_refusal(run({"spec", "show", broken}), "is not valid JSON");
}

TEST_F(Commands, StatusQueryHeatmapRetry) {
  const std::string db = filled_store();
  Outcome o = run({"status", "--db", db});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.out.find("test-small"), std::string::npos);
  EXPECT_NE(o.out.find("98 done"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("2 failed"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("vm:1"), std::string::npos) << o.out;

  o = run({"query", "cells", "--db", db, "--format", "csv"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  // The readers left no SQLite side files behind.
  EXPECT_FALSE(std::filesystem::exists(db + "-wal"));
  EXPECT_FALSE(std::filesystem::exists(db + "-shm"));
  Store store = Store::open_existing(db, false);
  EXPECT_EQ(o.out, format_table(query_cells(store), Format::csv));
  EXPECT_EQ(std::count(o.out.begin(), o.out.end(), '\n'), 26);  // header + 25 cells
  o = run({"query", "cells", "--db", db});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.out.find("mean_cost"), std::string::npos);
  o = run({"query", "jobs", "--db", db, "--format", "json"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_EQ(json::parse(o.out).size(), 98u);
  expect_refusal(run({"query", "cells", "--db", db, "--format", "xml"}), "--format");

  const std::string png = dir.file("fig.png");
  o = run({"heatmap", "--db", db, "--out", png});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  cairo_surface_t* s = cairo_image_surface_create_from_png(png.c_str());
  ASSERT_EQ(cairo_surface_status(s), CAIRO_STATUS_SUCCESS);
  EXPECT_EQ(cairo_image_surface_get_width(s), 900);
  EXPECT_EQ(cairo_image_surface_get_height(s), 760);
  cairo_surface_destroy(s);
  // Into a pipe: digits, never colour codes.
  o = run({"heatmap", "--db", db});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_EQ(o.out.find('\x1b'), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("ln(mean cost): "), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("0123456789"), std::string::npos) << o.out;
  // A missing folder is made, as `render` does; a path through a file says the OS's reason.
  o = run({"heatmap", "--db", db, "--out", dir.file("new/dir/fig.png")});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_TRUE(std::filesystem::exists(dir.file("new/dir/fig.png")));
  std::ofstream(dir.file("plain")) << "x";
  o = run({"heatmap", "--db", db, "--out", dir.file("plain/fig.png")});
  EXPECT_EQ(o.exit_code, 2) << o.err;
  EXPECT_EQ(o.err, "swarmgrid: cannot write " + dir.file("plain/fig.png") +
                       ": cannot create the folder " + dir.file("plain") + ": Not a directory.\n");
  expect_refusal(run({"heatmap", "--db", db, "--x", "groups"}), "has no axis \"groups\"");
  expect_refusal(run({"heatmap", "--db", db, "--fix", "vl2"}), "--fix must be AXIS=VALUE");

  o = run({"retry", "--db", db});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.out.find("2 failed jobs put back to pending"), std::string::npos) << o.out;
  EXPECT_EQ(store.counts().pending, 2);
  EXPECT_EQ(store.counts().failed, 0);
}

// A lease is "running" only while a writer holds the file's lock; one left by a dead
// coordinator says so.
TEST_F(Commands, StatusTellsALiveLeaseFromAStaleOne) {
  const std::string path = dir.file("l.db");
  {
    Store store = Store::open_for_spec(path, load_preset("test-tiny"), test::test_provenance());
    Batch batch;
    batch.updates.push_back({JobUpdate::lease, store.jobs().front().index, "w1"});
    store.commit(batch);
    const Outcome live = run({"status", "--db", path});
    ASSERT_EQ(live.exit_code, 0) << live.err;
    EXPECT_NE(live.out.find(", 1 running, 7 pending"), std::string::npos) << live.out;
    // This writer bound no endpoint (a coordinator records the one it bound).
    EXPECT_NE(live.out.find("coordinator: running on "), std::string::npos) << live.out;
    EXPECT_NE(live.out.find("; its endpoint is not recorded"), std::string::npos) << live.out;
  }
  const Outcome stale = run({"status", "--db", path});
  ASSERT_EQ(stale.exit_code, 0) << stale.err;
  EXPECT_NE(stale.out.find(", 1 leased by a coordinator that is no longer running, 7 pending"),
            std::string::npos)
      << stale.out;
  EXPECT_NE(stale.out.find("progress: no coordinator running; 8 jobs left"), std::string::npos)
      << stale.out;
  EXPECT_NE(stale.out.find("coordinator: not running; the last run on "), std::string::npos)
      << stale.out;
}

// A file of store schema version 1 (the committed databases): status reads it as it is, says
// that its runs recorded no endpoint, and leaves it byte for byte.
TEST_F(Commands, StatusReadsAVersionOneFileUntouched) {
  const std::string db = dir.file("paper-grid.db");
  std::filesystem::copy_file(
      std::filesystem::path(SWARMGRID_SOURCE_DIR) / "docs/results/paper-grid.db", db);
  const std::string before = test::read_file(db);
  const Outcome o = run({"status", "--db", db});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.out.find("13230 done"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("coordinator: not running; the last run on "), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("; its endpoint is not recorded (swarmgrid records it from store schema "
                       "version 2 on)\n"),
            std::string::npos)
      << o.out;
  EXPECT_EQ(test::read_file(db), before);
  EXPECT_FALSE(std::filesystem::exists(db + "-wal"));
  EXPECT_FALSE(std::filesystem::exists(db + "-shm"));
}

TEST_F(Commands, ReadCommandsRefuseFilesThatAreNotStores) {
  const std::string notes = dir.file("notes.txt");
  std::ofstream(notes) << "not a database\n";
  for (const char* command : {"status", "retry"}) {
    expect_refusal(run({command, "--db", notes}), "not a swarmgrid database");
  }
  expect_refusal(run({"query", "cells", "--db", notes}), "not a swarmgrid database");
  expect_refusal(run({"heatmap", "--db", notes}), "not a swarmgrid database");
  EXPECT_EQ(test::read_file(notes), "not a database\n");
  expect_refusal(run({"status", "--db", dir.file("missing.db")}), "does not exist");
  expect_refusal(run({"status", "--db", dir.file("")}), "is a directory");
}

}  // namespace
}  // namespace swarmgrid
