#pragma once

// What a search searches, without the strategies: the box of candidates and the seed range.
// search/ reads them from a spec; this header brings no third-party library along.

#include <cstdint>
#include <vector>

namespace swarmgrid::strategy {

// The search space: coordinate i lies in [lo[i], hi[i]], lo[i] < hi[i]. With decimals >= 0,
// every proposed coordinate is rounded to that many decimal places (then kept in the box), so
// that a candidate is exactly the decimal a job carries; the search's internal samples are not
// rounded.
struct Box {
  std::vector<double> lo;
  std::vector<double> hi;
  int decimals = -1;  // -1: no rounding
  int dim() const { return static_cast<int>(lo.size()); }
};

// x rounded as box.decimals says and clamped to the box.
std::vector<double> snap(const Box& box, std::vector<double> x);

// The spec's seed range: first, first + 1, ..., first + count - 1.
struct SeedRange {
  uint64_t first = 1;
  uint64_t count = 0;
};

}  // namespace swarmgrid::strategy
