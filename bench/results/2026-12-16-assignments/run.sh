#!/bin/bash
# Candidate assignments off/on, alternated twice in one run.
cd /work/main
for rep in 1 2; do for ca in 0 1; do
  echo "== CANDIDATE_ASSIGNMENTS=$ca run $rep"
  CANDIDATE_ASSIGNMENTS=$ca MEMORY=/tmp/s11/adapted.db PLANS_PER_CASE=100 build/release/bench/bench_planner --benchmark_filter='BM_Plan/.*/(alpha0|kdtree|forest|rstar)/' 2>&1 | grep BM_Plan
done; done
