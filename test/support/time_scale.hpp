#pragma once
// Wall-clock budgets of tests that start whole fleets, stretched under the sanitizers: ASan and
// UBSan slow every process about 2-3x, and 42 of them share two cores.
// tools/run_sanitized_tests.sh sets PEV_TEST_TIME_SCALE (docs/testing.md "Fuzzing and sanitizers").
// Only budgets (a fleet's --timeout-s) are scaled; nothing a test asserts is a time.
#include <cstdlib>
#include <string>

namespace pevsched::testing {

inline int TimeScale() {
  const char* s = std::getenv("PEV_TEST_TIME_SCALE");
  const int v = s != nullptr ? std::atoi(s) : 1;
  return v >= 1 ? v : 1;
}

// seconds x the scale, as a command-line number.
inline std::string ScaledSeconds(int seconds) { return std::to_string(seconds * TimeScale()); }

}  // namespace pevsched::testing
