#!/usr/bin/env bash
# Sets everything up on a fresh Debian 12 machine, builds the Release configuration and runs the main job on the
# bundled default data: (1) the Fig. 9 table with the kd-tree baseline; (2) the system learning from its own
# experience: a short execution-dreaming evolution (5 generations at N_i = 20000) on rivella and box, evaluated
# on the six paper objects, then R* trained on the experiences and compared with R; (3) perception: a bundled
# simulated Kinect recording segmented, its objects recognized and posed, and a grasp planned on each with the
# table and the other objects in the collision check; (4) a pick-and-place in simulation: the box on the bundled
# cell's table, grasped with the KR5 arm in the planning loop, moved and dropped into the bin in MuJoCo; (5) the
# recorded scene picked object by object in simulation (tipgrasp run --executor sim).
# Usage: bash scripts/demo.sh [extra tipgrasp demo options]    (about 3 minutes after the build)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh
cmake --preset release
cmake --build --preset release -j"$(nproc)" --target tipgrasp
./build/release/apps/tipgrasp demo "$@"
echo
echo "== Learning from experience: tipgrasp evolve (memory tipgrasp-demo/memory.db; delete it to start afresh)"
./build/release/apps/tipgrasp evolve --memory tipgrasp-demo/memory.db --generations 5 --ni 20000 \
  --eval-grasps 10 --train-rstar --config scripts/demo-evolve.json --out tipgrasp-demo/evolve
echo
echo "== A grasp planned by R* from that memory on the pen (R* learned it in the adaptation above, from 60 grasps planned there with R)"
./build/release/apps/tipgrasp plan --object pen --heuristic rstar --memory tipgrasp-demo/memory.db \
  --json tipgrasp-demo/pen_rstar.json --scene tipgrasp-demo/pen_rstar.ply > /dev/null && \
  python3 -c "import json; d=json.load(open('tipgrasp-demo/pen_rstar.json')); print(d['status'], 'in', round(d['time_s'],3), 's, Q1', round(d['q1'],3), ', eps', round(d['epsilon_cm'],4), 'cm, fell back to R:', d['params']['fell_back_to_r'])"
echo
echo "== Perception: a simulated Kinect frame (datasets/scenes/tabletop_a) -> objects, poses, grasps clear of the table"
./build/release/apps/tipgrasp run datasets/scenes/tabletop_a --frame 0 --time-limit 2 --json tipgrasp-demo/run_tabletop_a.json > /dev/null && \
  python3 -c "
import json; d=json.load(open('tipgrasp-demo/run_tabletop_a.json'))
print('table normal (camera frame)', [round(x,3) for x in d['table']['normal']], ' perception', round(d['time_s']['total'],3), 's')
gt={o['cluster']:o for o in d.get('ground_truth',{}).get('objects',[]) if 'cluster' in o}
for o,g in zip(d['objects'], d['grasps']):
    print('%-8s fitness %.3f  points %5d  grasp %-18s %s' % (o['id'], o['fitness'], o['points'], g['status'], ('time %.3f s, Q1 %.3f' % (g['plan']['time_s'], g['plan']['q1'])) if 'plan' in g else g.get('reason','')))
print('full report: tipgrasp-demo/run_tabletop_a.json (grasps in object and camera frames)')"
echo
echo "== Pick-and-place in simulation: the box on the cell's table, planned with the KR5 in the loop, run in MuJoCo"
./build/release/apps/tipgrasp execute --object box --json tipgrasp-demo/execute_box.json --frames tipgrasp-demo/frames \
  > /dev/null || true
python3 -c "
import json; d=json.load(open('tipgrasp-demo/execute_box.json')); t=d['time_s']
print(d['status'], d['reason'], '| trials', d['trials'], '| plan %.3f s, motion %.3f s (%.1f s long), simulation %.2f s' % (t['plan'], t['motion'], d['motion']['duration_s'], t['simulate']))
if d['physics']: print('in the bin:', d['physics']['in_bin'], '| lift slip %.1f mm' % (1000 * d['physics']['lift_slip_m']))
print('scene files of the key instants (world frame, PLY):', len(d.get('frames', [])), 'in tipgrasp-demo/frames/')"
echo
echo "== A recorded scene picked object by object: datasets/scenes/tabletop_a perceived, each object planned on its perceived pose, run in MuJoCo on the recording's ground truth"
./build/release/apps/tipgrasp run datasets/scenes/tabletop_a --executor sim --json tipgrasp-demo/run_sim_tabletop_a.json \
  > /dev/null || true
python3 -c "
import json; d=json.load(open('tipgrasp-demo/run_sim_tabletop_a.json'))
for p in d['picks']:
    print('%-8s %-12s %s' % (p['id'], p['status'], ('pose error %.1f mm, trials %d' % (1000 * p['pose_error_m'], p['trials'])) if 'pose_error_m' in p else p.get('reason', '')), ('| ' + p['reason'][:90]) if p.get('reason') else '')
print('in the bin:', d['picked'], 'of', len(d['picks']), '| full report: tipgrasp-demo/run_sim_tabletop_a.json')"
