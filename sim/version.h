#pragma once

namespace swarmgrid::sim {

// Bump whenever a change could alter any trajectory or metric of any job: every stored result
// carries it, and a search refuses workers whose sim_version differs from its own.
inline constexpr int kSimVersion = 1;

}  // namespace swarmgrid::sim
