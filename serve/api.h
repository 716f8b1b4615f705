#pragma once

// The JSON API of `swarmgrid serve` as plain functions of a read-only store: one per endpoint,
// documented field by field in docs/dashboard.md. The HTTP layer (server.cpp) adds routing,
// authentication and caching; these functions only read and shape.

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "analysis/table.h"
#include "store/serve_reads.h"
#include "store/store.h"

namespace swarmgrid::serve {

// A request the client can fix (HTTP 4xx) or a thing that is not there (404), with one sentence.
class ApiError : public std::runtime_error {
 public:
  ApiError(int status, const std::string& sentence)
      : std::runtime_error(sentence), status_(status) {}
  int status() const { return status_; }

 private:
  int status_;
};

// Query parameters: name → value, repeatable (fix=a=1&fix=b=2).
using Params = std::multimap<std::string, std::string>;

// /api/db/N/overview: the search, its spec and provenance, job counts, rate and ETA, workers,
// the first failed jobs. `now` is the server's clock (unix seconds).
// `tally` holds the results per worker up to now (the server keeps it current).
nlohmann::json overview_json(Store& store, double now, const WorkerTally& tally);
// /api/db/N/cells: exactly `swarmgrid query cells --format json` (same code, same bytes).
std::string cells_json_text(Store& store);
// /api/db/N/heatmap?x=AXIS&y=AXIS&fix=AXIS=VALUE…: the grid of `swarmgrid heatmap`, every cell
// with its `query cells` statistics. A slice without results yet is an empty grid, not an error.
nlohmann::json heatmap_json(Store& store, const Params& params);
// /api/db/N/cell?AXIS=VALUE…: one cell's jobs (one per seed) with their results, and the cell's
// row of `cells` (query_cells of the same store) as its statistics.
nlohmann::json cell_json(Store& store, const Params& params, const Table& cells);
// /api/db/N/job/ID: one job, its scenario, its result and its time series when stored.
nlohmann::json job_json(Store& store, int64_t id);

// /api/db/N/strategy?from=STEP&limit=K: a method search's strategy after each completed batch
// (strategy_states), each step's state summarised by strategy::state_summary; at most `limit`
// steps (default kStrategyStepsDefault, at most kStrategyStepsMax) from step `from` on, and
// the total. 404 for a grid search.
inline constexpr int64_t kStrategyStepsDefault = 100;
inline constexpr int64_t kStrategyStepsMax = 1000;
nlohmann::json strategy_json(Store& store, const Params& params);

// The job of store id `id`, or ApiError 404.
const Job& job_or_404(const Store& store, int64_t id);
// A decimal id from a URL ("12"), or ApiError 400 naming `what`.
int64_t parse_id(const std::string& text, const std::string& what);

}  // namespace swarmgrid::serve
