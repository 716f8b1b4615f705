#pragma once

// What `swarmgrid run`, `coordinator` and `worker` share: the search flags, stop requests from
// SIGINT/SIGTERM, durations and thread counts on the command line, and opening a search's store
// with a report of what was found.

#include <signal.h>

#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>

#include "cli/commands.h"
#include "coordinator/coordinator.h"
#include "proto/messages.h"
#include "search/spec.h"
#include "store/store.h"

namespace swarmgrid::cli {

// Counts SIGINT/SIGTERM/SIGHUP deliveries: 1 = stop gracefully, 2 = stop now.
inline std::atomic<int>& stop_requests() {
  static std::atomic<int> requests{0};
  return requests;
}

inline void on_stop_signal(int) {
  stop_requests().fetch_add(1);
}

// No SA_RESTART: a signal interrupts the poll loops (EINTR) so they notice it at once. SIGHUP
// (the terminal closed) stops like Ctrl-C: flushed, the run's end recorded, resumable. Installed
// before the store is opened, so that a signal while a search is being created lets the
// creation finish and then stops at once.
inline void install_stop_signals() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGHUP, &action, nullptr);
}

// "10m", "30s", "1.5h", "500ms", or a plain number of seconds.
inline std::chrono::milliseconds parse_duration(const std::string& text, const std::string& flag) {
  const std::string usage =
      flag + " must be a duration such as 30s, 10m, 2h or 500ms, not \"" + text + "\".";
  size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    throw std::invalid_argument(usage);
  }
  const std::string unit = text.substr(used);
  double ms = 0;
  if (unit.empty() || unit == "s") {
    ms = value * 1000;
  } else if (unit == "ms") {
    ms = value;
  } else if (unit == "m" || unit == "min") {
    ms = value * 60'000;
  } else if (unit == "h") {
    ms = value * 3'600'000;
  } else {
    throw std::invalid_argument(usage);
  }
  if (!std::isfinite(ms) || ms < 0 || ms > 1e12) throw std::invalid_argument(usage);
  return std::chrono::milliseconds(static_cast<int64_t>(ms));
}

// The process's own command line (for provenance), from /proc when there is one.
inline std::string own_command_line(const std::string& fallback) {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (raw.empty()) return fallback;
  while (!raw.empty() && raw.back() == '\0') raw.pop_back();
  for (char& c : raw) {
    if (c == '\0') c = ' ';
  }
  return raw;
}

// The flags naming a search and its database, and how progress is shown (run, coordinator).
struct SearchFlags {
  std::string preset, spec_file, db;
  std::string progress = "auto";
};

inline void add_search_flags(CLI::App* sub, SearchFlags& f) {
  sub->add_option("--preset", f.preset, "A built-in search (`swarmgrid presets`)")
      ->type_name("NAME");
  sub->add_option("--spec", f.spec_file, "A search spec file (docs/spec.md)")
      ->type_name("FILE.json");
  sub->add_option("--db", f.db, "The results database (created, resumed or extended)")
      ->type_name("FILE")
      ->required();
  sub->add_option("--progress", f.progress,
                  "auto (a bar on a terminal, lines otherwise), bar, lines or none")
      ->type_name("MODE")
      ->capture_default_str();
}

inline coordinator::ProgressMode parse_progress(const std::string& text) {
  if (text == "auto") return coordinator::ProgressMode::automatic;
  if (text == "bar") return coordinator::ProgressMode::bar;
  if (text == "lines") return coordinator::ProgressMode::lines;
  if (text == "none") return coordinator::ProgressMode::none;
  throw InputError("--progress must be auto, bar, lines or none, not \"" + text + "\".");
}

// --threads N: 0 means every core.
inline void check_threads(int threads) {
  if (threads < 0 || threads > proto::kMaxThreads) {
    throw InputError("--threads must be from 0 (every core) to " +
                     std::to_string(proto::kMaxThreads) + ".");
  }
}

// --preset NAME or --spec FILE, exactly one.
inline Spec load_search_spec(const std::string& preset, const std::string& spec_file) {
  if (preset.empty() == spec_file.empty()) {
    throw InputError("give exactly one of --preset NAME and --spec FILE.");
  }
  return preset.empty() ? load_spec_file(spec_file) : load_preset(preset);
}

// Creates, resumes or extends the search in `db`, and says which on `log`. `endpoint` is the
// one the coordinator's socket bound, recorded in this run's provenance row.
inline Store open_search(const std::string& db, const Spec& spec, const std::string& command,
                         const std::string& endpoint, std::ostream& log) {
  OpenReport report;
  Provenance provenance = current_provenance(proto::kProtocolVersion, own_command_line(command));
  provenance.endpoint = endpoint;
  Store store = Store::open_for_spec(db, spec, provenance, {}, &report);
  const Counts counts = store.counts();
  log << "coordinator: ";
  switch (report.kind) {
    case OpenReport::created:
      log << "created search " << spec.name << " in " << db << " with " << counts.total << " jobs";
      break;
    case OpenReport::resumed:
      log << "resuming search " << spec.name << " in " << db << ": " << counts.done << "/"
          << counts.total << " done, " << counts.failed << " failed, " << counts.pending
          << " to run";
      break;
    case OpenReport::extended:
      log << "extended search " << spec.name << " in " << db << " by " << report.jobs_added
          << " new jobs: " << counts.done << "/" << counts.total << " done, " << counts.pending
          << " to run";
      break;
  }
  if (report.requeued > 0) {
    log << "; " << report.requeued << " job(s) leased by a previous run back in the queue";
  }
  log << std::endl;
  return store;
}

}  // namespace swarmgrid::cli
