B=${TIPGRASP:-build/release/apps/tipgrasp}
EV=rivella,box,pen,jug,ball,key,rivellabig,disk
$B evolve --memory p3.db --generations 85 --ni 100000 --objects rivella,box,rivellabig --eval-objects $EV --eval-grasps 20 --no-baseline --out p3 > p3a.log 2>&1
$B evolve --memory p3.db --generations 97 --ni 100000 --objects rivella,box,rivellabig,disk --eval-objects $EV --eval-grasps 20 --no-baseline --out p3 > p3b.log 2>&1
echo P3_DONE >> p3b.log
