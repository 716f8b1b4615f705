#pragma once

// Snapshot strips for the dashboard: a stored job simulated again (the simulator is
// bit-identical, so it is the run that produced the stored result) and drawn with the render
// code at chosen times, one panel per time in one row.

#include <cstdint>
#include <string>
#include <vector>

#include "search/spec.h"

namespace swarmgrid::serve {

inline constexpr int kMaxSnapshotTimes = 8;

// "0,600,2400" as control steps, ascending and distinct: times in seconds, multiples of 0.1,
// within [0, duration], at most kMaxSnapshotTimes. Throws ApiError 400 with a sentence.
std::vector<int64_t> parse_snapshot_times(const std::string& text, double duration);

// The PNG bytes of the job's arena at those steps, panels of `panel_px` pixels. `scratch_dir`
// receives the file cairo writes (removed before returning).
std::string snapshot_png(const Spec& spec, const Job& job, const std::vector<int64_t>& steps,
                         int panel_px, const std::string& scratch_dir);

}  // namespace swarmgrid::serve
