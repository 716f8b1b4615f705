#pragma once

// The store's file format, version 2 (kStoreSchemaVersion): the tables, how axis values are
// stored in them, the connection settings, and the migration of older files. docs/schema.md
// documents every column for people reading a store with other tools; keep the two in step.
//
// Versions: 1, the first; 2 adds provenance.endpoint. A reader opens both as they are; a
// writer brings a version-1 file to version 2 when it opens it (migrate_schema).

#include <string>

#include "search/spec.h"
#include "store/statement.h"

namespace swarmgrid::store_sql {

// The CREATE statements of a new store for `spec`. Tables:
//   searches    one row (id = 1): the spec's name and canonical JSON, its job count, the
//               sim_version, protocol_version and release that created the file, created_at,
//               updated_at, and finished_at (NULL while jobs are pending or leased).
//   provenance  one row per coordinator run: event (create, resume, extend), start and end
//               times (ended_at NULL for a killed run), release, versions, compiler, flags,
//               command line, host, pid, how many jobs it added and requeued, and the
//               endpoint it bound (ZMQ_LAST_ENDPOINT; NULL when it served none, or in runs
//               made before version 2).
//   jobs        one row per (cell, seed): id (stable), key (the job identity, search/jobs.cpp),
//               one column per swept field (see bind_axis_value), seed, state (pending, leased,
//               done, failed), attempts, lease_holder, leased_at, the last error, added_by_run.
//   results     at most one row per job: cost, d, u, pc at the end of the run, groups_json
//               ({"d": [...], "u": [...], "pc": [...]} per group), steps, seed, the worker's
//               wall_seconds, worker and worker_host, sim_version, run_id, committed_at.
//   series      the time series of a job when the spec asks for one: (job_id, t) → d, u, pc
//               and pc_groups_json.
//   workers     every worker seen: id, host, threads, versions, first_seen, last_seen.
//   job_results a view joining jobs with their results.
// A method search (store/search_kinds.cpp) adds batch and candidate columns to jobs and two tables:
//   candidates       one row per candidate: id, batch, generation, phase, its space values.
//   strategy_states  the strategy after every completed batch: step, its batch's first_job and
//                    jobs, finished, simulations_used, best_candidate, state_json.
// Times are Unix seconds (REAL). The text is written table by table, so that it reads as the
// schema itself.
std::string schema_sql(const Spec& spec);

// Axis values in jobs columns: a real field as the double nearest its exact decimal (REAL), an
// integer field as INTEGER, a boolean as 0 or 1. axis_value reads one back exactly.
void bind_axis_value(Statement& s, int i, const Value& v, FieldKind kind);
Value axis_value(const Statement& s, int i, FieldKind kind);

// The settings of a writing connection: WAL (readers never block the writer) and
// synchronous = NORMAL (every commit atomic; a power cut may lose the last commits only).
void use_wal(sqlite3* db);

// Brings a file of schema `version` (older than kStoreSchemaVersion) to the current version,
// in one transaction: all of it or, on any failure, none. Nothing to do for a current file.
void migrate_schema(sqlite3* db, int64_t version);

// Every leased job back to pending (the lease holder is gone).
inline constexpr const char* kRequeueLeasedSql =
    "UPDATE jobs SET state = 'pending', lease_holder = NULL, leased_at = NULL "
    "WHERE state = 'leased'";

}  // namespace swarmgrid::store_sql
