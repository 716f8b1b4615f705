#pragma once

#include <string>

namespace swarmgrid {

// Where a binary came from, recorded with every search and printed by `swarmgrid --version`.
struct BuildInfo {
  std::string release;    // `git describe --tags --always --dirty` when the binary was built
  int sim_version = 0;    // sim::kSimVersion: changes whenever a trajectory could change
  std::string compiler;   // e.g. "GNU 12.2.0"
  std::string cxx_flags;  // the flags that shape results (build type flags, -ffp-contract=off)
};

const BuildInfo& build_info();

}  // namespace swarmgrid
