#pragma once

// What each kind of search (search/spec.h, SearchKind) keeps in a store beyond the tables every
// search has, in one place: its extra tables and job columns, how its job list is read back
// and checked at open, and when it has finished. A new kind adds one alternative to each
// visit in store/search_kinds.cpp. Only the store's own .cpp files include this header.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "search/spec.h"
#include "store/statement.h"

namespace swarmgrid::store_sql {

// The tables a kind adds before the shared ones (a method search's candidates and strategy
// states), the columns it adds to jobs after the swept fields, and the same columns as the
// job_results view selects them ("j.batch, j.candidate, ").
struct KindSchema {
  std::string tables;
  std::string job_columns;
  std::string view_columns;
};
KindSchema kind_schema(const Spec& spec);

// The job list of the file, by id, each checked against `spec` (a grid's through its
// enumeration's keys, a method search's against the values stored beside its key), with the
// (key, id) pairs sorted by key. Throws std::runtime_error naming `path` and the first job that
// does not match.
struct LoadedJobs {
  std::vector<Job> jobs;
  std::vector<std::pair<std::string, int64_t>> keys;
};
LoadedJobs load_jobs(sqlite3* db, const std::string& path, const Spec& spec);

// An SQL condition (to OR with "a job is pending or leased") under which the search has not
// finished although no job waits: a method search whose strategy has not finished. Empty when
// none.
std::string kind_unfinished_sql(const Spec& spec);

}  // namespace swarmgrid::store_sql
