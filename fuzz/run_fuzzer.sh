#!/usr/bin/env bash
# Runs a fuzz target for a fixed number of inputs from its seed corpus, with a fixed seed; inputs that reach
# new code go to a folder emptied first (never into the seeds). Exit status: libFuzzer's (0: no finding).
# Usage: run_fuzzer.sh FUZZER SEEDS FOUND RUNS [libFuzzer flags...]
set -euo pipefail
fuzzer=$1 seeds=$2 found=$3 runs=$4
shift 4
rm -rf "$found" && mkdir -p "$found"
exec "$fuzzer" -runs="$runs" -seed=1 -timeout=20 -rss_limit_mb=4096 -artifact_prefix="$found/" "$@" \
  "$found" "$seeds"
