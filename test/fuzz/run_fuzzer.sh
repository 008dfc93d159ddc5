#!/usr/bin/env bash
# run_fuzzer.sh HARNESS RUNS WORK_DIR SEED_DIR... : one libFuzzer campaign of RUNS executions.
# New inputs go to WORK_DIR/corpus (libFuzzer writes into its first corpus directory), never
# into the seeds; a crash is saved as WORK_DIR/crash-<sha1> and fails the run (exit != 0).
# -timeout: an input taking over 10 s counts as a hang (a crash); -rss_limit_mb bounds memory.
set -euo pipefail
harness=$1 runs=$2 work=$3
shift 3
seeds=()
for d in "$@"; do [ -d "$d" ] && seeds+=("$d"); done
mkdir -p "$work/corpus"
# Harnesses that read a path write each input to $TMPDIR: keep it in memory when possible.
[ -z "${TMPDIR:-}" ] && [ -d /dev/shm ] && export TMPDIR=/dev/shm
exec "$harness" -runs="$runs" -seed="${PEV_FUZZ_SEED:-1}" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
  -print_final_stats=1 -artifact_prefix="$work/" "$work/corpus" "${seeds[@]}"
