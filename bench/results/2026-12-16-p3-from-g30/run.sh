#!/bin/bash
# P.3 continued from the balanced run's generation 30 (b30.db): rivellabig joins for 8 generations, then the disk for 3.
cd /tmp/p3
B=/tmp/p3/tipgrasp
EV=rivella,box,pen,jug,ball,key,rivellabig,disk
$B evolve --memory p3.db --generations 38 --ni 100000 --beta 1.0 --objects rivella,box,rivellabig --eval-objects $EV --eval-grasps 20 --no-baseline --out p3 > p3a.log 2>&1
$B evolve --memory p3.db --generations 41 --ni 100000 --beta 1.0 --objects rivella,box,rivellabig,disk --eval-objects $EV --eval-grasps 20 --no-baseline --out p3 > p3b.log 2>&1
echo P3_DONE >> p3b.log
