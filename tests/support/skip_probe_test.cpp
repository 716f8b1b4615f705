// A test that always skips: the ctests skip_fails_under_ci and skip_passes_outside_ci run it
// with CI=true (it must fail) and without (it must pass), so the rule of
// skips_fail_under_ci.cpp is itself tested.

#include <gtest/gtest.h>

TEST(SkipProbe, AlwaysSkips) {
  GTEST_SKIP() << "this probe always skips";
}
