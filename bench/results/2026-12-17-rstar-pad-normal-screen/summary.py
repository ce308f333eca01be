# Aggregates the runs in this folder: per object, R and R* adapted plan times (ms, mean over runs and seeds),
# R*/R (mean of the per-seed ratios), Q1 relative to R's, fallbacks per 100 plans, and R*'s plan time summed
# over the six objects relative to R's, per seed; then the variants' R* adapted / R (variants/*.csv, the
# aggregate rstar_seeds.sh writes). Run: /usr/bin/python3 summary.py   (from this folder)
import csv, glob, os, statistics as st
objs = ['rivella', 'box', 'pen', 'jug', 'ball', 'key']
groups = {'screen off (before)': ['off-a', 'off-b'],
          'screen on (rstar_screen_pad_normals, every level)': ['on-a', 'on-b', 'on-c', 'on-d', 'on-e']}
h = 'R* adapted'
for name, runs in groups.items():
    runs = [d for d in runs if os.path.isdir(d)]
    print(f"{name}: {len(runs)} runs ({', '.join(runs)}) x 3 seeds (1, 2, 3) x 100 plans per object")
    ratio = {o: [] for o in objs}; fb = {o: [] for o in objs}; q1 = {o: [] for o in objs}
    tr = {o: [] for o in objs}; ts = {o: [] for o in objs}; summed = {s: [] for s in (1, 2, 3)}
    for d in runs:
        for s in (1, 2, 3):
            t = {(r['object'], r['heuristic']): r for r in csv.DictReader(open(f'{d}/seed{s}.csv'))}
            for o in objs:
                a, b = float(t[(o, 'R')]['time_s_mean']), float(t[(o, h)]['time_s_mean'])
                ratio[o].append(b / a); tr[o].append(1000 * a); ts[o].append(1000 * b)
                q1[o].append(float(t[(o, h)]['q1_mean']) / float(t[(o, 'R')]['q1_mean']))
                fb[o].append(int(t[(o, h)]['fell_back']))
            summed[s].append(sum(float(t[(o, h)]['time_s_mean']) for o in objs) /
                             sum(float(t[(o, 'R')]['time_s_mean']) for o in objs))
    print('  R ms:       ' + ', '.join(f"{o} {st.mean(tr[o]):.2f}" for o in objs))
    print('  R* ad. ms:  ' + ', '.join(f"{o} {st.mean(ts[o]):.2f}" for o in objs))
    print('  R*/R time:  ' + ', '.join(f"{o} {st.mean(ratio[o]):.3f}" for o in objs))
    print('  per run:    ' + '; '.join(
        f"{o} " + '/'.join(f"{st.mean(ratio[o][3 * k:3 * k + 3]):.2f}" for k in range(len(runs))) for o in objs))
    print('  Q1 ratio:   ' + ', '.join(f"{o} {st.mean(q1[o]):.3f}" for o in objs))
    print('  fallbacks:  ' + ', '.join(f"{o} {st.mean(fb[o]):.1f}" for o in objs))
    print('  summed by seed: ' + ', '.join(f"{st.mean(v):.3f}" for v in summed.values()))
print('variants (R* adapted / R, mean over the 3 seeds; see README):')
for f in sorted(glob.glob('variants/*.csv')):
    t = {r['object']: r for r in csv.DictReader(open(f)) if r['heuristic'] == h}
    print(f"  {os.path.basename(f)[:-4]:9s} " + ', '.join(f"{o} {float(t[o]['time_ratio_mean']):.3f}" for o in objs))
