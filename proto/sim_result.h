#pragma once

// The one mapping between the simulator's result and its wire form: the worker sends what
// sim::run returned, the coordinator stores what arrived, field for field.

#include "proto/messages.h"
#include "sim/run.h"

namespace swarmgrid::proto {

Result to_wire(const sim::RunResult& run, const Lease& lease, double wall_seconds);
sim::RunResult from_wire(const Result& result);

}  // namespace swarmgrid::proto
