#pragma once

// The prepared statements of the store's hot paths: made once per writable Store (store.cpp),
// used by every commit (writes.cpp).

#include "store/statement.h"

namespace swarmgrid::store_sql {

struct HotStatements {
  Statement lease, release, error, insert_result, mark_done, insert_series, upsert_worker, touch;
  explicit HotStatements(sqlite3* db)
      : lease(db,
              "UPDATE jobs SET state = 'leased', lease_holder = ?1, leased_at = ?2 "
              "WHERE id = ?3 AND state IN ('pending', 'leased')"),
        release(db,
                "UPDATE jobs SET state = 'pending', lease_holder = NULL, leased_at = NULL "
                "WHERE id = ?1 AND state = 'leased'"),
        error(db,
              "UPDATE jobs SET attempts = attempts + 1, error = ?1, lease_holder = NULL, "
              "leased_at = NULL, state = CASE WHEN attempts + 1 >= ?2 THEN 'failed' "
              "ELSE 'pending' END WHERE id = ?3 AND state IN ('pending', 'leased') "
              "RETURNING state"),
        insert_result(db,
                      "INSERT INTO results (job_id, cost, d, u, pc, groups_json, steps, seed, "
                      "wall_seconds, worker, worker_host, sim_version, run_id, committed_at) "
                      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14) "
                      "ON CONFLICT (job_id) DO NOTHING"),
        mark_done(db,
                  "UPDATE jobs SET state = 'done', lease_holder = NULL, leased_at = NULL "
                  "WHERE id = ?1"),
        insert_series(db,
                      "INSERT OR IGNORE INTO series (job_id, t, d, u, pc, pc_groups_json) "
                      "VALUES (?1, ?2, ?3, ?4, ?5, ?6)"),
        upsert_worker(db,
                      "INSERT INTO workers (id, host, threads, sim_version, protocol_version, "
                      "first_seen, last_seen) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?6) "
                      "ON CONFLICT (id) DO UPDATE SET host = excluded.host, "
                      "threads = excluded.threads, sim_version = excluded.sim_version, "
                      "protocol_version = excluded.protocol_version, "
                      "last_seen = MAX(last_seen, excluded.last_seen)"),
        touch(db, "UPDATE searches SET updated_at = ?1") {}
};

}  // namespace swarmgrid::store_sql
