#!/bin/bash
# The paper's experiments at N_i = 10^5 (see issue 4 note). Balanced run with evaluation and R*, then the
# aggressive and conservative runs for |S_n| only.
cd /tmp/ev
T=/tmp/ev/tipgrasp
rm -rf balanced* aggressive* conservative*
date
nice $T evolve --memory balanced.db --generations 30 --ni 100000 --beta 1.0 --eval-grasps 20 --train-rstar --table-grasps 30 --out balanced > balanced.log 2>&1
date
nice $T evolve --memory aggressive.db --generations 30 --ni 100000 --beta 1.5 --eval-grasps 0 --no-baseline --out aggressive > aggressive.log 2>&1
date
nice $T evolve --memory conservative.db --generations 30 --ni 100000 --beta 0.5 --eval-grasps 0 --no-baseline --out conservative > conservative.log 2>&1
date
$T compare-evolutions --runs balanced,aggressive,conservative --png fig6_new_samples.png
echo ALL_DONE
