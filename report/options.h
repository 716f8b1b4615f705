#pragma once

// What `swarmgrid report` is asked to do (report.h runs it; markdown.cpp describes it).

#include <cstdint>
#include <string>
#include <vector>

#include "sim/scenario.h"

namespace swarmgrid {

struct ReportOptions {
  std::vector<std::string> dbs;
  std::string out_dir;
  std::string notes_file;  // markdown appended to report.md as "Discussion" (optional)
  bool snapshots = true;
  // snapshots.png: the paper's Fig. 2 scenario (5 groups × 30, bollards, best controller).
  sim::Scenario snapshot_scenario = [] {
    sim::Scenario s;
    s.groups = 5;
    s.robots_per_group = 30;
    s.bollards = true;
    s.duration = 2400;
    return s;
  }();
  uint64_t snapshot_seed = 1;
  std::vector<double> snapshot_times = {0, 300, 600, 900, 1200, 2400};
  int snapshot_panel_px = 420;
};

}  // namespace swarmgrid
