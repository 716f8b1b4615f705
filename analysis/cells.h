#pragma once

// Per-cell statistics and the job table: `swarmgrid query cells` and `swarmgrid query jobs`.

#include <vector>

#include "analysis/table.h"
#include "search/spec.h"
#include "store/store.h"

namespace swarmgrid {

// One row per parameter cell that has at least one result: the axis columns (named after the
// axes), n, mean_cost, std_cost (sample, n − 1; null when n = 1), sem_cost (std/√n), min_cost,
// mean_pc. Rows in axis-value order.
Table query_cells(Store& store);
// The same from rows already read (`samples` ordered by their axis values).
Table cell_table(const Spec& spec, const std::vector<CellSample>& samples);

// Every job with its result metrics (jobs without a result are left out unless
// `include_unfinished`): id, axis columns, seed, state, attempts, cost, d, u, pc, groups, steps,
// wall_seconds, worker, worker_host, sim_version, error.
Table query_jobs(Store& store, bool include_unfinished = false);
Table job_table(const Spec& spec, const std::vector<JobResultRow>& rows);

}  // namespace swarmgrid
