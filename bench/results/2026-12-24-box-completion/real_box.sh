#!/bin/bash
# Usage: real_box.sh TIPGRASP_BINARY LABEL — the real frames' box: per frame and seed 1..8, the box cluster's
# status, plan time, completion method, observed contacts.
bin=$1; label=$2
for f in tests/data/real/*.pcd; do for s in 1 2 3 4 5 6 7 8; do
  $bin run $f --seed $s > /tmp/boxres/r.json
  python3 - "$f" $s "$label" <<'PY'
import json,sys
d=json.load(open('/tmp/boxres/r.json'))
# the box: the cluster of fewer points (4.4-4.5k; the laptop has 7.9-8.1k)
k=min(range(len(d['objects'])), key=lambda i:d['objects'][i]['points'])
g=d['grasps'][k]
print(sys.argv[3], sys.argv[1][-17:-4], 'seed', sys.argv[2], g['status'], 'plan %.3f s'%g['plan']['time_s'], g['completion']['method'], 'observed', g.get('contacts_observed'))
PY
done; done
