#include "common/version.h"

#include "common/release.h"
#include "common/version_build.h"

namespace swarmgrid {

const BuildInfo& build_info() {
  static const BuildInfo info{SWARMGRID_RELEASE, SWARMGRID_COMPILER, SWARMGRID_CXX_FLAGS};
  return info;
}

}  // namespace swarmgrid
