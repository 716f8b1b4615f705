// The coordinator's progress line: failed jobs are finished but not done, and counts are said
// in the right number.

#include "coordinator/progress.h"

#include <gtest/gtest.h>

#include <chrono>
#include <sstream>

namespace swarmgrid::coordinator {
namespace {

std::string line_for(const ProgressState& state) {
  std::ostringstream out;
  Progress progress(out, /*bar=*/false, std::chrono::milliseconds(0));
  progress.tick(state, /*force=*/true);
  return out.str();
}

TEST(Progress, DoneAndFailedAreCountedApart) {
  EXPECT_EQ(line_for({4, 2, 2, 1, 1}),
            "coordinator: 2 done, 2 failed of 4 (100.0% finished), 0.0 jobs/s, ETA 0s, 1 worker "
            "(1 thread)\n");
  EXPECT_EQ(line_for({10, 3, 1, 2, 8}),
            "coordinator: 3 done, 1 failed of 10 (40.0% finished), 0.0 jobs/s, ETA ?, 2 workers "
            "(8 threads)\n");
}

}  // namespace
}  // namespace swarmgrid::coordinator
