#include "strategy/space.h"

#include <algorithm>
#include <cmath>

namespace swarmgrid::strategy {

std::vector<double> snap(const Box& box, std::vector<double> x) {
  // 10^decimals by multiplication: exact for decimals <= 22, so no pow is needed.
  double scale = 1;
  for (int d = 0; d < box.decimals; ++d) scale *= 10;
  for (int d = 0; d < box.dim(); ++d) {
    if (box.decimals >= 0) x[d] = std::round(x[d] * scale) / scale;
    x[d] = std::clamp(x[d], box.lo[d], box.hi[d]);
  }
  return x;
}

}  // namespace swarmgrid::strategy
