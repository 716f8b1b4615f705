#pragma once

// The coordinator's door: every RESULT a worker sends is checked against the job it was leased
// for before the store sees it. A worker is trusted to simulate, not to be right: whatever it
// sends that the simulator could not have produced for this job is refused, with one sentence
// naming the field.

#include <string>

#include "proto/messages.h"
#include "search/spec.h"

namespace swarmgrid::coordinator {

// Empty when `result` is one the simulator could have produced for `job` of `spec`: the job's
// seed, this build's sim_version, the steps the job's duration makes; every metric finite, pc and
// every per-group pc in [0, 1], d, u, cost and every per-group d and u >= 0; one per-group value
// per group of the job; series rows exactly at t = 0, every, 2·every … up to the end (none when
// the spec has no series_every), each with one pc per group; wall_seconds >= 0. Otherwise one
// sentence naming the first field that is wrong, e.g. "RESULT field 'pc' is 7, not in [0, 1]."
// The checks run in that order of kinds: the job's identity, the result's shape (lengths, series
// times), finiteness (sim::non_finite_metric, the one rule the worker and the store also use),
// then the ranges.
std::string check_result(const Spec& spec, const Job& job, const proto::Result& result);

}  // namespace swarmgrid::coordinator
