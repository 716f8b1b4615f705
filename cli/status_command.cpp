// `swarmgrid status --db FILE`: where a search stands (works while a coordinator is writing).

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "common/text.h"
#include "store/store.h"

namespace swarmgrid::cli {
namespace {

// Where the coordinator of the search listens, when one is running: the last run's row holds
// the endpoint it bound, and the file lock (with the row not yet ended) says it is alive; a
// lock held by a writer whose row has ended is a `retry`, not a coordinator.
std::string coordinator_line(Store& store, bool writer_live) {
  static const std::string kUnrecorded =
      "is not recorded (swarmgrid records it from store schema version 2 on)";
  const std::vector<RunRow> runs = store.runs();
  if (runs.empty()) return "coordinator: none has run on this file\n";
  const RunRow& last = runs.back();
  const std::string where = "on " + last.host + " (pid " + std::to_string(last.pid) + ")";
  if (writer_live && !last.ended_at) {
    return "coordinator: running " + where + " since " + utc_text(last.started_at) +
           (last.endpoint ? ", listening on " + *last.endpoint : "; its endpoint " + kUnrecorded) +
           "\n";
  }
  const std::string ended =
      last.ended_at ? "ended " + utc_text(*last.ended_at) : "stopped without recording its end";
  return "coordinator: not running; the last run " + where + " " + ended +
         (last.endpoint ? " and listened on " + *last.endpoint : "; its endpoint " + kUnrecorded) +
         "\n";
}

int run_status(const std::string& path) {
  Store store = Store::open_existing(path, false);
  const SearchInfo info = store.search_info();
  const Counts c = store.counts();
  const double now = unix_now();
  auto pct = [&](int64_t n) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f%%",
                  c.total ? 100.0 * static_cast<double>(n) / static_cast<double>(c.total) : 0.0);
    return std::string(buf);
  };
  std::cout << "search:   " << info.name << " (" << count_text(c.total, "job", "jobs")
            << ", sim_version " << info.sim_version << ", created " << utc_text(info.created_at)
            << ")\n";
  // The lock tells a live coordinator's leases from those a dead one left (requeued when the
  // next coordinator opens the file).
  const bool live = Store::writer_running(path);
  std::cout << "jobs:     " << c.done << " done (" << pct(c.done) << "), " << c.failed
            << " failed, " << c.leased
            << (live || c.leased == 0 ? " running"
                                      : " leased by a coordinator that is no longer running")
            << ", " << c.pending << " pending\n";
  std::cout << coordinator_line(store, live);
  const int64_t left = c.pending + c.leased;
  if (left == 0) {
    std::cout << "progress: finished"
              << (info.finished_at > 0 ? " at " + utc_text(info.finished_at) : "")
              << (c.failed ? "; " + count_text(c.failed, "failed job", "failed jobs") +
                                 " ('swarmgrid retry --db " + path + "' requeues them)"
                           : "")
              << "\n";
  } else {
    const double rate = store.recent_rate(300);
    const double idle = now - info.updated_at;
    if (!live) {
      std::cout << "progress: no coordinator running; " << count_text(left, "job", "jobs")
                << " left (run the coordinator again on this file to resume)\n";
    } else if (idle > 60) {
      std::cout << "progress: no activity for " << duration_text(idle)
                << " (no coordinator running?); " << count_text(left, "job", "jobs") << " left\n";
    } else if (rate > 0) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.2f", rate);
      std::cout << "progress: " << buf << " jobs/s over the last minutes, ETA "
                << duration_text(static_cast<double>(left) / rate) << "\n";
    } else {
      std::cout << "progress: running, no rate yet; " << count_text(left, "job", "jobs")
                << " left\n";
    }
  }
  const auto workers = store.workers();
  if (workers.empty()) {
    std::cout << "workers:  none seen yet\n";
  } else {
    std::cout << "workers (last seen):\n";
    for (const WorkerRow& w : workers) {
      std::cout << "  " << w.id << "  host " << w.host << ", "
                << count_text(w.threads, "thread", "threads") << ", "
                << count_text(w.results, "result", "results") << ", last seen "
                << duration_text(now - w.last_seen) << " ago\n";
    }
  }
  return 0;
}

}  // namespace

Command add_status_command(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "status", "Show a search's progress: done/failed/pending, ETA, workers last seen.");
  auto db = std::make_shared<std::string>();
  sub->footer(
      "Reads the file only; safe while a coordinator runs. Example:\n"
      "  swarmgrid status --db demo.db");
  sub->add_option("--db", *db, "The search's SQLite file")->required()->type_name("FILE");
  return Command{sub, [db] { return run_status(*db); }};
}

}  // namespace swarmgrid::cli
