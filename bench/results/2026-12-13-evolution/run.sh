#!/bin/bash
# The paper's experiments at N_i = 10^5 (issue 4 note): the balanced run with evaluation and R*, then the
# aggressive and conservative runs for |S_n| only, then Fig. 6 over the three. About 50 minutes on 2 cores.
# Usage: bash bench/results/2026-12-13-evolution/run.sh [OUT_DIR]   (from the repository root, after a Release build)
set -euo pipefail
T=$(realpath "${TIPGRASP:-build/release/apps/tipgrasp}")
OUT=${1:-evolution-runs}
mkdir -p "$OUT" && cd "$OUT"
rm -rf balanced* aggressive* conservative*
$T evolve --memory balanced.db --generations 30 --ni 100000 --beta 1.0 --eval-grasps 20 --train-rstar \
  --table-grasps 30 --out balanced > balanced.log 2>&1
$T evolve --memory aggressive.db --generations 30 --ni 100000 --beta 1.5 --eval-grasps 0 --no-baseline \
  --out aggressive > aggressive.log 2>&1
$T evolve --memory conservative.db --generations 30 --ni 100000 --beta 0.5 --eval-grasps 0 --no-baseline \
  --out conservative > conservative.log 2>&1
$T compare-evolutions --runs balanced,aggressive,conservative --png fig6_new_samples.png
# P.3: the balanced memory continued with the disk.
cp balanced.db p3.db
$T evolve --memory p3.db --generations 45 --ni 100000 --objects rivella,box,disk \
  --eval-objects rivella,box,pen,jug,ball,key,disk --eval-grasps 20 --out continued-disk > p3.log 2>&1
echo ALL_DONE
