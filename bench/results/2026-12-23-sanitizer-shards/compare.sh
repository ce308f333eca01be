#!/usr/bin/env bash
# The sanitizer build's test programs run two ways on the same machine, one after the other, 2 processes at a
# time: each test case in its own process (as gtest_discover_tests registers them), and each program in 2
# gtest shards (TIPGRASP_TEST_SHARDS=2). Usage: bash compare.sh BUILD_DIR program...
set -euo pipefail
build=$(cd "$1" && pwd); shift
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$(cd "$(dirname "$0")/../../.." && pwd)/tests/lsan.supp
for p in "$@"; do
  bin=$build/tests/$p
  names=$(cd "$build/tests" && "$bin" --gtest_list_tests | awk '/^[^ ]/ {s=$1} /^  / {print s $1}')
  n=$(echo "$names" | wc -l)
  t0=$(date +%s.%N)
  (cd "$build/tests" && echo "$names" | xargs -P2 -I{} sh -c "\"$bin\" --gtest_filter='{}' > /dev/null 2>&1 || echo FAILED {}")
  t1=$(date +%s.%N)
  (cd "$build/tests" && (GTEST_TOTAL_SHARDS=2 GTEST_SHARD_INDEX=0 "$bin" > /dev/null 2>&1 || echo FAILED shard0) &
   (GTEST_TOTAL_SHARDS=2 GTEST_SHARD_INDEX=1 "$bin" > /dev/null 2>&1 || echo FAILED shard1); wait)
  t2=$(date +%s.%N)
  echo "$p: $n tests; per test case $(echo "$t1 - $t0" | bc) s; 2 shards $(echo "$t2 - $t1" | bc) s"
done
