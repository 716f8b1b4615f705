#pragma once

#include <string>

namespace swarmgrid {

// Where a binary came from, recorded with every search and printed by `swarmgrid --version`.
// The simulator's own version (sim::kSimVersion) is printed beside it; common/ depends on
// nothing, so it is not a field here.
struct BuildInfo {
  std::string release;    // `git describe --tags --always` of its tree, "-dirty+HASH" when the
                          // sources differed from it (cmake/release.cmake)
  std::string compiler;   // e.g. "GNU 12.2.0"
  std::string cxx_flags;  // the flags that shape results (build type flags, -ffp-contract=off)
};

const BuildInfo& build_info();

}  // namespace swarmgrid
