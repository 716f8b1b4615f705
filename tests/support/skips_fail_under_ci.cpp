// Under CI (the environment variable CI is "true", as .ci/run is run), a skipped test fails:
// ctest counts GTEST_SKIP as a pass, so a test that cannot run on the CI machine (security_test
// without CURVE, say) would otherwise hide behind a green run. Compiled into every gtest
// executable by tests/CMakeLists.txt; elsewhere a skip stays a skip.

#include <gtest/gtest.h>

#include <cstdlib>
#include <string_view>

namespace {

bool under_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string_view(ci) == "true";
}

class SkipsFailUnderCi : public testing::EmptyTestEventListener {
  // The test is still the current one here, so the failure is recorded against it.
  void OnTestEnd(const testing::TestInfo& test) override {
    if (under_ci() && test.result()->Skipped()) {
      ADD_FAILURE() << test.test_suite_name() << "." << test.name()
                    << " was skipped, and under CI=true a skip fails: make it runnable on the CI "
                       "machine (install what it needs in deploy/setup.sh)";
    }
  }
};

const bool registered = [] {
  testing::UnitTest::GetInstance()->listeners().Append(new SkipsFailUnderCi);
  return true;
}();

}  // namespace
