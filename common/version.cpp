#include "common/version.h"

#include "common/release.h"
#include "common/version_build.h"
#include "sim/version.h"

namespace swarmgrid {

const BuildInfo& build_info() {
  static const BuildInfo info{SWARMGRID_RELEASE, sim::kSimVersion, SWARMGRID_COMPILER,
                              SWARMGRID_CXX_FLAGS};
  return info;
}

}  // namespace swarmgrid
