#!/usr/bin/env bash
# Set-up, clean-enough build and the whole test suite: the README's second quick-start command.
#   tools/run_tests.sh [--help]
set -euo pipefail
source "$(dirname "$0")/lib/usage.sh"
case "${1:-}" in -h|--help) usage; exit 0 ;; esac
[ $# -eq 0 ] || usage_unknown run_tests "$1"
cd "$(dirname "$0")/.."
tools/setup.sh --vtn
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2
ctest --test-dir build --output-on-failure -j2 --timeout 900
