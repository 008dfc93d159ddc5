#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (-DPEV_SANITIZE=ON,
# g++), in its own build directory (build-asan): every library, service, tool and test binary
# instrumented, UBSan halting on its first finding. .ci/run calls it after tools/run_tests.sh.
# docs/testing.md "Fuzzing and sanitizers" says how long it takes and which timeouts it stretches.
#   tools/run_sanitized_tests.sh [--all] [BUILD_DIR]
# Without --all it leaves out the tests labelled `process` (whole fleets of real processes on
# udpm, test/CMakeLists.txt): under ASan they would take most of CI's 90 minutes, and the
# in-process fleet tests (fleet_inprocess_tests) run the same sessions under the sanitizers.
set -euo pipefail
source "$(dirname "$0")/lib/usage.sh"
select=(-LE process); build=""
for a in "$@"; do
  case "$a" in
    -h|--help) usage; exit 0 ;;
    --all) select=() ;;
    -*) usage_unknown run_sanitized_tests "$a" ;;
    *) [ -z "$build" ] || usage_unknown run_sanitized_tests "$a"; build=$a ;;
  esac
done
build=${build:-build-asan}
cd "$(dirname "$0")/.."
tools/setup.sh
cmake -S . -B "$build" -DPEV_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build "$build" -j2
# Services under ASan run about 2-3x slower: tests that give a fleet a wall-clock budget scale
# it by PEV_TEST_TIME_SCALE (test/support/fleet_harness.hpp and the tests that start fleets).
export PEV_TEST_TIME_SCALE=${PEV_TEST_TIME_SCALE:-3}
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tools/sanitizers/lsan.supp:print_suppressions=0}
ctest --test-dir "$build" --output-on-failure -j2 --timeout 2700 "${select[@]}"
