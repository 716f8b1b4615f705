#include "proto/sim_result.h"

namespace swarmgrid::proto {

Result to_wire(const sim::RunResult& run, const Lease& lease, double wall_seconds) {
  Result r;
  r.lease = lease;
  r.seed = run.seed;
  r.sim_version = run.sim_version;
  r.cost = run.cost;
  r.d = run.final.d;
  r.u = run.final.u;
  r.pc = run.final.pc;
  r.d_groups = run.final.d_groups;
  r.u_groups = run.final.u_groups;
  r.pc_groups = run.final.pc_groups;
  r.steps = run.steps;
  for (const sim::SeriesRow& row : run.series) {
    r.series.push_back(SeriesRow{row.t, row.d, row.u, row.pc, row.pc_groups});
  }
  r.wall_seconds = wall_seconds;
  return r;
}

sim::RunResult from_wire(const Result& r) {
  sim::RunResult run;
  run.cost = r.cost;
  run.final.d = r.d;
  run.final.u = r.u;
  run.final.pc = r.pc;
  run.final.d_groups = r.d_groups;
  run.final.u_groups = r.u_groups;
  run.final.pc_groups = r.pc_groups;
  run.steps = r.steps;
  run.seed = r.seed;
  run.sim_version = r.sim_version;
  for (const SeriesRow& row : r.series) {
    run.series.push_back(sim::SeriesRow{row.t, row.d, row.u, row.pc, row.pc_groups});
  }
  return run;
}

}  // namespace swarmgrid::proto
